//! What the protocol and the report need of each FMU (docs/design.md, "The interface
//! contract"), checked when a run starts so that a substitute FMU is refused (or warned
//! about) before any cycle runs.
//!
//! - [`PLANT`] and [`LEARNER`]: required by training and evaluation; a mismatch is an
//!   error listing every problem.
//! - [`PLANT_OPTIONAL`] and [`LEARNER_OPTIONAL`]: read when present (the report's cup
//!   and arm drawing, the learner's seed, joint ranges and EP clamp); a missing one is a
//!   warning naming what is left out, one of the wrong type is an error.

use fmu_host::interface::{expect, mismatches, Expect};
use fmu_host::var::causality_str;
use fmu_host::Causality::{self, Input, Output, Parameter};
use fmu_host::VarType::{Boolean, Integer, Real};
use fmu_host::{Fmu, VarType};

use anyhow::{bail, Result};

/// The ArmPlant contract: 18 variables.
pub const PLANT: [Expect; 18] = [
    expect("ep_shoulder", Input, Real),
    expect("ep_elbow", Input, Real),
    expect("shoulder", Output, Real),
    expect("elbow", Output, Real),
    expect("shoulder_velocity", Output, Real),
    expect("elbow_velocity", Output, Real),
    expect("gaze_pan", Output, Real),
    expect("gaze_tilt", Output, Real),
    expect("fingertip_x", Output, Real),
    expect("fingertip_y", Output, Real),
    expect("fingertip_z", Output, Real),
    expect("handle_contact", Output, Boolean),
    expect("cup_contact", Output, Boolean),
    expect("reward", Output, Real),
    expect("shoulder_start", Parameter, Real),
    expect("elbow_start", Parameter, Real),
    expect("kp", Parameter, Real),
    expect("kd", Parameter, Real),
];

/// The ReachLearner contract: 14 variables.
pub const LEARNER: [Expect; 14] = [
    expect("shoulder", Input, Real),
    expect("elbow", Input, Real),
    expect("gaze_pan", Input, Real),
    expect("gaze_tilt", Input, Real),
    expect("reward", Input, Real),
    expect("trial_start", Input, Boolean),
    expect("ability", Input, Real),
    expect("learning", Input, Boolean),
    expect("ep_shoulder", Output, Real),
    expect("ep_elbow", Output, Real),
    expect("ep_desired_shoulder", Output, Real),
    expect("ep_desired_elbow", Output, Real),
    expect("value", Output, Real),
    expect("surprise", Output, Real),
];

/// The contract as JSON (`reach contract`): per role, its required variables and its
/// optional ones with what is left out without each; causalities and types in FMI 2.0's
/// spelling (`input`, `Real`). Tools in other languages read it instead of copying it.
pub fn to_json() -> serde_json::Value {
    let var = |e: &Expect| serde_json::json!({ "name": e.name, "causality": causality_str(&e.causality), "type": e.ty.as_str() });
    let role = |required: &[Expect], optional: &[Optional]| {
        serde_json::json!({
            "required": required.iter().map(var).collect::<Vec<_>>(),
            "optional": optional
                .iter()
                .map(|o| {
                    let mut v = var(&o.var);
                    v["without"] = o.without.into();
                    v
                })
                .collect::<Vec<_>>(),
        })
    };
    serde_json::json!({
        "plant": role(&PLANT, &PLANT_OPTIONAL),
        "learner": role(&LEARNER, &LEARNER_OPTIONAL),
    })
}

/// An optional variable and what is left out without it.
pub struct Optional {
    pub var: Expect,
    pub without: &'static str,
}

const fn opt(name: &'static str, causality: Causality, ty: VarType, without: &'static str) -> Optional {
    Optional { var: expect(name, causality, ty), without }
}

const CUP: &str = "the report draws no cup or handle (Figs. 3-7, workspace)";
const TOUCH: &str = "the report cannot say which hand part touched the handle (Fig. 6)";

/// Plant variables the protocol and the report read when present.
pub const PLANT_OPTIONAL: [Optional; 10] = [
    opt("cup_x", Parameter, Real, CUP),
    opt("cup_y", Parameter, Real, CUP),
    opt("cup_radius", Parameter, Real, CUP),
    opt("handle_radius", Parameter, Real, CUP),
    opt("forearm_length", Parameter, Real, "the workspace figure draws the arm without its wrist"),
    opt("handle_angle", Parameter, Real, "the report draws the handle on the cup's +x wall"),
    opt("mirror", Parameter, Boolean, "the report takes the arm's side from its fingertip at posture (0, 0)"),
    opt("upper_arm_length", Parameter, Real, "the report does not check its measured upper arm against the plant's"),
    opt("handle_touch_part", Output, Integer, TOUCH),
    opt("handle_touch_fingertip", Output, Boolean, TOUCH),
];

/// Learner parameters the protocol and the report use when present.
pub const LEARNER_OPTIONAL: [Optional; 8] = [
    opt("seed", Parameter, Integer, "the learner's noise does not follow --seed"),
    opt("shoulder_min", Parameter, Real, "the joint ranges default to 0..180 deg"),
    opt("shoulder_max", Parameter, Real, "the joint ranges default to 0..180 deg"),
    opt("elbow_min", Parameter, Real, "the joint ranges default to 0..160 deg"),
    opt("elbow_max", Parameter, Real, "the joint ranges default to 0..160 deg"),
    opt("clamp_desired", Parameter, Boolean, "the report leaves out Fig. 7 (EP_d clamped)"),
    opt("clamp_shoulder", Parameter, Real, "the report leaves out Fig. 7 (EP_d clamped)"),
    opt("clamp_elbow", Parameter, Real, "the report leaves out Fig. 7 (EP_d clamped)"),
];

fn contract_name(role: &str) -> &'static str {
    if role == "plant" {
        "ArmPlant"
    } else {
        "ReachLearner"
    }
}

/// Check an FMU in `role` ("plant" or "learner"): an error listing every mismatch of
/// the required variables and every optional one of the wrong kind; a warning (through
/// `log`) for each missing optional one, saying what is left out.
pub fn check(role: &str, f: &Fmu) -> Result<()> {
    let (required, optional): (&[Expect], &[Optional]) =
        if role == "plant" { (&PLANT, &PLANT_OPTIONAL) } else { (&LEARNER, &LEARNER_OPTIONAL) };
    let mut problems = mismatches(f, required);
    let mut missing = Vec::new();
    for o in optional {
        match f.var(o.var.name) {
            None => missing.push(o),
            Some(_) => problems.extend(mismatches(f, std::slice::from_ref(&o.var))),
        }
    }
    if !problems.is_empty() {
        bail!(
            "{role} ({}) does not satisfy the {} contract of docs/design.md:\n  - {}",
            f.file,
            contract_name(role),
            problems.join("\n  - ")
        );
    }
    for o in missing {
        // Once per process and FMU file (a run builds several rigs).
        static WARNED: std::sync::Mutex<Vec<(String, &str)>> = std::sync::Mutex::new(Vec::new());
        let key = (f.file.clone(), o.var.name);
        let mut w = WARNED.lock().unwrap_or_else(|e| e.into_inner());
        if w.contains(&key) {
            continue;
        }
        w.push(key);
        log::warn!(
            "{role} ({}) has no {} {} '{}': {}",
            f.file,
            fmu_host::var::causality_str(&o.var.causality),
            o.var.ty.as_str(),
            o.var.name,
            o.without
        );
    }
    Ok(())
}

/// True if the FMU has every variable of `names` (optional ones a feature needs).
pub fn has_all(f: &Fmu, names: &[&str]) -> bool {
    names.iter().all(|n| f.var(n).is_some())
}
