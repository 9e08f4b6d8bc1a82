//! [`variable_table!`](crate::variable_table): a model crate's variables written once, one
//! row per variable, from which the value references, the [`Variable`](crate::Variable)
//! descriptions (hence `modelDescription.xml` and the GUID), the mapping of the parameters
//! onto the model's configuration and the writer of its outputs are all generated.
//!
//! ```
//! # use fmi_export_layer::{variable_table, Values};
//! #[derive(Default)]
//! pub struct Config { gain: f64, seed: u32 }
//! pub struct Outputs { y: f64, done: bool }
//!
//! variable_table! {
//!     /// The table.
//!     pub mod table(first 0, defaults d = Config::default(), parameters Config, outputs Outputs);
//!     U = real_input("u", 1.0, None, "Input");
//!     Y = real_output("y", None, "Output") => |o| o.y;
//!     DONE = bool_output("done", "Finished") => |o| o.done;
//!     GAIN = real_parameter("gain", d.gain, None, "Gain").with_range(0.0, 10.0) => |c, x| c.gain = x;
//!     SEED = int_parameter("seed", d.seed as i32, "Seed") => |c, x| c.seed = x as u32;
//! }
//!
//! fn main() {
//!     assert_eq!((table::vr::U, table::vr::SEED, table::END), (0, 4, 5));
//!     let vars = table::variables();
//!     assert_eq!(vars[table::vr::GAIN as usize].name, "gain");
//! }
//! ```
//!
//! (The table is an item of a module: the macro's module imports its parent's names.)
//!
//! A row is `CONSTANT = constructor(name, ...) [.with_range(min, max)] [=> mapping];` where
//! the constructor is one of [`Variable`](crate::Variable)'s (`real_parameter`,
//! `real_input`, `real_output`, `int_parameter`, `int_output`, `bool_parameter`,
//! `bool_input`, `bool_output`) with its arguments, which may use the defaults' name (`d`
//! above). Value references follow the rows from `first`. A parameter's mapping is
//! `|config, value| ...` (the value typed by the constructor: `f64`, `i32` or `bool`), an
//! output's `|outputs| value`; every parameter and output has one, an input has none (the
//! model reads its inputs by value reference). The macro generates, in the module:
//!
//! - `vr`: one `u32` constant per row;
//! - `END`: one past the last value reference; `NAMES`: `(value reference, name)` of every row;
//! - `variables()`: the rows as [`Variable`](crate::Variable)s, in value-reference order;
//! - `apply_parameters(&mut config, &values)`: every parameter's mapping;
//! - `write_outputs(&mut values, &outputs)`: every output's mapping;
//! - `check(&table)`: the rows are at their value references in a model's whole table.

/// Generates a variable table module from one row per variable (see the [module
/// documentation](crate::table)).
#[macro_export]
macro_rules! variable_table {
    (
        $(#[$meta:meta])*
        $vis:vis mod $module:ident (
            first $first:expr,
            defaults $d:ident = $defaults:expr,
            parameters $P:ty,
            outputs $O:ty
        );
        $(
            $NAME:ident = $ctor:ident ( $name:literal $(, $arg:expr)* )
                $(.with_range($lo:expr, $hi:expr))?
                $(=> $map:expr)? ;
        )*
    ) => {
        $(#[$meta])*
        $vis mod $module {
            use super::*;

            const __FIRST: u32 = $first;

            #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)] // the rows' constant names; only their positions are used
            #[repr(u32)]
            enum __Row {
                $($NAME),*
            }

            /// Value references, in table order.
            pub mod vr {
                $(
                    #[allow(missing_docs)] // the variable's description is in the table
                    pub const $NAME: u32 = super::__FIRST + super::__Row::$NAME as u32;
                )*
            }

            /// `(value reference, name)` of every variable of this table.
            pub const NAMES: &[(u32, &str)] = &[$((vr::$NAME, $name)),*];

            /// One past the last value reference of this table.
            pub const END: u32 = __FIRST + NAMES.len() as u32;

            /// The variables of this table in value-reference order.
            pub fn variables() -> Vec<$crate::Variable> {
                let $d = $defaults;
                let _ = &$d;
                vec![$($crate::Variable::$ctor($name $(, $arg)*) $(.with_range($lo, $hi))?),*]
            }

            /// Maps every parameter of this table onto `config`.
            pub fn apply_parameters(config: &mut $P, values: &$crate::Values) {
                let _ = (&config, values);
                $($crate::variable_table!(@apply $ctor, $P, config, values, vr::$NAME $(, $map)?);)*
            }

            /// Writes every output of this table from `outputs`.
            pub fn write_outputs(values: &mut $crate::Values, outputs: &$O) {
                let _ = (&values, outputs);
                $($crate::variable_table!(@write $ctor, $O, outputs, values, vr::$NAME $(, $map)?);)*
            }

            /// Checks that `table` (a model's whole table) holds this table's variables at
            /// their value references.
            pub fn check(table: &[$crate::Variable]) -> Result<(), String> {
                for &(vr, name) in NAMES {
                    match table.get(vr as usize) {
                        Some(v) if v.name == name => {}
                        Some(v) => {
                            return Err(format!("value reference {vr} is `{}`, the table says `{name}`", v.name))
                        }
                        None => return Err(format!("value reference {vr} (`{name}`) is missing")),
                    }
                }
                Ok(())
            }
        }
    };

    // Parameters: read the typed value, apply the mapping.
    (@apply real_parameter, $P:ty, $c:ident, $v:ident, $vr:expr, $map:expr) => {
        {
            let map: fn(&mut $P, f64) = $map;
            map($c, $v.real($vr))
        }
    };
    (@apply int_parameter, $P:ty, $c:ident, $v:ident, $vr:expr, $map:expr) => {
        {
            let map: fn(&mut $P, i32) = $map;
            map($c, $v.integer($vr))
        }
    };
    (@apply bool_parameter, $P:ty, $c:ident, $v:ident, $vr:expr, $map:expr) => {
        {
            let map: fn(&mut $P, bool) = $map;
            map($c, $v.boolean($vr))
        }
    };
    // Outputs (written by @write) and inputs without a mapping: nothing to apply.
    (@apply real_output, $P:ty, $c:ident, $v:ident, $vr:expr, $map:expr) => {};
    (@apply int_output, $P:ty, $c:ident, $v:ident, $vr:expr, $map:expr) => {};
    (@apply bool_output, $P:ty, $c:ident, $v:ident, $vr:expr, $map:expr) => {};
    (@apply real_input, $P:ty, $c:ident, $v:ident, $vr:expr) => {};
    (@apply bool_input, $P:ty, $c:ident, $v:ident, $vr:expr) => {};
    (@apply $ctor:ident, $($rest:tt)*) => {
        compile_error!(concat!(
            "variable_table!: `",
            stringify!($ctor),
            "`: a parameter or output row needs `=> mapping`, an input row has none"
        ))
    };

    // Outputs: evaluate the mapping, write the typed value.
    (@write real_output, $O:ty, $o:ident, $v:ident, $vr:expr, $map:expr) => {
        {
            let map: fn(&$O) -> f64 = $map;
            $v.set_real($vr, map($o))
        }
    };
    (@write int_output, $O:ty, $o:ident, $v:ident, $vr:expr, $map:expr) => {
        {
            let map: fn(&$O) -> i32 = $map;
            $v.set_integer($vr, map($o))
        }
    };
    (@write bool_output, $O:ty, $o:ident, $v:ident, $vr:expr, $map:expr) => {
        {
            let map: fn(&$O) -> bool = $map;
            $v.set_boolean($vr, map($o))
        }
    };
    (@write $ctor:ident, $($rest:tt)*) => {};
}

#[cfg(test)]
mod tests {
    use crate::{Causality, Kind, ModelInfo, Value, Values};

    #[derive(Debug, Default, PartialEq)]
    pub struct Config {
        gain: f64,
        count: u32,
        on: bool,
    }
    pub struct Outputs {
        y: f64,
        n: i32,
        done: bool,
    }

    crate::variable_table! {
        /// A table after two other variables.
        pub mod table(first 2, defaults d = Config { gain: 0.5, count: 3, on: true }, parameters Config, outputs Outputs);
        U = real_input("u", 1.0, Some("m"), "Input");
        FLAG = bool_input("flag", true, "A Boolean input");
        Y = real_output("y", None, "Output") => |o| 2.0 * o.y;
        N = int_output("n", "Count") => |o| o.n;
        DONE = bool_output("done", "Finished") => |o| o.done;
        GAIN = real_parameter("gain", d.gain, None, "Gain").with_range(0.0, 10.0) => |c, x| c.gain = x;
        COUNT = int_parameter("count", d.count as i32, "Count") => |c, x| c.count = x.max(0) as u32;
        ON = bool_parameter("on", d.on, "Switch") => |c, x| c.on = !x;
    }

    fn info() -> ModelInfo {
        let mut variables =
            vec![crate::Variable::real_input("a", 0.0, None, ""), crate::Variable::real_input("b", 0.0, None, "")];
        variables.extend(table::variables());
        ModelInfo {
            model_identifier: "Table",
            description: "",
            version: "0",
            variables,
            default_stop_time: 1.0,
            default_step_size: 0.01,
            documentation: "",
        }
    }

    #[test]
    fn rows_give_value_references_and_variables() {
        use table::vr;
        assert_eq!([vr::U, vr::FLAG, vr::Y, vr::N, vr::DONE, vr::GAIN, vr::COUNT, vr::ON], [2, 3, 4, 5, 6, 7, 8, 9]);
        assert_eq!(table::END, 10);
        assert_eq!(table::NAMES[0], (2, "u"));
        assert_eq!(table::NAMES[7], (9, "on"));
        let v = table::variables();
        assert_eq!(v.len(), 8);
        assert_eq!(v[0], crate::Variable::real_input("u", 1.0, Some("m"), "Input"));
        assert_eq!(
            (v[5].name, v[5].range, &v[5].kind),
            ("gain", Some((0.0, 10.0)), &Kind::Real { start: 0.5, unit: None })
        );
        assert_eq!((v[6].causality, &v[6].kind), (Causality::Parameter, &Kind::Integer { start: 3 }));
        assert_eq!(v[2].causality, Causality::Output);
        let i = info();
        i.check().unwrap();
        table::check(&i.variables).unwrap();
        assert_eq!(table::check(&i.variables[..9]).unwrap_err(), "value reference 9 (`on`) is missing");
        assert_eq!(table::check(&i.variables[2..]).unwrap_err(), "value reference 2 is `y`, the table says `u`");
    }

    #[test]
    fn parameters_and_outputs_are_mapped_with_their_types() {
        use table::vr;
        let i = info();
        let mut v = Values::start(&i);
        let mut c = Config::default();
        table::apply_parameters(&mut c, &v);
        assert_eq!(c, Config { gain: 0.5, count: 3, on: false });
        v.set_real(vr::GAIN, 4.0);
        v.set_integer(vr::COUNT, -2);
        v.set_boolean(vr::ON, false);
        table::apply_parameters(&mut c, &v);
        assert_eq!(c, Config { gain: 4.0, count: 0, on: true });

        let before = v.clone();
        table::write_outputs(&mut v, &Outputs { y: 1.5, n: -4, done: true });
        assert_eq!(
            [v.get(vr::Y), v.get(vr::N), v.get(vr::DONE)],
            [Value::Real(3.0), Value::Integer(-4), Value::Boolean(true)]
        );
        for r in [0, 1, vr::U, vr::FLAG, vr::GAIN, vr::COUNT, vr::ON] {
            assert_eq!(v.get(r), before.get(r), "vr {r} is not an output");
        }
    }
}
