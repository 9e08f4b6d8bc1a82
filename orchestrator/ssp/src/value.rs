//! Typed parameter values and `--set COMPONENT.NAME=VALUE` arguments.

/// A typed parameter or connector value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Real(_) => "Real",
            Value::Integer(_) => "Integer",
            Value::Boolean(_) => "Boolean",
            Value::String(_) => "String",
        }
    }
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(v) => Some(*v),
            Value::Integer(v) => Some(*v as f64),
            _ => None,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => write!(f, "{v}"),
        }
    }
}

/// A `--set COMPONENT.NAME=VALUE` argument: (component, variable, value). The value is
/// typed by its spelling: `true`/`false` Boolean, an integer literal Integer, any other
/// number Real, anything else String; the FMU's variable type then decides (an Integer
/// or integral Real sets an Integer variable, an Integer sets a Real, 0/1 a Boolean).
pub fn parse_set(arg: &str) -> Result<(String, String, Value), String> {
    let bad = |why: &str| format!("--set {arg}: {why} (expected COMPONENT.NAME=VALUE, e.g. learner.eta=0.05)");
    let (lhs, rhs) = arg.split_once('=').ok_or_else(|| bad("no '='"))?;
    let (component, name) = lhs.trim().split_once('.').ok_or_else(|| bad("no '.' between component and variable"))?;
    if component.is_empty() || name.is_empty() {
        return Err(bad("empty component or variable name"));
    }
    let v = rhs.trim();
    let value = match v {
        "true" | "True" => Value::Boolean(true),
        "false" | "False" => Value::Boolean(false),
        _ => {
            if let Ok(i) = v.parse::<i64>() {
                Value::Integer(i)
            } else if let Ok(x) = v.parse::<f64>() {
                if !x.is_finite() {
                    return Err(bad("the value is not finite"));
                }
                Value::Real(x)
            } else if v.is_empty() {
                return Err(bad("empty value"));
            } else {
                Value::String(rhs.to_owned())
            }
        }
    };
    Ok((component.to_owned(), name.to_owned(), value))
}

/// A `--set COMPONENT.NAME=VALUE` argument parsed once ([`parse_set`]): the component,
/// the variable, the typed value, and the argument as written, which is what is recorded
/// (run.json, sweep.toml) and shown.
#[derive(Debug, Clone, PartialEq)]
pub struct SetArg {
    pub component: String,
    pub name: String,
    pub value: Value,
    written: String,
}

impl SetArg {
    pub fn parse(arg: &str) -> Result<SetArg, String> {
        let (component, name, value) = parse_set(arg)?;
        Ok(SetArg { component, name, value, written: arg.to_owned() })
    }

    /// The argument as written.
    pub fn as_str(&self) -> &str {
        &self.written
    }
}

impl std::str::FromStr for SetArg {
    type Err = String;
    fn from_str(s: &str) -> Result<SetArg, String> {
        SetArg::parse(s)
    }
}

impl std::fmt::Display for SetArg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.written)
    }
}
