//! Reading `.ssd` and `.ssv` files.

use std::path::Path;

use crate::error::{invalid, SspError};
use crate::model::{
    resolve_uri, Component, Connection, Connector, ConnectorType, DefaultExperiment, Endpoint, Kind, Parameter,
    ParameterBinding, SystemStructure,
};
use crate::value::Value;
use crate::xml::{parse_tree, Node};

fn read_text(path: &Path) -> Result<String, SspError> {
    std::fs::read_to_string(path).map_err(|source| SspError::Io { path: path.to_owned(), source })
}

fn parse_f64(path: &Path, what: &str, s: &str) -> Result<f64, SspError> {
    s.trim().parse::<f64>().map_err(|_| invalid(path, format!("{what}: '{s}' is not a number")))
}

fn parse_bool(path: &Path, what: &str, s: &str) -> Result<bool, SspError> {
    match s.trim() {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        _ => Err(invalid(path, format!("{what}: '{s}' is not a Boolean"))),
    }
}

/// Parse the `ssv:Parameters` content of a `ParameterSet` node.
fn parse_parameter_set(path: &Path, set: &Node) -> Result<Vec<Parameter>, SspError> {
    if set.name != "ParameterSet" {
        return Err(invalid(path, format!("expected <ssv:ParameterSet>, found <{}>", set.name)));
    }
    let mut out = Vec::new();
    let Some(params) = set.child("Parameters") else {
        return Ok(out);
    };
    for p in params.children_named("Parameter") {
        let name = p.attr("name").ok_or_else(|| invalid(path, "<ssv:Parameter> without a name"))?.to_owned();
        let what = format!("parameter '{name}'");
        let v = p
            .children
            .iter()
            .find(|c| matches!(c.name.as_str(), "Real" | "Integer" | "Boolean" | "String" | "Enumeration"))
            .ok_or_else(|| invalid(path, format!("{what} has no value element")))?;
        let raw = v.attr("value").ok_or_else(|| invalid(path, format!("{what}: <ssv:{}> without value", v.name)))?;
        let value = match v.name.as_str() {
            "Real" => Value::Real(parse_f64(path, &what, raw)?),
            "Integer" | "Enumeration" => Value::Integer(
                raw.trim().parse::<i64>().map_err(|_| invalid(path, format!("{what}: '{raw}' is not an integer")))?,
            ),
            "Boolean" => Value::Boolean(parse_bool(path, &what, raw)?),
            _ => Value::String(raw.to_owned()),
        };
        out.push(Parameter { name, value });
    }
    Ok(out)
}

/// Read a `.ssv` parameter-values file.
pub fn read_ssv(path: &Path) -> Result<Vec<Parameter>, SspError> {
    let text = read_text(path)?;
    parse_ssv(path, &text)
}

/// Parse the text of a `.ssv` parameter-values file (`path` is only used in messages).
pub fn parse_ssv(path: &Path, text: &str) -> Result<Vec<Parameter>, SspError> {
    let root = parse_tree(path, text)?;
    parse_parameter_set(path, &root)
}

fn parse_connectors(path: &Path, node: Option<&Node>) -> Result<Vec<Connector>, SspError> {
    let mut out = Vec::new();
    let Some(node) = node else { return Ok(out) };
    for c in node.children_named("Connector") {
        let name = c.attr("name").ok_or_else(|| invalid(path, "<ssd:Connector> without a name"))?.to_owned();
        let kind_s = c.attr("kind").ok_or_else(|| invalid(path, format!("connector '{name}' has no kind")))?;
        let kind =
            Kind::parse(kind_s).ok_or_else(|| invalid(path, format!("connector '{name}': unknown kind '{kind_s}'")))?;
        let mut ty = None;
        let mut unit = None;
        for t in &c.children {
            let tt = match t.name.as_str() {
                "Real" => ConnectorType::Real,
                "Integer" => ConnectorType::Integer,
                "Boolean" => ConnectorType::Boolean,
                "String" => ConnectorType::String,
                "Enumeration" => ConnectorType::Enumeration,
                "Binary" => ConnectorType::Binary,
                _ => continue,
            };
            ty = Some(tt);
            unit = t.attr("unit").map(|s| s.to_owned());
        }
        out.push(Connector { name, kind, ty, unit });
    }
    Ok(out)
}

fn parse_bindings(path: &Path, base: &Path, node: Option<&Node>) -> Result<Vec<ParameterBinding>, SspError> {
    let mut out = Vec::new();
    let Some(node) = node else { return Ok(out) };
    for b in node.children_named("ParameterBinding") {
        if let Some(t) = b.attr("type") {
            if t != "application/x-ssp-parameter-set" {
                return Err(invalid(path, format!("ParameterBinding of unsupported type '{t}'")));
            }
        }
        let prefix = b.attr("prefix").unwrap_or("").to_owned();
        let source = b.attr("source").map(|s| s.to_owned());
        let parameters = match (&source, b.child("ParameterValues")) {
            (Some(src), None) => {
                let p = resolve_uri(base, src);
                read_ssv(&p)?
            }
            (None, Some(values)) => match values.children.first() {
                Some(set) => parse_parameter_set(path, set)?,
                None => Vec::new(),
            },
            (Some(_), Some(_)) => {
                return Err(invalid(path, "ParameterBinding has both a source and inline ParameterValues"))
            }
            (None, None) => {
                return Err(invalid(path, "ParameterBinding has neither a source nor inline ParameterValues"))
            }
        };
        if b.child("ParameterMapping").is_some() {
            return Err(invalid(path, "ParameterMapping is not supported"));
        }
        out.push(ParameterBinding { source, prefix, parameters });
    }
    Ok(out)
}

impl SystemStructure {
    /// Read a `SystemStructure.ssd` (and the `.ssv` files it references).
    pub fn read(path: &Path) -> Result<SystemStructure, SspError> {
        let text = read_text(path)?;
        Self::parse(path, &text)
    }

    /// Parse .ssd text; `path` names the file in messages and is the base for sources.
    pub fn parse(path: &Path, text: &str) -> Result<SystemStructure, SspError> {
        let base = path.parent().unwrap_or(Path::new(".")).to_owned();
        let root = parse_tree(path, text)?;
        if root.name != "SystemStructureDescription" {
            return Err(invalid(
                path,
                format!(
                    "not an SSP system structure: root element is <{}>, expected <ssd:SystemStructureDescription>",
                    root.name
                ),
            ));
        }
        match root.attr("version") {
            Some(v) if v.starts_with("1.") => {}
            Some(v) => return Err(invalid(path, format!("unsupported SSP version '{v}' (need 1.0)"))),
            None => return Err(invalid(path, "missing version attribute")),
        }
        let name = root.attr("name").unwrap_or("").to_owned();
        let system = root.child("System").ok_or_else(|| invalid(path, "no <ssd:System> element"))?;
        let system_name = system.attr("name").unwrap_or("").to_owned();
        let system_connectors = parse_connectors(path, system.child("Connectors"))?;
        let system_bindings = parse_bindings(path, &base, system.child("ParameterBindings"))?;
        let mut components = Vec::new();
        if let Some(elements) = system.child("Elements") {
            for e in &elements.children {
                match e.name.as_str() {
                    "Component" => {
                        let cname =
                            e.attr("name").ok_or_else(|| invalid(path, "<ssd:Component> without a name"))?.to_owned();
                        let source = e
                            .attr("source")
                            .ok_or_else(|| invalid(path, format!("component '{cname}' has no source")))?
                            .to_owned();
                        let component_type = e.attr("type").unwrap_or("application/x-fmu-sharedlibrary").to_owned();
                        if component_type != "application/x-fmu-sharedlibrary" {
                            return Err(invalid(
                                path,
                                format!("component '{cname}': type '{component_type}' is not supported (only FMUs)"),
                            ));
                        }
                        if components.iter().any(|c: &Component| c.name == cname) {
                            return Err(invalid(path, format!("two components are named '{cname}'")));
                        }
                        let connectors = parse_connectors(path, e.child("Connectors"))?;
                        let bindings = parse_bindings(path, &base, e.child("ParameterBindings"))?;
                        components.push(Component { name: cname, source, component_type, connectors, bindings });
                    }
                    "System" => {
                        return Err(invalid(path, "nested systems are not supported"));
                    }
                    "SignalDictionaryReference" => {
                        return Err(invalid(path, "signal dictionaries are not supported"));
                    }
                    _ => {}
                }
            }
        }
        let mut connections = Vec::new();
        if let Some(conns) = system.child("Connections") {
            for c in conns.children_named("Connection") {
                let get = |a: &str| {
                    c.attr(a)
                        .map(|s| s.to_owned())
                        .ok_or_else(|| invalid(path, format!("<ssd:Connection> without {a}")))
                };
                let start = Endpoint {
                    element: c.attr("startElement").map(|s| s.to_owned()),
                    connector: get("startConnector")?,
                };
                let end =
                    Endpoint { element: c.attr("endElement").map(|s| s.to_owned()), connector: get("endConnector")? };
                if c.child("LinearTransformation").is_some()
                    || c.child("BooleanMappingTransformation").is_some()
                    || c.child("IntegerMappingTransformation").is_some()
                    || c.child("EnumerationMappingTransformation").is_some()
                {
                    return Err(invalid(
                        path,
                        format!("connection {start} -> {end}: transformations are not supported"),
                    ));
                }
                connections.push(Connection { start, end });
            }
        }
        let default_experiment = match root.child("DefaultExperiment") {
            Some(d) => Some(DefaultExperiment {
                start_time: d
                    .attr("startTime")
                    .map(|s| parse_f64(path, "DefaultExperiment startTime", s))
                    .transpose()?,
                stop_time: d.attr("stopTime").map(|s| parse_f64(path, "DefaultExperiment stopTime", s)).transpose()?,
            }),
            None => None,
        };
        let ss = SystemStructure {
            path: path.to_owned(),
            name,
            system_name,
            system_connectors,
            system_bindings,
            components,
            connections,
            default_experiment,
        };
        ss.check()?;
        Ok(ss)
    }

    /// Structural checks that need no FMU: connection ends exist and are declared.
    fn check(&self) -> Result<(), SspError> {
        for conn in &self.connections {
            for (end, which) in [(&conn.start, "start"), (&conn.end, "end")] {
                match &end.element {
                    Some(el) => {
                        let Some(c) = self.component(el) else {
                            return Err(invalid(
                                &self.path,
                                format!(
                                    "connection {} -> {}: {which} element '{el}' is not a component of the system",
                                    conn.start, conn.end
                                ),
                            ));
                        };
                        if !c.connectors.is_empty() && !c.connectors.iter().any(|k| k.name == end.connector) {
                            return Err(invalid(
                                &self.path,
                                format!(
                                    "connection {} -> {}: component '{el}' declares no connector '{}'",
                                    conn.start, conn.end, end.connector
                                ),
                            ));
                        }
                    }
                    None => {
                        if !self.system_connectors.iter().any(|k| k.name == end.connector) {
                            return Err(invalid(
                                &self.path,
                                format!(
                                    "connection {} -> {}: the system has no connector '{}'",
                                    conn.start, conn.end, end.connector
                                ),
                            ));
                        }
                    }
                }
            }
        }
        // one driver per input
        for (i, a) in self.connections.iter().enumerate() {
            for b in &self.connections[i + 1..] {
                if a.end == b.end {
                    return Err(invalid(
                        &self.path,
                        format!("input {} is driven by two connections ({} and {})", a.end, a.start, b.start),
                    ));
                }
            }
        }
        Ok(())
    }
}
