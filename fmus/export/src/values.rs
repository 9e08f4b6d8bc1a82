//! The values of an instance's variables, typed as the table declares them: a Real holds an
//! `f64`, an Integer an `i32`, a Boolean a `bool`.
//!
//! The C functions and the FMU-state format exchange every value as an `f64` (Integers
//! exactly, Booleans as 0.0 / 1.0: [`Value::to_f64`]); a value written in that form keeps its
//! slot's type ([`Value::with_f64`]). A model reads and writes with the typed accessors; an
//! accessor of another type converts as that form does.

use crate::description::ModelInfo;
use crate::variables::Kind;

/// One variable's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A Real (`fmi2Real`, `fmi3Float64`).
    Real(f64),
    /// An Integer (`fmi2Integer`, `fmi3Int32`).
    Integer(i32),
    /// A Boolean.
    Boolean(bool),
}

impl Value {
    /// The start value of a variable of this kind.
    pub fn start(kind: &Kind) -> Self {
        match *kind {
            Kind::Real { start, .. } => Value::Real(start),
            Kind::Integer { start } => Value::Integer(start),
            Kind::Boolean { start } => Value::Boolean(start),
        }
    }

    /// The value as an `f64`: Reals as they are, Integers exactly, Booleans as 0.0 / 1.0.
    pub fn to_f64(self) -> f64 {
        match self {
            Value::Real(x) => x,
            Value::Integer(i) => f64::from(i),
            Value::Boolean(b) => {
                if b {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// `x` as a value of this value's type: an Integer truncated towards zero (saturating,
    /// NaN as 0), a Boolean true unless `x` is 0.
    pub fn with_f64(self, x: f64) -> Self {
        match self {
            Value::Real(_) => Value::Real(x),
            Value::Integer(_) => Value::Integer(x as i32),
            Value::Boolean(_) => Value::Boolean(x != 0.0),
        }
    }
}

/// Values of all scalar variables, indexed by value reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    v: Vec<Value>,
}

impl Values {
    /// Start values of a table.
    pub fn start(info: &ModelInfo) -> Self {
        Values { v: info.variables.iter().map(|v| Value::start(&v.kind)).collect() }
    }
    /// Values of `info`'s variables from their `f64` form (restoring a serialized state);
    /// `None` if the number of values is not the table's.
    pub(crate) fn from_f64s(info: &ModelInfo, raw: &[f64]) -> Option<Self> {
        if raw.len() != info.variables.len() {
            return None;
        }
        let v = info.variables.iter().zip(raw).map(|(var, &x)| Value::start(&var.kind).with_f64(x)).collect();
        Some(Values { v })
    }
    /// Every value in its `f64` form, in value-reference order (the FMU-state format).
    pub(crate) fn to_f64s(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.v.iter().map(|x| x.to_f64())
    }
    /// The value of a variable.
    #[inline]
    pub fn get(&self, vr: u32) -> Value {
        self.v[vr as usize]
    }
    /// Writes a value in its `f64` form, keeping the variable's type (the setters).
    #[inline]
    pub(crate) fn set_f64(&mut self, vr: u32, x: f64) {
        let slot = &mut self.v[vr as usize];
        *slot = slot.with_f64(x);
    }
    /// A Real value.
    #[inline]
    pub fn real(&self, vr: u32) -> f64 {
        match self.get(vr) {
            Value::Real(x) => x,
            other => other.to_f64(),
        }
    }
    /// A Boolean value.
    #[inline]
    pub fn boolean(&self, vr: u32) -> bool {
        match self.get(vr) {
            Value::Boolean(b) => b,
            other => other.to_f64() != 0.0,
        }
    }
    /// An Integer value.
    #[inline]
    pub fn integer(&self, vr: u32) -> i32 {
        match self.get(vr) {
            Value::Integer(i) => i,
            other => other.to_f64() as i32,
        }
    }
    /// Writes a Real (the model writes its outputs with this).
    #[inline]
    pub fn set_real(&mut self, vr: u32, x: f64) {
        self.set_f64(vr, x);
    }
    /// Writes a Boolean.
    #[inline]
    pub fn set_boolean(&mut self, vr: u32, b: bool) {
        self.set_f64(vr, Value::Boolean(b).to_f64());
    }
    /// Writes an Integer.
    #[inline]
    pub fn set_integer(&mut self, vr: u32, i: i32) {
        self.set_f64(vr, f64::from(i));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Variable;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "Values",
            description: "",
            version: "0",
            variables: vec![
                Variable::real_parameter("x", 0.25, None, ""),
                Variable::int_parameter("n", -7, ""),
                Variable::bool_parameter("b", true, ""),
            ],
            default_stop_time: 1.0,
            default_step_size: 0.01,
            documentation: "",
        }
    }

    #[test]
    fn start_values_are_typed_by_the_table() {
        let v = Values::start(&info());
        assert_eq!([v.get(0), v.get(1), v.get(2)], [Value::Real(0.25), Value::Integer(-7), Value::Boolean(true)]);
        assert_eq!((v.real(0), v.integer(1), v.boolean(2)), (0.25, -7, true));
        assert_eq!(v.to_f64s().collect::<Vec<_>>(), [0.25, -7.0, 1.0]);
    }

    #[test]
    fn writes_keep_the_type() {
        let mut v = Values::start(&info());
        v.set_real(0, -1.5);
        v.set_integer(1, i32::MIN);
        v.set_boolean(2, false);
        assert_eq!(
            [v.get(0), v.get(1), v.get(2)],
            [Value::Real(-1.5), Value::Integer(i32::MIN), Value::Boolean(false)]
        );
        // the f64 form of the C functions: Integers exactly, any non-zero Boolean is true
        v.set_f64(1, 3.0);
        v.set_f64(2, 2.0);
        assert_eq!([v.get(1), v.get(2)], [Value::Integer(3), Value::Boolean(true)]);
        v.set_f64(2, 0.0);
        assert_eq!(v.get(2), Value::Boolean(false));
        // an accessor of another type converts as the f64 form does
        v.set_real(1, 2.9);
        v.set_boolean(0, true);
        assert_eq!((v.get(1), v.real(1), v.boolean(1)), (Value::Integer(2), 2.0, true));
        assert_eq!((v.get(0), v.integer(0), v.boolean(0)), (Value::Real(1.0), 1, true));
        v.set_integer(2, 0);
        assert_eq!((v.real(2), v.integer(2)), (0.0, 0));
    }

    #[test]
    fn the_f64_form_round_trips() {
        let i = info();
        let mut v = Values::start(&i);
        v.set_real(0, f64::MAX);
        v.set_integer(1, i32::MAX);
        v.set_boolean(2, false);
        let raw: Vec<f64> = v.to_f64s().collect();
        assert_eq!(Values::from_f64s(&i, &raw), Some(v));
        assert_eq!(Values::from_f64s(&i, &raw[..2]), None);
        let odd = Values::from_f64s(&i, &[f64::NAN, f64::NAN, f64::NAN]).unwrap();
        assert!(odd.real(0).is_nan());
        assert_eq!((odd.get(1), odd.get(2)), (Value::Integer(0), Value::Boolean(true)));
    }
}
