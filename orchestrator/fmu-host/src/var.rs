//! The variables of a model description (FMI 2.0 or 3.0), as the host uses them.

use fmi::schema::fmi2;

use ssp::Value;

/// A variable's causality, in FMI 2.0's names (FMI 3.0's `structuralParameter` is read as
/// `Local`: it can only be set in configuration mode, which the host does not use).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// A variable's variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// A variable's `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl From<fmi2::Causality> for Causality {
    fn from(c: fmi2::Causality) -> Causality {
        match c {
            fmi2::Causality::Parameter => Causality::Parameter,
            fmi2::Causality::CalculatedParameter => Causality::CalculatedParameter,
            fmi2::Causality::Input => Causality::Input,
            fmi2::Causality::Output => Causality::Output,
            fmi2::Causality::Local => Causality::Local,
            fmi2::Causality::Independent => Causality::Independent,
        }
    }
}

impl From<fmi2::Variability> for Variability {
    fn from(v: fmi2::Variability) -> Variability {
        match v {
            fmi2::Variability::Constant => Variability::Constant,
            fmi2::Variability::Fixed => Variability::Fixed,
            fmi2::Variability::Tunable => Variability::Tunable,
            fmi2::Variability::Discrete => Variability::Discrete,
            fmi2::Variability::Continuous => Variability::Continuous,
        }
    }
}

impl From<fmi2::Initial> for Initial {
    fn from(i: fmi2::Initial) -> Initial {
        match i {
            fmi2::Initial::Exact => Initial::Exact,
            fmi2::Initial::Approx => Initial::Approx,
            fmi2::Initial::Calculated => Initial::Calculated,
        }
    }
}

/// Variable type, in FMI 2.0's names (FMI 3.0: Float64 is Real, Int32 is Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
    /// A type the host does not exchange (FMI 3.0's other types and arrays), by name.
    Other(&'static str),
}

impl VarType {
    pub fn as_str(&self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
            VarType::Other(n) => n,
        }
    }
    /// Types that share a store (Enumeration is an Integer in FMI 2.0).
    pub fn storage(&self) -> VarType {
        match self {
            VarType::Enumeration => VarType::Integer,
            t => *t,
        }
    }
}

#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub ty: VarType,
    pub start: Option<Value>,
    /// The declared `min` and `max` of a Real, Integer or Enumeration variable.
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// A value converted to a variable's type (see [`VarInfo::coerce`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Typed {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl VarInfo {
    /// The effective `initial` (FMI 2.0 table of defaults when absent).
    pub fn effective_initial(&self) -> Option<Initial> {
        if let Some(i) = self.initial {
            return Some(i);
        }
        match (&self.causality, self.variability) {
            (Causality::Input, _) | (Causality::Independent, _) => None,
            (_, Variability::Constant) => Some(Initial::Exact),
            (Causality::Parameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output, _) => Some(Initial::Calculated),
            (Causality::Local, _) => Some(Initial::Calculated),
        }
    }
    /// Can be set before fmi2EnterInitializationMode (fmpy's `settable_in_instantiated`).
    pub fn settable_in_instantiated(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant
                && matches!(self.effective_initial(), Some(Initial::Exact | Initial::Approx)))
    }
    /// Can be set in initialization mode (fmpy's `settable_in_initialization_mode`).
    pub fn settable_in_initialization_mode(&self) -> bool {
        self.causality == Causality::Input
            || (self.variability != Variability::Constant && matches!(self.effective_initial(), Some(Initial::Exact)))
    }
    pub fn describe(&self) -> String {
        format!("{} {}", causality_str(&self.causality), self.ty.as_str())
    }

    /// `value` converted to this variable's type where FMI allows it: a Real variable
    /// takes a Real or an Integer; an Integer (or Enumeration) an Integer or an integral
    /// Real; a Boolean a Boolean or a number (non-zero is true); a String anything (as
    /// text). The error names the variable, its type and the value.
    pub fn coerce(&self, value: &Value) -> Result<Typed, String> {
        let mismatch =
            || format!("{} ({}) cannot take the {} value {value}", self.name, self.describe(), value.type_name());
        Ok(match self.ty {
            VarType::Real => Typed::Real(value.as_f64().ok_or_else(mismatch)?),
            VarType::Integer | VarType::Enumeration => Typed::Integer(match value {
                Value::Integer(i) => i32::try_from(*i).map_err(|_| mismatch())?,
                Value::Real(r) if r.fract() == 0.0 && r.abs() < 2.1e9 => *r as i32,
                _ => return Err(mismatch()),
            }),
            VarType::Boolean => Typed::Boolean(match value {
                Value::Boolean(b) => *b,
                Value::Integer(i) => *i != 0,
                Value::Real(r) => *r != 0.0,
                _ => return Err(mismatch()),
            }),
            VarType::String => Typed::String(match value {
                Value::String(s) => s.clone(),
                other => other.to_string(),
            }),
            VarType::Other(_) => return Err(mismatch()),
        })
    }

    /// [`Self::coerce`], and a number within the declared `min` and `max`.
    pub fn check(&self, value: &Value) -> Result<Typed, String> {
        let t = self.coerce(value)?;
        let x = match &t {
            Typed::Real(x) => *x,
            Typed::Integer(i) => *i as f64,
            _ => return Ok(t),
        };
        let below = self.min.is_some_and(|m| x < m);
        let above = self.max.is_some_and(|m| x > m);
        if below || above {
            let bound = |b: Option<f64>| b.map(|v| v.to_string()).unwrap_or_else(|| "-".into());
            return Err(format!(
                "{} = {value} is outside its declared range [{}, {}]",
                self.name,
                bound(self.min),
                bound(self.max)
            ));
        }
        Ok(t)
    }
}

/// The `min` and `max` attributes of each ScalarVariable of a modelDescription.xml
/// (the `fmi` crate's schema does not keep them), by variable name.
pub fn declared_ranges(xml: &str) -> std::collections::HashMap<String, (Option<f64>, Option<f64>)> {
    use quick_xml::events::Event;
    let mut out = std::collections::HashMap::new();
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut current: Option<String> = None;
    loop {
        let e = match reader.read_event() {
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) => e,
            Ok(Event::Eof) | Err(_) => break,
            _ => continue,
        };
        let attr = |n: &[u8]| {
            e.attributes()
                .flatten()
                .find(|a| a.key.local_name().as_ref() == n)
                .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
        };
        let num = |n: &[u8]| attr(n).and_then(|s| s.trim().parse::<f64>().ok());
        match e.local_name().as_ref() {
            b"ScalarVariable" => current = attr(b"name"),
            // FMI 2.0: the type element inside the ScalarVariable
            b"Real" | b"Integer" | b"Enumeration" => {
                if let Some(name) = current.take() {
                    out.insert(name, (num(b"min"), num(b"max")));
                }
            }
            // FMI 3.0: the variable element itself
            b"Float64" | b"Float32" | b"Int32" | b"Int8" | b"Int16" | b"Int64" | b"UInt8" | b"UInt16" | b"UInt32"
            | b"UInt64" => {
                if let Some(name) = attr(b"name") {
                    out.insert(name, (num(b"min"), num(b"max")));
                }
            }
            _ => {}
        }
    }
    out
}

pub fn causality_str(c: &Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(ty: VarType, min: Option<f64>, max: Option<f64>) -> VarInfo {
        VarInfo {
            name: "x".into(),
            vr: 0,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            ty,
            start: None,
            min,
            max,
        }
    }

    #[test]
    fn coerce_follows_fmi_conversions_and_check_the_range() {
        let r = var(VarType::Real, Some(0.0), Some(1.0));
        assert_eq!(r.check(&Value::Integer(1)), Ok(Typed::Real(1.0)));
        assert!(r.check(&Value::Real(1.5)).unwrap_err().contains("outside its declared range [0, 1]"));
        assert!(r.check(&Value::Boolean(true)).unwrap_err().contains("Boolean value true"));
        let i = var(VarType::Integer, None, Some(4.0));
        assert_eq!(i.check(&Value::Real(3.0)), Ok(Typed::Integer(3)));
        assert!(i.check(&Value::Real(3.5)).is_err());
        assert!(i.check(&Value::Integer(5)).unwrap_err().contains("[-, 4]"));
        let b = var(VarType::Boolean, None, None);
        assert_eq!(b.check(&Value::Integer(0)), Ok(Typed::Boolean(false)));
        assert!(b.check(&Value::String("yes".into())).is_err());
    }

    #[test]
    fn declared_ranges_reads_min_and_max() {
        let xml = r#"<fmiModelDescription><ModelVariables>
            <ScalarVariable name="a" valueReference="0"><Real start="1" min="0.5" max="2"/></ScalarVariable>
            <ScalarVariable name="b" valueReference="1"><Integer max="4"/></ScalarVariable>
            <ScalarVariable name="c" valueReference="2"><Boolean/></ScalarVariable>
        </ModelVariables></fmiModelDescription>"#;
        let r = declared_ranges(xml);
        assert_eq!(r["a"], (Some(0.5), Some(2.0)));
        assert_eq!(r["b"], (None, Some(4.0)));
        assert!(!r.contains_key("c"));
    }
}
