//! The variable table: one description of every scalar variable of a model, from which
//! the export layer derives value storage, argument checks, both versions'
//! `modelDescription.xml` and the GUID. A model crate writes its table once; nothing else
//! lists variables.

use crate::status::FmiVersion;

/// Causality of a variable (the same four values in FMI 2.0 and 3.0; FMI 3.0's
/// `independent` variable, time, is added by the layer itself).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// Set by the environment before initialization; fixed afterwards.
    Parameter,
    /// Set by the environment at any communication point.
    Input,
    /// Computed by the model, read by the environment.
    Output,
    /// Computed by the model, not part of the interface.
    Local,
}

impl Causality {
    /// The attribute value used in `modelDescription.xml`.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// Variability of a variable (FMI 2.0 and 3.0 spell it the same).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Fixed after initialization (parameters).
    Fixed,
    /// Changes only at communication points (Booleans, Integers).
    Discrete,
    /// May change continuously (Reals).
    Continuous,
}

impl Variability {
    /// The attribute value used in `modelDescription.xml`.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// The base type of a variable together with its start value.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// `fmi2Real`, with an optional unit (declared in `UnitDefinitions`).
    Real {
        /// Start value (ignored for calculated outputs).
        start: f64,
        /// Unit name, one of [`UNITS`], or `None` for dimensionless.
        unit: Option<&'static str>,
    },
    /// `fmi2Integer`.
    Integer {
        /// Start value.
        start: i32,
    },
    /// `fmi2Boolean`.
    Boolean {
        /// Start value.
        start: bool,
    },
}

/// The base types an importer can ask for: the three this layer stores and the others of
/// FMI 2.0 (String) and FMI 3.0, which no variable of the layer has (a call with one of
/// their value references is refused by the same type check).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    /// FMI 2.0 `Real`, FMI 3.0 `Float64`.
    Real,
    /// FMI 2.0 `Integer`, FMI 3.0 `Int32`.
    Integer,
    /// `Boolean`.
    Boolean,
    /// `String`.
    String,
    /// FMI 3.0 only.
    Float32,
    /// FMI 3.0 only.
    Int8,
    /// FMI 3.0 only.
    UInt8,
    /// FMI 3.0 only.
    Int16,
    /// FMI 3.0 only.
    UInt16,
    /// FMI 3.0 only.
    UInt32,
    /// FMI 3.0 only.
    Int64,
    /// FMI 3.0 only.
    UInt64,
    /// FMI 3.0 only.
    Binary,
}

impl BaseType {
    /// The type's name in the given FMI version (`Real` / `Float64`, `Integer` / `Int32`).
    pub fn name(self, version: FmiVersion) -> &'static str {
        use BaseType::*;
        match (self, version) {
            (Real, FmiVersion::V2) => "Real",
            (Real, FmiVersion::V3) => "Float64",
            (Integer, FmiVersion::V2) => "Integer",
            (Integer, FmiVersion::V3) => "Int32",
            (Boolean, _) => "Boolean",
            (String, _) => "String",
            (Float32, _) => "Float32",
            (Int8, _) => "Int8",
            (UInt8, _) => "UInt8",
            (Int16, _) => "Int16",
            (UInt16, _) => "UInt16",
            (UInt32, _) => "UInt32",
            (Int64, _) => "Int64",
            (UInt64, _) => "UInt64",
            (Binary, _) => "Binary",
        }
    }
}

impl Kind {
    /// The base type.
    pub fn base_type(&self) -> BaseType {
        match self {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
        }
    }

    /// The base type's name as FMI 2.0 writes it (`Real`, `Integer`, `Boolean`).
    pub fn type_name(&self) -> &'static str {
        self.base_type().name(FmiVersion::V2)
    }

    /// The start value as the XML of both versions writes it.
    pub fn start_text(&self) -> String {
        match self {
            Kind::Real { start, .. } => fmt_f64(*start),
            Kind::Integer { start } => start.to_string(),
            Kind::Boolean { start } => start.to_string(),
        }
    }
}

/// One scalar variable. Its value reference is its position in the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name, unique in the model (flat naming convention).
    pub name: &'static str,
    /// One-line description, also shown in the FMU's documentation.
    pub description: &'static str,
    /// Causality.
    pub causality: Causality,
    /// Base type and start value.
    pub kind: Kind,
    /// Allowed range of a Real (`min`/`max` in the XML); values outside are refused by
    /// `fmi2SetReal` with a message.
    pub range: Option<(f64, f64)>,
}

impl Variable {
    /// A Real parameter (fixed, initial exact).
    pub fn real_parameter(
        name: &'static str,
        start: f64,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        Variable { name, description, causality: Causality::Parameter, kind: Kind::Real { start, unit }, range: None }
    }
    /// A Real input (continuous, with a start value).
    pub fn real_input(name: &'static str, start: f64, unit: Option<&'static str>, description: &'static str) -> Self {
        Variable { name, description, causality: Causality::Input, kind: Kind::Real { start, unit }, range: None }
    }
    /// A Real output (continuous, initial calculated).
    pub fn real_output(name: &'static str, unit: Option<&'static str>, description: &'static str) -> Self {
        Variable { name, description, causality: Causality::Output, kind: Kind::Real { start: 0.0, unit }, range: None }
    }
    /// A Boolean parameter.
    pub fn bool_parameter(name: &'static str, start: bool, description: &'static str) -> Self {
        Variable { name, description, causality: Causality::Parameter, kind: Kind::Boolean { start }, range: None }
    }
    /// A Boolean input (discrete).
    pub fn bool_input(name: &'static str, start: bool, description: &'static str) -> Self {
        Variable { name, description, causality: Causality::Input, kind: Kind::Boolean { start }, range: None }
    }
    /// A Boolean output (discrete, initial calculated).
    pub fn bool_output(name: &'static str, description: &'static str) -> Self {
        Variable { name, description, causality: Causality::Output, kind: Kind::Boolean { start: false }, range: None }
    }
    /// An Integer parameter.
    pub fn int_parameter(name: &'static str, start: i32, description: &'static str) -> Self {
        Variable { name, description, causality: Causality::Parameter, kind: Kind::Integer { start }, range: None }
    }
    /// An Integer output (discrete, initial calculated).
    pub fn int_output(name: &'static str, description: &'static str) -> Self {
        Variable { name, description, causality: Causality::Output, kind: Kind::Integer { start: 0 }, range: None }
    }

    /// Declares the allowed range `[min, max]` of a Real variable.
    pub fn with_range(mut self, min: f64, max: f64) -> Self {
        self.range = Some((min, max));
        self
    }

    /// Variability as FMI 2.0 and 3.0 require it for this causality and type: parameters are
    /// fixed, Reals otherwise continuous, Booleans and Integers discrete.
    pub fn variability(&self) -> Variability {
        match (self.causality, &self.kind) {
            (Causality::Parameter, _) => Variability::Fixed,
            (_, Kind::Real { .. }) => Variability::Continuous,
            _ => Variability::Discrete,
        }
    }

    /// The `initial` attribute: parameters exact, outputs and locals calculated, inputs
    /// none (FMI 2.0 forbids `initial` on inputs; in FMI 3.0 it would be `exact`, the
    /// default).
    pub fn initial(&self) -> Option<&'static str> {
        match self.causality {
            Causality::Parameter => Some("exact"),
            Causality::Output | Causality::Local => Some("calculated"),
            Causality::Input => None,
        }
    }

    /// Whether the XML carries a `start` attribute (everything but calculated values).
    pub fn has_start(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }

    /// The attributes both versions write on the variable itself, in this order: `name`,
    /// `valueReference`, `description`, `causality`, `variability`, `initial`.
    pub(crate) fn common_attributes(&self, vr: u32) -> Vec<(&'static str, String)> {
        let mut a = vec![
            ("name", self.name.to_string()),
            ("valueReference", vr.to_string()),
            ("description", self.description.to_string()),
            ("causality", self.causality.as_str().to_string()),
            ("variability", self.variability().as_str().to_string()),
        ];
        if let Some(init) = self.initial() {
            a.push(("initial", init.to_string()));
        }
        a
    }

    /// The type attributes both versions write (FMI 2.0 on the `<Real>` child, FMI 3.0 on
    /// the `<Float64>` element itself), in this order: `unit`, `displayUnit`, `min`, `max`,
    /// `start`.
    pub(crate) fn type_attributes(&self) -> Vec<(&'static str, String)> {
        let mut a = Vec::new();
        if let Kind::Real { unit: Some(u), .. } = &self.kind {
            a.push(("unit", u.to_string()));
            if let Some((_, _, Some((d, _)))) = unit(u) {
                a.push(("displayUnit", d.to_string()));
            }
        }
        if let (Kind::Real { .. }, Some((lo, hi))) = (&self.kind, self.range) {
            a.push(("min", fmt_f64(lo)));
            a.push(("max", fmt_f64(hi)));
        }
        if self.has_start() {
            a.push(("start", self.kind.start_text()));
        }
        a
    }
}

/// A unit the export layer declares: name, SI base-unit exponents `(kg, m, s, rad)`, and
/// an optional display unit `(name, factor)` with display value = factor * value.
pub type Unit = (&'static str, [i32; 4], Option<(&'static str, f64)>);

/// The units the export layer declares in `UnitDefinitions` (see [`Unit`]).
pub const UNITS: &[Unit] = &[
    ("rad", [0, 0, 0, 1], Some(("deg", 57.295_779_513_082_32))),
    ("rad/s", [0, 0, -1, 1], Some(("deg/s", 57.295_779_513_082_32))),
    ("m", [0, 1, 0, 0], None),
    ("kg", [1, 0, 0, 0], None),
    ("s", [0, 0, 1, 0], None),
    ("N.m/rad", [1, 2, -2, -1], None),
    ("N.m.s/rad", [1, 2, -1, -1], None),
    ("N.m", [1, 2, -2, 0], None),
    ("Hz", [0, 0, -1, 0], None),
];

/// Looks up a unit declared in [`UNITS`].
pub fn unit(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.0 == name)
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
