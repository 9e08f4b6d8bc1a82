//! Writing `.ssd` and `.ssv` files as SSP 1.0 XML.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::model::{Connector, Parameter, ParameterBinding, SystemStructure};
use crate::value::Value;

fn esc(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

fn write_connectors(s: &mut String, indent: &str, conns: &[Connector]) {
    if conns.is_empty() {
        return;
    }
    let _ = writeln!(s, "{indent}<ssd:Connectors>");
    for c in conns {
        match c.ty {
            Some(t) => {
                let unit = match &c.unit {
                    Some(u) => format!(" unit=\"{}\"", esc(u)),
                    None => String::new(),
                };
                let _ = writeln!(
                    s,
                    "{indent}  <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{}{unit}/></ssd:Connector>",
                    esc(&c.name),
                    c.kind.as_str(),
                    t.as_str()
                );
            }
            None => {
                let _ =
                    writeln!(s, "{indent}  <ssd:Connector name=\"{}\" kind=\"{}\"/>", esc(&c.name), c.kind.as_str());
            }
        }
    }
    let _ = writeln!(s, "{indent}</ssd:Connectors>");
}

fn write_bindings(s: &mut String, indent: &str, bindings: &[ParameterBinding]) {
    if bindings.is_empty() {
        return;
    }
    let _ = writeln!(s, "{indent}<ssd:ParameterBindings>");
    for b in bindings {
        let prefix = if b.prefix.is_empty() { String::new() } else { format!(" prefix=\"{}\"", esc(&b.prefix)) };
        match &b.source {
            Some(src) => {
                let _ = writeln!(s, "{indent}  <ssd:ParameterBinding source=\"{}\"{prefix}/>", esc(src));
            }
            None => {
                let _ = writeln!(s, "{indent}  <ssd:ParameterBinding{prefix}>");
                let _ = writeln!(s, "{indent}    <ssd:ParameterValues>");
                s.push_str(&ssv_body(&format!("{indent}      "), "inline", &b.parameters));
                let _ = writeln!(s, "{indent}    </ssd:ParameterValues>");
                let _ = writeln!(s, "{indent}  </ssd:ParameterBinding>");
            }
        }
    }
    let _ = writeln!(s, "{indent}</ssd:ParameterBindings>");
}

fn ssv_body(indent: &str, name: &str, params: &[Parameter]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{indent}<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\">",
        esc(name)
    );
    let _ = writeln!(s, "{indent}  <ssv:Parameters>");
    for p in params {
        let (tag, v) = match &p.value {
            Value::Real(v) => ("Real", format!("{v:?}")),
            Value::Integer(v) => ("Integer", v.to_string()),
            Value::Boolean(v) => ("Boolean", v.to_string()),
            Value::String(v) => ("String", esc(v)),
        };
        let _ = writeln!(
            s,
            "{indent}    <ssv:Parameter name=\"{}\"><ssv:{tag} value=\"{v}\"/></ssv:Parameter>",
            esc(&p.name)
        );
    }
    let _ = writeln!(s, "{indent}  </ssv:Parameters>");
    let _ = writeln!(s, "{indent}</ssv:ParameterSet>");
    s
}

/// A complete .ssv document.
pub fn ssv_xml(name: &str, params: &[Parameter]) -> String {
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{}", ssv_body("", name, params))
}

/// How [`SystemStructure::to_xml`] writes the parameter bindings.
#[derive(Debug, Clone, Copy)]
pub enum Bindings<'a> {
    /// As read: every binding of the system and of each component, inline or by source.
    AsRead,
    /// One binding per component, to the `.ssv` this maps it to (which must hold the
    /// component's [`SystemStructure::parameters_for`], with the FMU's variable names:
    /// see [`SystemStructure::component_parameter_sets`]); no system-level bindings. This
    /// is the form libcosim and OMSimulator apply (and it keeps precedence: the values are
    /// the effective ones).
    PerComponent(&'a BTreeMap<String, String>),
}

impl SystemStructure {
    /// Each component's effective parameters as a `.ssv` document with the FMU's variable
    /// names, for [`crate::write::Bindings::PerComponent`]: (component, document); components
    /// without parameters are left out.
    pub fn component_parameter_sets(&self) -> Vec<(String, String)> {
        self.components
            .iter()
            .map(|c| (c.name.clone(), self.parameters_for(&c.name)))
            .filter(|(_, p)| !p.is_empty())
            .map(|(name, p)| {
                let doc = ssv_xml(&name, &p);
                (name, doc)
            })
            .collect()
    }

    /// Write the .ssd as SSP 1.0 XML. `sources` maps component names to the `source` to
    /// write (e.g. `resources/X.fmu` in an .ssp); `bindings` says how parameters are bound.
    pub fn to_xml(&self, sources: &BTreeMap<String, String>, bindings: Bindings<'_>) -> String {
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let _ = writeln!(
            s,
            "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\">",
            esc(&self.name)
        );
        let _ = writeln!(s, "  <ssd:System name=\"{}\">", esc(&self.system_name));
        write_connectors(&mut s, "    ", &self.system_connectors);
        if let Bindings::AsRead = bindings {
            write_bindings(&mut s, "    ", &self.system_bindings);
        }
        let _ = writeln!(s, "    <ssd:Elements>");
        for c in &self.components {
            let src = sources.get(&c.name).unwrap_or(&c.source);
            let _ = writeln!(
                s,
                "      <ssd:Component name=\"{}\" type=\"{}\" source=\"{}\">",
                esc(&c.name),
                esc(&c.component_type),
                esc(src)
            );
            write_connectors(&mut s, "        ", &c.connectors);
            match bindings {
                Bindings::AsRead => write_bindings(&mut s, "        ", &c.bindings),
                Bindings::PerComponent(files) => {
                    if let Some(src) = files.get(&c.name) {
                        let _ = writeln!(s, "        <ssd:ParameterBindings>");
                        let _ = writeln!(s, "          <ssd:ParameterBinding source=\"{}\"/>", esc(src));
                        let _ = writeln!(s, "        </ssd:ParameterBindings>");
                    }
                }
            }
            let _ = writeln!(s, "      </ssd:Component>");
        }
        let _ = writeln!(s, "    </ssd:Elements>");
        if !self.connections.is_empty() {
            let _ = writeln!(s, "    <ssd:Connections>");
            for c in &self.connections {
                let mut line = String::from("      <ssd:Connection");
                if let Some(e) = &c.start.element {
                    let _ = write!(line, " startElement=\"{}\"", esc(e));
                }
                let _ = write!(line, " startConnector=\"{}\"", esc(&c.start.connector));
                if let Some(e) = &c.end.element {
                    let _ = write!(line, " endElement=\"{}\"", esc(e));
                }
                let _ = write!(line, " endConnector=\"{}\"/>", esc(&c.end.connector));
                s.push_str(&line);
                s.push('\n');
            }
            let _ = writeln!(s, "    </ssd:Connections>");
        }
        let _ = writeln!(s, "  </ssd:System>");
        if let Some(d) = &self.default_experiment {
            let mut line = String::from("  <ssd:DefaultExperiment");
            if let Some(t) = d.start_time {
                let _ = write!(line, " startTime=\"{t}\"");
            }
            if let Some(t) = d.stop_time {
                let _ = write!(line, " stopTime=\"{t}\"");
            }
            line.push_str("/>\n");
            s.push_str(&line);
        }
        s.push_str("</ssd:SystemStructureDescription>\n");
        s
    }
}
