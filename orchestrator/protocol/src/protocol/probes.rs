//! The co-simulation probes the report, the world check, the screen and the sweep share:
//! the cup's geometry read from the plant, a saved learner loaded into the rig, the
//! exploration test of Fig. 7 and the trained trial of Fig. 8 from 90/90 deg.

use anyhow::{bail, Result};
use ssp::Value;

use super::rig::Rig;
use super::trial::{Drive, Recorder, TrialSpec};
use super::{contract, RunConfig};
use crate::geometry::Geometry;
use crate::paper::{FIG7_ABILITIES, FIG7_CYCLES, POSTURE_90_90_DEG};
use crate::runfolder::{LearnerMoment, TrajRow};

/// The saved learner of each moment.
pub const MOMENTS: [(&str, &str); 3] = [
    ("before", "learner_before.bin"),
    ("after_3_contacts", "learner_after_3_contacts.bin"),
    ("trained", "learner_state.bin"),
];

/// The plant parameters the cup is drawn from (the report leaves the cup out without them).
pub const CUP_VARS: [&str; 4] = ["cup_x", "cup_y", "cup_radius", "handle_radius"];
/// The learner parameters that clamp EP_d (Fig. 7; the report leaves it out without them).
pub const CLAMP_VARS: [&str; 3] = ["clamp_desired", "clamp_shoulder", "clamp_elbow"];

/// The start posture of Figs. 7 and 8, rad.
pub fn posture_90_90() -> (f64, f64) {
    (POSTURE_90_90_DEG.0.to_radians(), POSTURE_90_90_DEG.1.to_radians())
}

/// The cup from the plant's parameters, if it has them.
pub fn geometry(rig: &mut Rig) -> Result<Option<Geometry>> {
    if !contract::has_all(rig.plant(), &CUP_VARS) {
        return Ok(None);
    }
    let handle_angle = match rig.plant().var("handle_angle") {
        Some(_) => rig.plant_real("handle_angle")?,
        None => 0.0,
    };
    Ok(Some(Geometry {
        cup_x: rig.plant_real("cup_x")?,
        cup_y: rig.plant_real("cup_y")?,
        cup_radius: rig.plant_real("cup_radius")?,
        handle_radius: rig.plant_real("handle_radius")?,
        handle_angle,
    }))
}

/// Load a saved learner (its .bin and the .json beside it) into the rig.
pub fn load_moment(rig: &mut Rig, bin: &std::path::Path) -> Result<()> {
    let bytes = std::fs::read(bin).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", bin.display()))?;
    let side = LearnerMoment::read(bin)?;
    let file = rig.learner().file.clone();
    rig.load_learner(&bytes, side.learner_steps)
        .map_err(|e| e.context(format!("{} is not a state of {file}", bin.display())))
}

/// The exploration test of Fig. 7: EP_d clamped at 90/90 deg, learning off, the noise of
/// eq. 3 at each ability for 3000 cycles, contacts ignored.
pub fn fig7(cfg: &RunConfig) -> Result<Vec<(f64, Vec<TrajRow>)>> {
    let (s, e) = posture_90_90();
    let clamp =
        [(CLAMP_VARS[0], Value::Boolean(true)), (CLAMP_VARS[1], Value::Real(s)), (CLAMP_VARS[2], Value::Real(e))];
    let mut rig = Rig::new_with(cfg, &clamp)?;
    let mut out = Vec::new();
    for a in FIG7_ABILITIES {
        if !rig.start_plant(s, e)? {
            bail!("the Fig. 7 start posture 90/90 deg touches the cup: check the plant geometry");
        }
        let mut rec = Recorder::default();
        rig.run_trial(
            TrialSpec { drive: Drive::Frozen { ability: a }, timeout: FIG7_CYCLES, stop_on_reward: false },
            &mut rec,
        )?;
        out.push((a, rec.rows));
    }
    rig.terminate()?;
    Ok(out)
}

/// The Fig. 8 trial: the trained learner (`DIR/learner_state.bin`) from 90/90 deg at
/// `ability`. `None` without a trained learner, or if that posture touches the cup.
pub fn fig8_trial(rig: &mut Rig, dir: &std::path::Path, ability: f64, timeout: u32) -> Result<Option<Vec<TrajRow>>> {
    let trained = dir.join("learner_state.bin");
    if !trained.is_file() {
        return Ok(None);
    }
    load_moment(rig, &trained)?;
    let run = rig.evaluate_postures(&[posture_90_90()], ability, timeout, true)?;
    Ok(run.into_iter().next().filter(|r| r.out.is_some()).map(|r| r.rows))
}
