//! Reading an FMI 3.0 `modelDescription.xml` (with quick-xml): what the host needs of it.
//!
//! The `fmi` crate 0.8 parses FMI 3.0 model descriptions strictly and refuses attributes
//! the standard allows on `Float64` variables (`unit`, `displayUnit`, `quantity`,
//! `nominal`, ...), so it cannot import most FMI 3.0 FMUs (ours and the Modelica
//! Reference FMUs among them). This reader takes the co-simulation interface, the
//! default experiment and the variables, and ignores what the host does not use.

use std::collections::HashMap;

use crate::var::{Causality, Initial, Variability};
use quick_xml::events::{BytesStart, Event};

use crate::var::{VarInfo, VarType};
use ssp::Value;

/// The parts of an FMI 3.0 model description the host uses.
#[derive(Debug, Clone, Default)]
pub struct ModelDescription3 {
    pub fmi_version: String,
    pub instantiation_token: String,
    /// `None`: no `<CoSimulation>` element.
    pub co_simulation: Option<CoSimulation3>,
    pub default_tolerance: Option<f64>,
    pub default_start_time: Option<f64>,
    pub variables: Vec<VarInfo>,
}

/// The `<CoSimulation>` attributes the host uses.
#[derive(Debug, Clone, Default)]
pub struct CoSimulation3 {
    pub model_identifier: String,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub only_once_per_process: bool,
}

impl ModelDescription3 {
    /// `canBeInstantiatedOnlyOncePerProcess` of the co-simulation interface.
    pub fn can_be_instantiated_only_once_per_process(&self) -> bool {
        self.co_simulation.as_ref().is_some_and(|c| c.only_once_per_process)
    }
}

fn attrs(e: &BytesStart) -> Result<HashMap<String, String>, String> {
    let mut m = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| e.to_string())?;
        let v = a.unescape_value().map_err(|e| e.to_string())?.into_owned();
        m.insert(String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned(), v);
    }
    Ok(m)
}

fn flag(a: &HashMap<String, String>, k: &str) -> bool {
    a.get(k).is_some_and(|v| v == "true")
}

fn num(a: &HashMap<String, String>, k: &str) -> Option<f64> {
    a.get(k).and_then(|v| v.trim().parse().ok())
}

fn causality(s: Option<&str>) -> Result<Causality, String> {
    Ok(match s.unwrap_or("local") {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        // can only be set in configuration mode, which the host does not use
        "structuralParameter" => Causality::Local,
        other => return Err(format!("unknown causality '{other}'")),
    })
}

fn variability(s: Option<&str>, ty: &str) -> Result<Variability, String> {
    Ok(match s {
        Some("constant") => Variability::Constant,
        Some("fixed") => Variability::Fixed,
        Some("tunable") => Variability::Tunable,
        Some("discrete") => Variability::Discrete,
        Some("continuous") => Variability::Continuous,
        None if ty.starts_with("Float") => Variability::Continuous,
        None => Variability::Discrete,
        Some(other) => return Err(format!("unknown variability '{other}'")),
    })
}

fn initial(s: Option<&str>) -> Result<Option<Initial>, String> {
    Ok(match s {
        None => None,
        Some("exact") => Some(Initial::Exact),
        Some("approx") => Some(Initial::Approx),
        Some("calculated") => Some(Initial::Calculated),
        Some(other) => return Err(format!("unknown initial '{other}'")),
    })
}

const TYPES: [&str; 14] = [
    "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Boolean",
    "String", "Binary", "Clock",
];

/// A variable element: its type and attributes, arrays (a `<Dimension>` child) marked.
fn variable(tag: &str, a: &HashMap<String, String>, array: bool) -> Result<VarInfo, String> {
    let name = a.get("name").ok_or("a variable without a name")?.clone();
    let vr: u32 = a
        .get("valueReference")
        .and_then(|v| v.trim().parse().ok())
        .ok_or_else(|| format!("variable '{name}' has no valid valueReference"))?;
    let start = a.get("start").map(|s| s.split_whitespace().next().unwrap_or("").to_owned());
    let (ty, start) = match (tag, array) {
        (_, true) => (VarType::Other(tag_name(tag, true)), None),
        ("Float64", _) => (VarType::Real, start.and_then(|s| s.parse().ok()).map(Value::Real)),
        ("Int32", _) => (VarType::Integer, start.and_then(|s| s.parse().ok()).map(Value::Integer)),
        ("Boolean", _) => (VarType::Boolean, start.map(|s| Value::Boolean(s == "true" || s == "1"))),
        ("String", _) => (VarType::String, None),
        (t, _) => (VarType::Other(tag_name(t, false)), None),
    };
    Ok(VarInfo {
        causality: causality(a.get("causality").map(String::as_str)).map_err(|e| format!("variable '{name}': {e}"))?,
        variability: variability(a.get("variability").map(String::as_str), tag)
            .map_err(|e| format!("variable '{name}': {e}"))?,
        initial: initial(a.get("initial").map(String::as_str)).map_err(|e| format!("variable '{name}': {e}"))?,
        min: num(a, "min"),
        max: num(a, "max"),
        name,
        vr,
        ty,
        start,
    })
}

fn tag_name(t: &str, array: bool) -> &'static str {
    let i = TYPES.iter().position(|x| *x == t).unwrap_or(0);
    const ARRAYS: [&str; 14] = [
        "Float32 array",
        "Float64 array",
        "Int8 array",
        "UInt8 array",
        "Int16 array",
        "UInt16 array",
        "Int32 array",
        "UInt32 array",
        "Int64 array",
        "UInt64 array",
        "Boolean array",
        "String array",
        "Binary array",
        "Clock array",
    ];
    if array {
        ARRAYS[i]
    } else {
        TYPES[i]
    }
}

/// Parse an FMI 3.0 model description.
pub fn parse(xml: &str) -> Result<ModelDescription3, String> {
    let mut md = ModelDescription3::default();
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut depth_in_vars: Option<usize> = None;
    let mut depth = 0usize;
    // the variable being read (its element is open) and whether it has a Dimension
    let mut open: Option<(String, HashMap<String, String>, bool, usize)> = None;
    loop {
        let ev = reader.read_event().map_err(|e| format!("malformed XML: {e}"))?;
        let (e, empty) = match &ev {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if let Some((tag, a, array, d)) = open.take() {
                    if d == depth {
                        md.variables.push(variable(&tag, &a, array)?);
                    } else {
                        open = Some((tag, a, array, d));
                    }
                }
                if depth_in_vars.is_some_and(|d| d == depth) {
                    depth_in_vars = None;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let e = e.expect("a start or empty element");
        let tag = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
        let a = attrs(&e)?;
        match tag.as_str() {
            "fmiModelDescription" => {
                md.fmi_version = a.get("fmiVersion").cloned().unwrap_or_default();
                md.instantiation_token = a.get("instantiationToken").cloned().unwrap_or_default();
            }
            "CoSimulation" => {
                md.co_simulation = Some(CoSimulation3 {
                    model_identifier: a
                        .get("modelIdentifier")
                        .cloned()
                        .ok_or("<CoSimulation> without a modelIdentifier")?,
                    can_get_and_set_fmu_state: flag(&a, "canGetAndSetFMUState"),
                    can_serialize_fmu_state: flag(&a, "canSerializeFMUState"),
                    can_handle_variable_communication_step_size: flag(&a, "canHandleVariableCommunicationStepSize"),
                    only_once_per_process: flag(&a, "canBeInstantiatedOnlyOncePerProcess"),
                })
            }
            "DefaultExperiment" => {
                md.default_tolerance = num(&a, "tolerance");
                md.default_start_time = num(&a, "startTime");
            }
            "ModelVariables" => depth_in_vars = Some(depth),
            "Dimension" => {
                if let Some(o) = open.as_mut() {
                    o.2 = true;
                }
            }
            t if depth_in_vars.is_some_and(|d| depth == d + 1) && TYPES.contains(&t) => {
                if empty {
                    md.variables.push(variable(t, &a, false)?);
                } else {
                    open = Some((tag.clone(), a, false, depth));
                }
            }
            _ => {}
        }
        if !empty {
            depth += 1;
        }
    }
    if !md.fmi_version.starts_with("3.") {
        return Err(format!("fmiVersion '{}' is not 3.x", md.fmi_version));
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_interface_and_the_variables() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{abc}">
  <CoSimulation modelIdentifier="M" canGetAndSetFMUState="true" canSerializeFMUState="false"/>
  <UnitDefinitions><Unit name="rad"/></UnitDefinitions>
  <DefaultExperiment startTime="0.5" tolerance="1e-6" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="9" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="0" causality="output" unit="rad" displayUnit="deg" nominal="2" min="-1" max="1"/>
    <Int32 name="n" valueReference="1" causality="parameter" variability="fixed" start="4" max="8"/>
    <Boolean name="b" valueReference="2" causality="input" start="true"/>
    <Float64 name="v" valueReference="3" causality="output"><Dimension start="3"/></Float64>
    <UInt8 name="u" valueReference="4" causality="structuralParameter" variability="fixed" start="1"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="0"/></ModelStructure>
</fmiModelDescription>"#;
        let md = parse(xml).unwrap();
        assert_eq!(md.instantiation_token, "{abc}");
        let cs = md.co_simulation.unwrap();
        assert_eq!(cs.model_identifier, "M");
        assert!(cs.can_get_and_set_fmu_state && !cs.can_serialize_fmu_state);
        assert_eq!((md.default_start_time, md.default_tolerance), (Some(0.5), Some(1e-6)));
        let v: Vec<(&str, VarType)> = md.variables.iter().map(|v| (v.name.as_str(), v.ty)).collect();
        assert_eq!(
            v,
            [
                ("time", VarType::Real),
                ("x", VarType::Real),
                ("n", VarType::Integer),
                ("b", VarType::Boolean),
                ("v", VarType::Other("Float64 array")),
                ("u", VarType::Other("UInt8")),
            ]
        );
        let x = &md.variables[1];
        assert_eq!(
            (x.causality, x.variability, x.min, x.max),
            (Causality::Output, Variability::Continuous, Some(-1.0), Some(1.0))
        );
        assert_eq!(md.variables[2].start, Some(Value::Integer(4)));
        assert_eq!(md.variables[2].variability, Variability::Fixed);
        assert_eq!(md.variables[3].start, Some(Value::Boolean(true)));
        assert_eq!(md.variables[3].variability, Variability::Discrete);
        assert_eq!(md.variables[5].causality, Causality::Local);
        assert!(parse(&xml.replace("fmiVersion=\"3.0\"", "fmiVersion=\"2.0\"")).is_err());
        assert!(parse(&xml.replace("causality=\"output\" unit", "causality=\"outptu\" unit"))
            .unwrap_err()
            .contains("outptu"));
    }
}
