//! The toy model the export-layer tests drive: a first-order lag y' = (u - y) / tau,
//! discretised exactly.
#![allow(dead_code)]

use fmi_export_layer::{Logger, Model, ModelInfo, Values, Variable};
use std::sync::OnceLock;

pub const U: u32 = 0;
pub const Y: u32 = 1;
pub const TAU: u32 = 2;
pub const FLAG: u32 = 3;
pub const N: u32 = 4;
pub const PANIC_AT: u32 = 5;

#[derive(Clone)]
pub struct Lag {
    pub y: f64,
    pub tau: f64,
}

pub fn table() -> &'static ModelInfo {
    static I: OnceLock<ModelInfo> = OnceLock::new();
    I.get_or_init(|| ModelInfo {
        model_identifier: "Lag",
        description: "y' = (u - y) / tau",
        version: "1",
        variables: vec![
            Variable::real_input("u", 0.0, None, "input"),
            Variable::real_output("y", None, "output"),
            Variable::real_parameter("tau", 0.5, Some("s"), "time constant").with_range(-10.0, 10.0),
            Variable::bool_output("flag", "y > 0.5"),
            Variable::int_parameter("n", 3, "an integer"),
            Variable::real_parameter("panic_at", 1e9, Some("s"), "the model panics after this time"),
        ],
        default_stop_time: 1.0,
        default_step_size: 0.01,
        documentation: "Test model.",
    })
}

impl Model for Lag {
    fn info() -> &'static ModelInfo {
        table()
    }
    fn initialize(v: &mut Values, _: &Logger) -> Result<Self, String> {
        let tau = v.real(TAU);
        if tau.is_nan() || tau <= 0.0 {
            return Err(format!("tau = {tau} must be positive"));
        }
        v.set_real(Y, 0.0);
        Ok(Lag { y: 0.0, tau })
    }
    fn do_step(&mut self, v: &mut Values, t: f64, h: f64, _: &Logger) -> Result<(), String> {
        if t >= v.real(PANIC_AT) {
            panic!("deliberate test panic");
        }
        let u = v.real(U);
        self.y = u + (self.y - u) * (-h / self.tau).exp();
        v.set_real(Y, self.y);
        v.set_boolean(FLAG, self.y > 0.5);
        Ok(())
    }
    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.y.to_le_bytes());
        out.extend_from_slice(&self.tau.to_le_bytes());
    }
    fn deserialize(_: &Values, b: &[u8]) -> Result<Self, String> {
        if b.len() != 16 {
            return Err(format!("expected 16 bytes, got {}", b.len()));
        }
        Ok(Lag {
            y: f64::from_le_bytes(b[0..8].try_into().unwrap()),
            tau: f64::from_le_bytes(b[8..16].try_into().unwrap()),
        })
    }
}

/// Attributes of every element named `name` in `xml`, in document order.
pub fn elements(xml: &str, name: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut r = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match r.read_event().expect("well-formed XML") {
            quick_xml::events::Event::Eof => break,
            quick_xml::events::Event::Start(e) | quick_xml::events::Event::Empty(e)
                if e.name().as_ref() == name.as_bytes() =>
            {
                out.push(
                    e.attributes()
                        .map(|a| {
                            let a = a.unwrap();
                            (
                                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                                a.unescape_value().unwrap().into_owned(),
                            )
                        })
                        .collect(),
                );
            }
            _ => {}
        }
    }
    out
}
