//! What an FMU says about itself: [`ModelInfo`], the GUID derived from it, and
//! `modelDescription.xml` written from it with quick-xml.

use crate::variables::{Causality, Kind, Variable, UNITS};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;
use sha2::{Digest, Sha256};

/// Version of the export layer's interface conventions. It enters the GUID, so a change
/// in how variables are exposed changes every GUID.
pub const LAYER_VERSION: u32 = 1;

/// The log categories every FMU of this layer declares.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusError", "Calls that return fmi2Error or fmi2Fatal (always reported)"),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    ("logCalls", "Every fmi2 function call with its arguments"),
    ("logEvents", "Model events (contacts, trial starts)"),
];

/// Everything static about one model: identity, variable table, default experiment.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    /// `modelIdentifier` (also the shared library's file name) and `modelName`.
    pub model_identifier: &'static str,
    /// One-paragraph description.
    pub description: &'static str,
    /// Model version (the crate version).
    pub version: &'static str,
    /// Variable table; the value reference of a variable is its index here.
    pub variables: Vec<Variable>,
    /// `DefaultExperiment` stop time, s.
    pub default_stop_time: f64,
    /// `DefaultExperiment` step size, s.
    pub default_step_size: f64,
    /// Extra text for `documentation/index.html` (plain text paragraphs).
    pub documentation: &'static str,
}

impl ModelInfo {
    /// Checks the table's internal consistency (unique names, known units). Model crates
    /// call this in a unit test; the export layer relies on it.
    pub fn check(&self) -> Result<(), String> {
        let mut names = std::collections::HashSet::new();
        for v in &self.variables {
            if !names.insert(v.name) {
                return Err(format!("variable `{}` declared twice", v.name));
            }
            if let Kind::Real { unit: Some(u), start } = &v.kind {
                if crate::variables::unit(u).is_none() {
                    return Err(format!("variable `{}` uses undeclared unit `{u}`", v.name));
                }
                if !start.is_finite() {
                    return Err(format!("variable `{}` has a non-finite start value", v.name));
                }
                if let Some((lo, hi)) = v.range {
                    if !(lo <= hi) || (v.has_start() && !(lo <= *start && *start <= hi)) {
                        return Err(format!("variable `{}`: start {start} outside [{lo}, {hi}]", v.name));
                    }
                }
            }
        }
        Ok(())
    }

    /// Value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Option<u32> {
        self.variables.iter().position(|v| v.name == name).map(|i| i as u32)
    }

    /// The GUID: SHA-256 over the layer version, the identifier and every variable's
    /// name, value reference, causality, type, unit and start value, shown as a UUID.
    /// Any change to the interface changes it; nothing else (e.g. build time) does.
    pub fn guid(&self) -> String {
        let mut h = Sha256::new();
        h.update(format!("fmi2-export/{LAYER_VERSION}/{}\n", self.model_identifier).as_bytes());
        for (vr, v) in self.variables.iter().enumerate() {
            let (ty, unit, start) = match &v.kind {
                Kind::Real { start, unit } => ("Real", unit.unwrap_or(""), start.to_bits()),
                Kind::Integer { start } => ("Integer", "", *start as i64 as u64),
                Kind::Boolean { start } => ("Boolean", "", *start as u64),
            };
            h.update(
                format!("{vr};{};{};{ty};{unit};{start:016x}\n", v.name, v.causality.as_str()).as_bytes(),
            );
        }
        let d = h.finalize();
        let hex: String = d.iter().take(16).map(|b| format!("{b:02x}")).collect();
        format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
    }

    /// `modelDescription.xml`, generated from the variable table.
    pub fn model_description_xml(&self) -> String {
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        let guid = self.guid();
        let tool = format!("fmi2-export {}", env!("CARGO_PKG_VERSION"));
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).unwrap();
        let mut root = BytesStart::new("fmiModelDescription");
        root.push_attribute(("fmiVersion", "2.0"));
        root.push_attribute(("modelName", self.model_identifier));
        root.push_attribute(("guid", guid.as_str()));
        root.push_attribute(("description", self.description));
        root.push_attribute(("version", self.version));
        root.push_attribute(("generationTool", tool.as_str()));
        root.push_attribute(("variableNamingConvention", "flat"));
        root.push_attribute(("numberOfEventIndicators", "0"));
        w.write_event(Event::Start(root)).unwrap();

        let mut cs = BytesStart::new("CoSimulation");
        cs.push_attribute(("modelIdentifier", self.model_identifier));
        cs.push_attribute(("canHandleVariableCommunicationStepSize", "true"));
        cs.push_attribute(("canInterpolateInputs", "false"));
        cs.push_attribute(("maxOutputDerivativeOrder", "0"));
        cs.push_attribute(("canRunAsynchronuously", "false"));
        cs.push_attribute(("canBeInstantiatedOnlyOncePerProcess", "false"));
        cs.push_attribute(("canNotUseMemoryManagementFunctions", "true"));
        cs.push_attribute(("canGetAndSetFMUstate", "true"));
        cs.push_attribute(("canSerializeFMUstate", "true"));
        cs.push_attribute(("providesDirectionalDerivative", "false"));
        w.write_event(Event::Empty(cs)).unwrap();

        // Units actually used, in table order.
        let used: Vec<&str> = UNITS
            .iter()
            .map(|u| u.0)
            .filter(|u| self.variables.iter().any(|v| matches!(v.kind, Kind::Real { unit: Some(x), .. } if x == *u)))
            .collect();
        if !used.is_empty() {
            w.write_event(Event::Start(BytesStart::new("UnitDefinitions"))).unwrap();
            for name in used {
                let (_, exps, display) = crate::variables::unit(name).unwrap();
                let mut u = BytesStart::new("Unit");
                u.push_attribute(("name", name));
                w.write_event(Event::Start(u)).unwrap();
                let mut base = BytesStart::new("BaseUnit");
                let labels = ["kg", "m", "s", "rad"];
                let strs: Vec<String> = exps.iter().map(|e| e.to_string()).collect();
                for (i, e) in exps.iter().enumerate() {
                    if *e != 0 {
                        base.push_attribute((labels[i], strs[i].as_str()));
                    }
                }
                w.write_event(Event::Empty(base)).unwrap();
                if let Some((dname, factor)) = display {
                    let mut d = BytesStart::new("DisplayUnit");
                    let f = fmt_f64(*factor);
                    d.push_attribute(("name", *dname));
                    d.push_attribute(("factor", f.as_str()));
                    w.write_event(Event::Empty(d)).unwrap();
                }
                w.write_event(Event::End(BytesEnd::new("Unit"))).unwrap();
            }
            w.write_event(Event::End(BytesEnd::new("UnitDefinitions"))).unwrap();
        }

        w.write_event(Event::Start(BytesStart::new("LogCategories"))).unwrap();
        for (name, desc) in LOG_CATEGORIES {
            let mut c = BytesStart::new("Category");
            c.push_attribute(("name", *name));
            c.push_attribute(("description", *desc));
            w.write_event(Event::Empty(c)).unwrap();
        }
        w.write_event(Event::End(BytesEnd::new("LogCategories"))).unwrap();

        let mut de = BytesStart::new("DefaultExperiment");
        let stop = fmt_f64(self.default_stop_time);
        let step = fmt_f64(self.default_step_size);
        de.push_attribute(("startTime", "0"));
        de.push_attribute(("stopTime", stop.as_str()));
        de.push_attribute(("stepSize", step.as_str()));
        w.write_event(Event::Empty(de)).unwrap();

        w.write_event(Event::Start(BytesStart::new("ModelVariables"))).unwrap();
        for (vr, v) in self.variables.iter().enumerate() {
            w.write_event(Event::Comment(BytesText::new(&format!(" index {} ", vr + 1)))).unwrap();
            let vrs = vr.to_string();
            let mut sv = BytesStart::new("ScalarVariable");
            sv.push_attribute(("name", v.name));
            sv.push_attribute(("valueReference", vrs.as_str()));
            sv.push_attribute(("description", v.description));
            sv.push_attribute(("causality", v.causality.as_str()));
            sv.push_attribute(("variability", v.variability().as_str()));
            if let Some(init) = v.initial() {
                sv.push_attribute(("initial", init));
            }
            w.write_event(Event::Start(sv)).unwrap();
            let mut t = BytesStart::new(v.kind.type_name());
            let start = match &v.kind {
                Kind::Real { start, unit } => {
                    if let Some(u) = unit {
                        t.push_attribute(("unit", *u));
                        if let Some((_, _, Some((d, _)))) = crate::variables::unit(u) {
                            t.push_attribute(("displayUnit", *d));
                        }
                    }
                    if let Some((lo, hi)) = v.range {
                        t.push_attribute(("min", fmt_f64(lo).as_str()));
                        t.push_attribute(("max", fmt_f64(hi).as_str()));
                    }
                    fmt_f64(*start)
                }
                Kind::Integer { start } => start.to_string(),
                Kind::Boolean { start } => start.to_string(),
            };
            if v.has_start() {
                t.push_attribute(("start", start.as_str()));
            }
            w.write_event(Event::Empty(t)).unwrap();
            w.write_event(Event::End(BytesEnd::new("ScalarVariable"))).unwrap();
        }
        w.write_event(Event::End(BytesEnd::new("ModelVariables"))).unwrap();

        w.write_event(Event::Start(BytesStart::new("ModelStructure"))).unwrap();
        let outputs: Vec<usize> = (0..self.variables.len())
            .filter(|&i| self.variables[i].causality == Causality::Output)
            .collect();
        for section in ["Outputs", "InitialUnknowns"] {
            if outputs.is_empty() {
                continue;
            }
            w.write_event(Event::Start(BytesStart::new(section))).unwrap();
            for i in &outputs {
                let idx = (i + 1).to_string();
                let mut u = BytesStart::new("Unknown");
                u.push_attribute(("index", idx.as_str()));
                w.write_event(Event::Empty(u)).unwrap();
            }
            w.write_event(Event::End(BytesEnd::new(section))).unwrap();
        }
        w.write_event(Event::End(BytesEnd::new("ModelStructure"))).unwrap();
        w.write_event(Event::End(BytesEnd::new("fmiModelDescription"))).unwrap();
        let mut s = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
        s.push('\n');
        s
    }

    /// `documentation/index.html`: the variable table and the model's documentation text.
    pub fn documentation_html(&self) -> String {
        let esc = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        let mut h = String::new();
        h.push_str(&format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n<h1>{id}</h1>\n<p>{d}</p>\n<p>GUID {g}, version {v}, FMI 2.0 co-simulation.</p>\n",
            id = self.model_identifier,
            d = esc(self.description),
            g = self.guid(),
            v = self.version
        ));
        for para in self.documentation.split("\n\n") {
            h.push_str(&format!("<p>{}</p>\n", esc(para.trim())));
        }
        h.push_str("<table border=\"1\"><tr><th>vr</th><th>name</th><th>causality</th><th>type</th><th>start</th><th>unit</th><th>description</th></tr>\n");
        for (vr, v) in self.variables.iter().enumerate() {
            let (start, unit) = match &v.kind {
                Kind::Real { start, unit } => (fmt_f64(*start), unit.unwrap_or("")),
                Kind::Integer { start } => (start.to_string(), ""),
                Kind::Boolean { start } => (start.to_string(), ""),
            };
            let start = if v.has_start() { start } else { String::new() };
            h.push_str(&format!(
                "<tr><td>{vr}</td><td>{}</td><td>{}</td><td>{}</td><td>{start}</td><td>{unit}</td><td>{}</td></tr>\n",
                v.name,
                v.causality.as_str(),
                v.kind.type_name(),
                esc(v.description)
            ));
        }
        h.push_str("</table>\n</body></html>\n");
        h
    }
}

/// Shortest decimal text that round-trips to the same `f64` (Rust's `Display`), which is
/// valid `xs:double`.
pub fn fmt_f64(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{x:.1}")
    } else {
        format!("{x}")
    }
}
