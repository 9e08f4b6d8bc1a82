//! The parsed system: components, connectors, connections, parameter bindings.

use std::path::{Path, PathBuf};

use crate::error::{invalid, SspError};
use crate::value::{SetArg, Value};

/// Connector kind (SSP 1.0 `kind` attribute).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
    InOut,
    Unspecified,
}

impl Kind {
    pub(crate) fn parse(s: &str) -> Option<Kind> {
        Some(match s {
            "input" => Kind::Input,
            "output" => Kind::Output,
            "parameter" => Kind::Parameter,
            "calculatedParameter" => Kind::CalculatedParameter,
            "inout" => Kind::InOut,
            "unspecified" => Kind::Unspecified,
            _ => return None,
        })
    }
    pub fn as_str(&self) -> &'static str {
        match self {
            Kind::Input => "input",
            Kind::Output => "output",
            Kind::Parameter => "parameter",
            Kind::CalculatedParameter => "calculatedParameter",
            Kind::InOut => "inout",
            Kind::Unspecified => "unspecified",
        }
    }
}

/// Connector type (`ssc:Real` etc.).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
    Binary,
}

impl ConnectorType {
    pub fn as_str(&self) -> &'static str {
        match self {
            ConnectorType::Real => "Real",
            ConnectorType::Integer => "Integer",
            ConnectorType::Boolean => "Boolean",
            ConnectorType::String => "String",
            ConnectorType::Enumeration => "Enumeration",
            ConnectorType::Binary => "Binary",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: Kind,
    /// `None` when the connector declares no type element.
    pub ty: Option<ConnectorType>,
    pub unit: Option<String>,
}

/// One parameter of a parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: Value,
}

/// A `ssd:ParameterBinding`: either inline values or a `.ssv` file, with an optional prefix.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBinding {
    /// The `source` attribute as written (relative to the .ssd), if any.
    pub source: Option<String>,
    pub prefix: String,
    /// The parameters after loading the source (or the inline `ParameterValues`).
    pub parameters: Vec<Parameter>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    /// The `source` attribute (an FMU, relative to the .ssd's folder).
    pub source: String,
    pub component_type: String,
    pub connectors: Vec<Connector>,
    pub bindings: Vec<ParameterBinding>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Endpoint {
    /// `None`: a connector of the system itself.
    pub element: Option<String>,
    pub connector: String,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.element {
            Some(e) => write!(f, "{e}.{}", self.connector),
            None => write!(f, "{}", self.connector),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start: Endpoint,
    pub end: Endpoint,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
}

/// A parsed SystemStructure.ssd (one flat system).
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    /// The file it was read from (for messages) and the folder sources are relative to.
    pub path: PathBuf,
    pub name: String,
    pub system_name: String,
    pub system_connectors: Vec<Connector>,
    pub system_bindings: Vec<ParameterBinding>,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub default_experiment: Option<DefaultExperiment>,
}

/// Resolve a relative URI (or `file:` URI) against a folder.
pub fn resolve_uri(base: &Path, uri: &str) -> PathBuf {
    let s = uri.strip_prefix("file://").unwrap_or(uri);
    let s = s.strip_prefix("file:").unwrap_or(s);
    let p = Path::new(s);
    if p.is_absolute() {
        p.to_owned()
    } else {
        base.join(p)
    }
}

impl SystemStructure {
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    /// Folder that relative sources are resolved against.
    pub fn base_dir(&self) -> PathBuf {
        self.path.parent().unwrap_or(Path::new(".")).to_owned()
    }

    /// The FMU file of a component.
    pub fn source_path(&self, component: &Component) -> PathBuf {
        resolve_uri(&self.base_dir(), &component.source)
    }

    /// The effective parameters of one component, in application order.
    ///
    /// Precedence (later wins): the component's own bindings in document order, then
    /// the system's bindings in document order (SSP: bindings at a higher level override
    /// those at a lower level). In a system binding a parameter named
    /// `<prefix><component>.<variable>` applies to that component.
    pub fn parameters_for(&self, component: &str) -> Vec<Parameter> {
        let mut map: Vec<Parameter> = Vec::new();
        let mut put = |name: &str, value: &Value| {
            if let Some(p) = map.iter_mut().find(|p| p.name == name) {
                p.value = value.clone();
            } else {
                map.push(Parameter { name: name.to_owned(), value: value.clone() });
            }
        };
        if let Some(c) = self.component(component) {
            for b in &c.bindings {
                for p in &b.parameters {
                    let n = p.name.strip_prefix(b.prefix.as_str()).unwrap_or(&p.name);
                    put(n, &p.value);
                }
            }
        }
        let dotted = format!("{component}.");
        for b in &self.system_bindings {
            for p in &b.parameters {
                let n = p.name.strip_prefix(b.prefix.as_str()).unwrap_or(&p.name);
                if let Some(v) = n.strip_prefix(&dotted) {
                    put(v, &p.value);
                }
            }
        }
        map
    }

    /// [`SystemStructure::apply_set`] for arguments as written (`COMPONENT.NAME=VALUE`, see
    /// [`parse_set`](crate::parse_set)): every argument is parsed before any is applied, and a malformed one
    /// is named with this system's file.
    pub fn apply_set_args(&mut self, args: &[String]) -> Result<(), SspError> {
        let parsed: Vec<SetArg> =
            args.iter().map(|a| SetArg::parse(a).map_err(|m| invalid(&self.path, m))).collect::<Result<_, _>>()?;
        self.apply_set(&parsed)
    }

    /// Apply parsed `--set` arguments in order (see [`SystemStructure::set_parameter`]).
    pub fn apply_set(&mut self, args: &[SetArg]) -> Result<(), SspError> {
        for a in args {
            self.set_parameter(&a.component, &a.name, a.value.clone())?;
        }
        Ok(())
    }

    /// Override one parameter from the command line (`--set component.name=value`): a
    /// system-level binding appended after every other, so it takes precedence over the
    /// component's and the system's own bindings. The component must exist; whether its
    /// FMU has the variable is checked when the system is built.
    pub fn set_parameter(&mut self, component: &str, name: &str, value: Value) -> Result<(), SspError> {
        if self.component(component).is_none() {
            let names: Vec<&str> = self.components.iter().map(|c| c.name.as_str()).collect();
            return Err(invalid(
                &self.path,
                format!(
                    "--set {component}.{name}: the system has no component '{component}' (it has: {})",
                    names.join(", ")
                ),
            ));
        }
        self.system_bindings.push(ParameterBinding {
            source: None,
            prefix: String::new(),
            parameters: vec![Parameter { name: format!("{component}.{name}"), value }],
        });
        Ok(())
    }

    /// Parameters of system bindings that name no component of the system.
    pub fn dangling_parameters(&self) -> Vec<String> {
        let mut out = Vec::new();
        for b in &self.system_bindings {
            for p in &b.parameters {
                let n = p.name.strip_prefix(b.prefix.as_str()).unwrap_or(&p.name);
                let known = self.components.iter().any(|c| n.starts_with(&format!("{}.", c.name)));
                if !known {
                    out.push(p.name.clone());
                }
            }
        }
        out
    }

    /// Every effective parameter as `component.variable` (for one flat .ssv).
    pub fn all_parameters(&self) -> Vec<Parameter> {
        let mut out = Vec::new();
        for c in &self.components {
            for p in self.parameters_for(&c.name) {
                out.push(Parameter { name: format!("{}.{}", c.name, p.name), value: p.value });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::value::parse_set;

    const SSD: &str = r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="t">
  <ssd:System name="s">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
        <ssv:Parameter name="plant.kp"><ssv:Real value="800.0"/></ssv:Parameter>
        <ssv:Parameter name="plant.kd"><ssv:Real value="40.0"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="plant" source="p.fmu"/>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>"#;

    #[test]
    fn set_values_are_typed_by_their_spelling() {
        let p = |s: &str| parse_set(s).unwrap();
        assert_eq!(p("learner.eta=0.05"), ("learner".into(), "eta".into(), Value::Real(0.05)));
        assert_eq!(p("plant.finger_joints=4"), ("plant".into(), "finger_joints".into(), Value::Integer(4)));
        assert_eq!(
            p(" learner.dense_updates = true"),
            ("learner".into(), "dense_updates".into(), Value::Boolean(true))
        );
        assert_eq!(p("plant.kp=-1e3"), ("plant".into(), "kp".into(), Value::Real(-1000.0)));
        assert_eq!(p("a.b=hello world"), ("a".into(), "b".into(), Value::String("hello world".into())));
        // The variable name keeps its own dots (only the first separates the component).
        assert_eq!(p("a.b.c=1").1, "b.c");
        for (bad, why) in [
            ("learner.eta", "no '='"),
            ("eta=0.1", "no '.'"),
            (".eta=1", "empty component"),
            ("learner.=1", "empty component"),
            ("learner.eta=", "empty value"),
            ("learner.eta=inf", "not finite"),
            ("learner.eta=NaN", "not finite"),
        ] {
            let e = parse_set(bad).unwrap_err();
            assert!(e.contains(why) && e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn set_parameter_overrides_the_systems_binding() {
        let mut ss = SystemStructure::parse(Path::new("t.ssd"), SSD).unwrap();
        let get = |ss: &SystemStructure, n: &str| {
            ss.parameters_for("plant").into_iter().find(|p| p.name == n).map(|p| p.value)
        };
        assert_eq!(get(&ss, "kp"), Some(Value::Real(800.0)));
        ss.set_parameter("plant", "kp", Value::Real(100.0)).unwrap();
        ss.set_parameter("plant", "finger_joints", Value::Integer(0)).unwrap();
        assert_eq!(get(&ss, "kp"), Some(Value::Real(100.0)));
        assert_eq!(get(&ss, "kd"), Some(Value::Real(40.0)));
        assert_eq!(get(&ss, "finger_joints"), Some(Value::Integer(0)));
        // The last of two overrides of the same parameter wins.
        ss.set_parameter("plant", "kp", Value::Real(5.0)).unwrap();
        assert_eq!(get(&ss, "kp"), Some(Value::Real(5.0)));
        assert!(ss.dangling_parameters().is_empty());
        let e = ss.set_parameter("learner", "eta", Value::Real(0.1)).unwrap_err().to_string();
        assert!(e.contains("no component 'learner'") && e.contains("it has: plant"), "{e}");
    }
}
