//! `Countdown.fmu`, a test model of the export layer (not shipped): it integrates its
//! input, `y' = u`, and ends the simulation once its time reaches the parameter
//! `end_time` ([`Model::terminated`]): FMI 2.0 `fmi2DoStep` returns `fmi2Discard` with
//! `fmi2Terminated` true, FMI 3.0 `fmi3DoStep` sets `terminateSimulation`. The masters'
//! tests (reach simulate and run, fmpy) use it.

use fmi_export_layer::{export_fmu, variable_table, Logger, Model, ModelInfo, Values};
use std::sync::OnceLock;

variable_table! {
    /// The variables (no defaults but their start values).
    pub mod table(first 0, defaults _d = (), parameters Countdown, outputs Countdown);
    U = real_input("u", 1.0, None, "Rate");
    Y = real_output("y", None, "Integral of u") => |m| m.y;
    T = real_output("t", Some("s"), "Time") => |m| m.t;
    END_TIME = real_parameter("end_time", 0.5, Some("s"), "The simulation ends at the first step reaching this time")
        .with_range(0.0, 1e6) => |m, x| m.end = x;
}

/// Value references.
pub use table::vr;

/// The variable table.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
        model_identifier: "Countdown",
        description: "Integrates its input and ends the simulation at end_time (a test FMU).",
        version: env!("CARGO_PKG_VERSION"),
        default_stop_time: 1.0,
        default_step_size: 0.01,
        documentation: "y' = u from y(0) = 0; t is the model's time. After the step that reaches end_time \
                        the FMU ends the simulation: FMI 2.0 fmi2DoStep returns fmi2Discard and \
                        fmi2GetBooleanStatus(fmi2Terminated) is true; FMI 3.0 fmi3DoStep sets terminateSimulation.",
        variables: table::variables(),
    })
}

/// The model: the integral and the time.
#[derive(Clone, Debug)]
pub struct Countdown {
    y: f64,
    t: f64,
    end: f64,
}

impl Countdown {
    fn write(&self, v: &mut Values) {
        table::write_outputs(v, self);
    }
}

impl Model for Countdown {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn initialize(values: &mut Values, _log: &Logger) -> Result<Self, String> {
        let mut m = Countdown { y: 0.0, t: 0.0, end: 0.0 };
        table::apply_parameters(&mut m, values);
        m.write(values);
        Ok(m)
    }

    fn do_step(&mut self, values: &mut Values, time: f64, h: f64, _log: &Logger) -> Result<(), String> {
        self.y += values.real(vr::U) * h;
        self.t = time + h;
        self.write(values);
        Ok(())
    }

    /// Within a millionth of a step of `end_time` counts as reached.
    fn terminated(&self) -> bool {
        self.t >= self.end - 1e-8
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        for x in [self.y, self.t, self.end] {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }

    fn deserialize(_values: &Values, bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() != 24 {
            return Err(format!("a Countdown state has 24 bytes, not {}", bytes.len()));
        }
        let f = |k: usize| f64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().expect("8 bytes"));
        Ok(Countdown { y: f(0), t: f(1), end: f(2) })
    }
}

export_fmu!(Countdown);

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export_layer::testing;

    #[test]
    fn table_is_consistent() {
        info().check().unwrap();
    }

    #[test]
    fn integrates_its_input() {
        let rows = testing::run::<Countdown>(&[(vr::END_TIME, 10.0)], &|_| vec![(vr::U, 2.0)], 3, &[vr::Y, vr::T]);
        let y: Vec<f64> = rows.iter().map(|r| f64::from_bits(r[0])).collect();
        assert_eq!(y, [0.02, 0.04, 0.06]);
    }
}
