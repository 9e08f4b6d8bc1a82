//! Checking an FMU against the variables a master expects of it (an interface
//! contract): every mismatch is reported, one line each, before anything is wired.

use crate::var::Causality;

use crate::fmu::Fmu;
use crate::var::{causality_str, VarType};

/// One expected variable: its name, causality and type.
#[derive(Debug, Clone, PartialEq)]
pub struct Expect {
    pub name: &'static str,
    pub causality: Causality,
    pub ty: VarType,
}

/// Shorthand for an [`Expect`].
pub const fn expect(name: &'static str, causality: Causality, ty: VarType) -> Expect {
    Expect { name, causality, ty }
}

/// Every mismatch between an FMU and the expected variables, one line each: a missing
/// variable, or one with another causality or type.
pub fn mismatches(f: &Fmu, expected: &[Expect]) -> Vec<String> {
    let mut out = Vec::new();
    for e in expected {
        match f.var(e.name) {
            None => {
                out.push(format!("missing variable '{}' ({} {})", e.name, causality_str(&e.causality), e.ty.as_str()))
            }
            Some(v) => {
                if v.causality != e.causality || v.ty != e.ty {
                    out.push(format!(
                        "'{}' is {}, expected {} {}",
                        e.name,
                        v.describe(),
                        causality_str(&e.causality),
                        e.ty.as_str()
                    ));
                }
            }
        }
    }
    out
}
