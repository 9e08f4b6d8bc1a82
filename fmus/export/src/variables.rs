//! The variable table: one description of every scalar variable of a model, from which
//! the export layer derives value storage, argument checks, `modelDescription.xml` and
//! the GUID. A model crate writes its table once; nothing else lists variables.

/// FMI 2.0 causality of a variable.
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

/// FMI 2.0 variability of a variable.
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

impl Kind {
    /// The base type's name as FMI writes it (`Real`, `Integer`, `Boolean`).
    pub fn type_name(&self) -> &'static str {
        match self {
            Kind::Real { .. } => "Real",
            Kind::Integer { .. } => "Integer",
            Kind::Boolean { .. } => "Boolean",
        }
    }

    /// The start value in the export layer's storage (all scalars are stored as `f64`;
    /// Booleans as 0/1, Integers exactly).
    pub fn start_value(&self) -> f64 {
        match *self {
            Kind::Real { start, .. } => start,
            Kind::Integer { start } => f64::from(start),
            Kind::Boolean { start } => {
                if start {
                    1.0
                } else {
                    0.0
                }
            }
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
    pub fn real_parameter(name: &'static str, start: f64, unit: Option<&'static str>, description: &'static str) -> Self {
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

    /// Declares the allowed range `[min, max]` of a Real variable.
    pub fn with_range(mut self, min: f64, max: f64) -> Self {
        self.range = Some((min, max));
        self
    }

    /// Variability as FMI 2.0 requires it for this causality and type: parameters are
    /// fixed, Reals otherwise continuous, Booleans and Integers discrete.
    pub fn variability(&self) -> Variability {
        match (self.causality, &self.kind) {
            (Causality::Parameter, _) => Variability::Fixed,
            (_, Kind::Real { .. }) => Variability::Continuous,
            _ => Variability::Discrete,
        }
    }

    /// The `initial` attribute: parameters exact, outputs and locals calculated, inputs
    /// none (FMI 2.0 forbids `initial` on inputs).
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
}

/// The units the export layer declares in `UnitDefinitions`: name, SI base-unit
/// exponents `(kg, m, s, rad)`, and an optional display unit `(name, factor)` with
/// display value = factor * value.
pub const UNITS: &[(&str, [i32; 4], Option<(&str, f64)>)] = &[
    ("rad", [0, 0, 0, 1], Some(("deg", 57.295_779_513_082_32))),
    ("rad/s", [0, 0, -1, 1], Some(("deg/s", 57.295_779_513_082_32))),
    ("m", [0, 1, 0, 0], None),
    ("kg", [1, 0, 0, 0], None),
    ("s", [0, 0, 1, 0], None),
    ("N.m/rad", [1, 2, -2, -1], None),
    ("N.m.s/rad", [1, 2, -1, -1], None),
];

/// Looks up a unit declared in [`UNITS`].
pub fn unit(name: &str) -> Option<&'static (&'static str, [i32; 4], Option<(&'static str, f64)>)> {
    UNITS.iter().find(|u| u.0 == name)
}
