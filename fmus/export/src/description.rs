//! What an FMU says about itself: [`ModelInfo`], the GUID derived from it (FMI 2.0 `guid`,
//! FMI 3.0 `instantiationToken`), the parts of `modelDescription.xml` both versions write
//! alike, and `documentation/index.html`. The version-specific XML is in
//! [`crate::fmi2::xml`] and [`crate::fmi3::xml`]; all of it is written with quick-xml.

use crate::status::FmiVersion;
pub use crate::variables::fmt_f64;
use crate::variables::{Causality, Kind, Variable, UNITS};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;
use sha2::{Digest, Sha256};

/// Version of the export layer's interface conventions. It enters the GUID, so a change
/// in how variables are exposed changes every GUID. (The GUID's text still starts with the
/// layer's first name, `fmi2-export`, so that renaming the crate changed no GUID.)
pub const LAYER_VERSION: u32 = 1;

/// The log categories every FMU of this layer declares (in both versions).
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusError", "Calls that return Error or Fatal (always reported)"),
    ("logStatusWarning", "Calls that return Warning"),
    ("logCalls", "Every FMI function call and its status"),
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
                    if lo.is_nan() || hi.is_nan() || lo > hi || (v.has_start() && !(lo <= *start && *start <= hi)) {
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
            h.update(format!("{vr};{};{};{ty};{unit};{start:016x}\n", v.name, v.causality.as_str()).as_bytes());
        }
        let d = h.finalize();
        let hex: String = d.iter().take(16).map(|b| format!("{b:02x}")).collect();
        format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
    }

    /// The value reference of FMI 3.0's independent variable `time`: the first after the
    /// table, so that every variable has the same value reference in both versions.
    pub fn time_vr(&self) -> u32 {
        self.variables.len() as u32
    }

    /// The units the variables use, in [`UNITS`] order, plus `extra` (FMI 3.0 adds `s`
    /// for `time`).
    pub(crate) fn units_used(&self, extra: &[&str]) -> Vec<&'static str> {
        UNITS
            .iter()
            .map(|u| u.0)
            .filter(|u| {
                extra.contains(u)
                    || self.variables.iter().any(|v| matches!(v.kind, Kind::Real { unit: Some(x), .. } if x == *u))
            })
            .collect()
    }

    /// Value references of the outputs (both versions' ModelStructure lists them as
    /// Outputs and as InitialUnknowns: all are `initial="calculated"`).
    pub(crate) fn output_vrs(&self) -> Vec<u32> {
        (0..self.variables.len() as u32)
            .filter(|&i| self.variables[i as usize].causality == Causality::Output)
            .collect()
    }

    /// The parts of `modelDescription.xml` that FMI 2.0 and 3.0 write alike, between the
    /// `<CoSimulation>` element and `<ModelVariables>`: `UnitDefinitions`, `LogCategories`
    /// and `DefaultExperiment`.
    pub(crate) fn write_common_sections(&self, w: &mut Xml, extra_units: &[&str]) {
        let used = self.units_used(extra_units);
        if !used.is_empty() {
            w.start("UnitDefinitions", &[]);
            for name in used {
                let (_, exps, display) = crate::variables::unit(name).expect("a unit of UNITS");
                w.start("Unit", &[("name", name.to_string())]);
                let labels = ["kg", "m", "s", "rad"];
                let base: Vec<(&str, String)> = exps
                    .iter()
                    .enumerate()
                    .filter(|(_, e)| **e != 0)
                    .map(|(i, e)| (labels[i], e.to_string()))
                    .collect();
                w.empty("BaseUnit", &base);
                if let Some((dname, factor)) = display {
                    w.empty("DisplayUnit", &[("name", dname.to_string()), ("factor", fmt_f64(*factor))]);
                }
                w.end("Unit");
            }
            w.end("UnitDefinitions");
        }
        w.start("LogCategories", &[]);
        for (name, desc) in LOG_CATEGORIES {
            w.empty("Category", &[("name", name.to_string()), ("description", desc.to_string())]);
        }
        w.end("LogCategories");
        w.empty(
            "DefaultExperiment",
            &[
                ("startTime", "0".to_string()),
                ("stopTime", fmt_f64(self.default_stop_time)),
                ("stepSize", fmt_f64(self.default_step_size)),
            ],
        );
    }

    /// `generationTool`.
    pub(crate) fn generation_tool() -> String {
        format!("fmi-export-layer {}", env!("CARGO_PKG_VERSION"))
    }

    /// `documentation/index.html` of the FMU of `version`: the variable table and the
    /// model's documentation text.
    pub fn documentation_html(&self, version: FmiVersion) -> String {
        let esc = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        let mut h = String::new();
        h.push_str(&format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n<h1>{id}</h1>\n<p>{d}</p>\n<p>{token} {g}, version {v}, FMI {n} co-simulation.</p>\n",
            id = self.model_identifier,
            d = esc(self.description),
            token = match version {
                FmiVersion::V2 => "GUID",
                FmiVersion::V3 => "instantiationToken",
            },
            g = self.guid(),
            v = self.version,
            n = version.number(),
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
                v.kind.base_type().name(version),
                esc(v.description)
            ));
        }
        if version == FmiVersion::V3 {
            h.push_str(&format!(
                "<tr><td>{}</td><td>time</td><td>independent</td><td>Float64</td><td></td><td>s</td><td>Simulation time</td></tr>\n",
                self.time_vr()
            ));
        }
        h.push_str("</table>\n</body></html>\n");
        h
    }
}

/// A small quick-xml writer for the description: elements with attributes in the given
/// order, indented by two spaces.
pub(crate) struct Xml {
    w: Writer<Vec<u8>>,
}

impl Xml {
    /// A document with the XML declaration.
    pub(crate) fn new() -> Self {
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).expect("writing to a Vec");
        Xml { w }
    }
    fn element<'a>(name: &'a str, attrs: &[(&str, String)]) -> BytesStart<'a> {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        e
    }
    /// `<name attrs...>`.
    pub(crate) fn start(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.w.write_event(Event::Start(Self::element(name, attrs))).expect("writing to a Vec");
    }
    /// `<name attrs.../>`.
    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.w.write_event(Event::Empty(Self::element(name, attrs))).expect("writing to a Vec");
    }
    /// `</name>`.
    pub(crate) fn end(&mut self, name: &str) {
        self.w.write_event(Event::End(BytesEnd::new(name))).expect("writing to a Vec");
    }
    /// `<!-- text -->`.
    pub(crate) fn comment(&mut self, text: &str) {
        self.w.write_event(Event::Comment(BytesText::new(text))).expect("writing to a Vec");
    }
    /// The document, with a final newline.
    pub(crate) fn finish(self) -> String {
        let mut s = String::from_utf8(self.w.into_inner()).expect("quick-xml writes UTF-8");
        s.push('\n');
        s
    }
}
