//! The rig: the system's two FMUs (`plant`, `learner`) loaded, checked against the
//! contract, wired, and the learner initialized once; the plant reset and initialized at
//! each trial's start posture. Everything goes through FMI (`fmu-host`).

use std::path::Path;

use anyhow::{anyhow, bail, Result};

use fmu_host::{BoolSlot, Fmu, RealSlot, Sources, System, VarType};
use ssp::{SystemStructure, Value};

use super::config::RunConfig;
use super::contract;
use super::postures::{PostureSource, Ranges, MAX_INVALID_IN_A_ROW};
use super::DT;
use crate::locate;
use crate::runfolder::{Touch, TrajRow};

/// FMU-state slots of the learner.
pub(crate) const EVAL_SLOT: usize = 0;
pub(crate) const CKPT_SLOT: usize = 1;

/// Store slots and value references the protocol uses, resolved once.
pub(crate) struct Io {
    pub plant: usize,
    pub learner: usize,
    pub reward: RealSlot,
    pub handle: BoolSlot,
    pub cup: BoolSlot,
    pub shoulder: RealSlot,
    pub elbow: RealSlot,
    pub gaze: [RealSlot; 2],
    pub tip: [RealSlot; 3],
    pub ep: [RealSlot; 2],
    pub ep_desired: [RealSlot; 2],
    pub l_ability: u32,
    /// trial_start, learning
    pub l_flags: [u32; 2],
    /// The plant's `handle_touch_part` and `handle_touch_fingertip` (value references),
    /// when it has both: read on a trial's rewarded step.
    pub touch: Option<[u32; 2]>,
}

/// Wall time inside the FMU steps of the trial loop, seconds (`reach bench`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepSplit {
    pub learner_s: f64,
    pub plant_s: f64,
}

/// The FMUs wired for the protocol.
pub struct Rig {
    pub(crate) sys: System,
    pub(crate) io: Io,
    pub ranges: Ranges,
    plant_initialized: bool,
    /// Learner steps so far: its communication point is `learner_steps * DT`.
    pub learner_steps: u64,
    /// Plant steps whose `reward` disagreed with `handle_contact`.
    pub reward_mismatch: u64,
    /// Where the evaluations start.
    pub eval_grid: super::config::EvalGrid,
    /// The cup's place (`cup_x`, `cup_y`, m) set on the plant at every start, after the
    /// system's parameters and before the start posture; `None`: the system's (the paper's
    /// protocol sets nothing). See [`super::places`].
    pub place: Option<(f64, f64)>,
}

/// Variables read into the store after every step (the connections add the rest).
const MONITOR: [(&str, &str); 14] = [
    ("plant", "shoulder"),
    ("plant", "elbow"),
    ("plant", "gaze_pan"),
    ("plant", "gaze_tilt"),
    ("plant", "fingertip_x"),
    ("plant", "fingertip_y"),
    ("plant", "fingertip_z"),
    ("plant", "reward"),
    ("plant", "handle_contact"),
    ("plant", "cup_contact"),
    ("learner", "ep_shoulder"),
    ("learner", "ep_elbow"),
    ("learner", "ep_desired_shoulder"),
    ("learner", "ep_desired_elbow"),
];

/// The learner inputs the protocol sets itself.
const PROTOCOL_INPUTS: [&str; 3] = ["trial_start", "ability", "learning"];

/// A learner range parameter: the system's binding, else the FMU's start value, else
/// the paper's range.
fn range_param(sys: &System, l: usize, name: &str, default: f64) -> f64 {
    sys.parameter(l, name).and_then(|v| v.as_f64()).unwrap_or(default)
}

/// The system of a run: its .ssd with the run's `--set` overrides, checked to have the
/// two components the protocol drives and no connection to the inputs it sets.
pub fn read_system(cfg: &RunConfig) -> Result<SystemStructure> {
    let ssd = match &cfg.system {
        Some(p) => p.clone(),
        None => locate::default_system()?,
    };
    if ssp::archive::is_archive(&ssd) {
        bail!("{}: training reads a .ssd; unpack the .ssp or use `reach run` for archives", ssd.display());
    }
    let mut ss = SystemStructure::read(&ssd)?;
    ss.apply_set(&cfg.set)?;
    let names: Vec<&str> = ss.components.iter().map(|c| c.name.as_str()).collect();
    if ss.components.len() != 2 || ss.component("plant").is_none() || ss.component("learner").is_none() {
        bail!(
            "{}: the protocol needs exactly two components named 'plant' and 'learner' (found: {})",
            ss.path.display(),
            names.join(", ")
        );
    }
    for c in &ss.connections {
        if c.end.element.as_deref() == Some("learner") && PROTOCOL_INPUTS.contains(&c.end.connector.as_str()) {
            bail!(
                "{}: learner.{} is set by the protocol and must not be connected",
                ss.path.display(),
                c.end.connector
            );
        }
    }
    Ok(ss)
}

/// Where a system's FMUs come from: the replacements for `plant` and `learner`, else the
/// system's sources (falling back to the repository's built FMUs by file name).
pub fn sources(plant: Option<&Path>, learner: Option<&Path>) -> Sources {
    let mut s = Sources { fallback_dirs: locate::fmu_dirs(), ..Default::default() };
    for (name, p) in [("plant", plant), ("learner", learner)] {
        if let Some(p) = p {
            s.overrides.insert(name.into(), p.to_owned());
        }
    }
    s
}

impl Io {
    fn resolve(sys: &System) -> Result<Io> {
        let p = sys.index("plant").expect("checked by read_system");
        let l = sys.index("learner").expect("checked by read_system");
        let lf = sys.fmu(l);
        let vr = |n: &str| lf.var(n).map(|v| v.vr).expect("checked by the contract");
        let pf = sys.fmu(p);
        let touch = match (pf.var("handle_touch_part"), pf.var("handle_touch_fingertip")) {
            (Some(a), Some(b)) => Some([a.vr, b.vr]),
            _ => None,
        };
        Ok(Io {
            plant: p,
            learner: l,
            reward: sys.real_slot(p, "reward")?,
            handle: sys.bool_slot(p, "handle_contact")?,
            cup: sys.bool_slot(p, "cup_contact")?,
            shoulder: sys.real_slot(p, "shoulder")?,
            elbow: sys.real_slot(p, "elbow")?,
            gaze: [sys.real_slot(p, "gaze_pan")?, sys.real_slot(p, "gaze_tilt")?],
            tip: [sys.real_slot(p, "fingertip_x")?, sys.real_slot(p, "fingertip_y")?, sys.real_slot(p, "fingertip_z")?],
            ep: [sys.real_slot(l, "ep_shoulder")?, sys.real_slot(l, "ep_elbow")?],
            ep_desired: [sys.real_slot(l, "ep_desired_shoulder")?, sys.real_slot(l, "ep_desired_elbow")?],
            l_ability: vr("ability"),
            l_flags: [vr("trial_start"), vr("learning")],
            touch,
        })
    }
}

/// A replaced plant or learner that lacks a parameter of the default system: that system
/// binds the calibrated open choices (docs/calibration.md), which substitutes need not have;
/// the error says where the system with only the paper's stated values is.
fn calibrated_hint(e: anyhow::Error, cfg: &RunConfig) -> anyhow::Error {
    let replaced = cfg.plant.is_some() || cfg.learner.is_some();
    if cfg.system.is_none() && replaced && format!("{e:#}").contains("has no variable") {
        e.context(format!(
            "the default system binds the calibrated choices of docs/calibration.md (plant handle_angle, handle_radius); \
             for an FMU without them pass --system {} (only the values the paper states)",
            crate::locate::STATED_SYSTEM
        ))
    } else {
        e
    }
}

impl Rig {
    /// The co-simulated system under the rig, to read (its components, their bindings).
    pub fn system(&self) -> &System {
        &self.sys
    }

    /// The system to step directly (`reach bench` times the learner's step alone): a caller
    /// that steps a component leaves the rig's communication points to keep.
    pub fn system_mut(&mut self) -> &mut System {
        &mut self.sys
    }

    /// Load the system, check both FMUs, wire them and initialize the learner.
    pub fn new(cfg: &RunConfig) -> Result<Rig> {
        Rig::new_with(cfg, &[])
    }

    /// [`Rig::new`] with extra learner parameters set at its initialization (after the
    /// system's), e.g. `clamp_desired` for the Fig. 7 exploration test.
    pub fn new_with(cfg: &RunConfig, learner_extra: &[(&str, Value)]) -> Result<Rig> {
        let ss = read_system(cfg)?;
        // The contract is checked as each FMU loads, before wiring, so a wrong plant is
        // refused with every mismatch.
        let sys = System::build_checked(
            ss,
            &sources(cfg.plant.as_deref(), cfg.learner.as_deref()),
            &MONITOR,
            cfg.fmu_logging,
            &|name, f| {
                contract::check(name, f)?;
                if name == "learner" {
                    f.require_states(true).map_err(|e| anyhow!(e))?;
                }
                Ok(())
            },
        )
        .map_err(|e| calibrated_hint(e, cfg))?;
        let io = Io::resolve(&sys)?;
        let l = io.learner;
        let ranges = Ranges {
            shoulder: (
                range_param(&sys, l, "shoulder_min", 0.0),
                range_param(&sys, l, "shoulder_max", 180f64.to_radians()),
            ),
            elbow: (range_param(&sys, l, "elbow_min", 0.0), range_param(&sys, l, "elbow_max", 160f64.to_radians())),
        };
        let mut rig = Rig {
            sys,
            io,
            ranges,
            plant_initialized: false,
            learner_steps: 0,
            reward_mismatch: 0,
            eval_grid: cfg.eval_grid,
            place: None,
        };
        // The learner: instantiated and initialized once, never reset.
        let mut extra: Vec<(&str, Value)> = Vec::new();
        if rig.learner().var("seed").is_some_and(|v| v.ty == VarType::Integer) {
            extra.push(("seed", Value::Integer((cfg.seed % (i32::MAX as u64)) as i64)));
        }
        extra.extend(learner_extra.iter().cloned());
        rig.sys.initialize(l, 0.0, &extra)?;
        Ok(rig)
    }

    pub fn plant(&self) -> &Fmu {
        self.sys.fmu(self.io.plant)
    }

    pub fn learner(&self) -> &Fmu {
        self.sys.fmu(self.io.learner)
    }

    /// The learner's communication point.
    pub fn learner_time(&self) -> f64 {
        self.learner_steps as f64 * DT
    }

    /// Reset and initialize the plant at a posture (and the cup at [`Rig::place`], when
    /// set). Returns false if the posture is invalid (cup or handle contact, or reward, right
    /// after initialization).
    pub fn start_plant(&mut self, shoulder: f64, elbow: f64) -> Result<bool> {
        let p = self.io.plant;
        let posture = [("shoulder_start", Value::Real(shoulder)), ("elbow_start", Value::Real(elbow))];
        let placed;
        let extra: &[(&str, Value)] = match self.place {
            None => &posture,
            Some((x, y)) => {
                let [s, e] = posture;
                placed = [("cup_x", Value::Real(x)), ("cup_y", Value::Real(y)), s, e];
                &placed
            }
        };
        if self.plant_initialized {
            self.sys.reinitialize(p, 0.0, extra)?;
        } else {
            self.sys.initialize(p, 0.0, extra)?;
            self.plant_initialized = true;
        }
        Ok(!self.sys.boolean(self.io.cup) && !self.sys.boolean(self.io.handle) && self.sys.real(self.io.reward) < 0.5)
    }

    /// Start the plant at the next valid posture of `source`, counting the invalid ones
    /// drawn before it in `invalid_draws`. `None` when the source is exhausted; an error
    /// after [`MAX_INVALID_IN_A_ROW`] invalid postures in a row.
    pub fn start_next(&mut self, source: &mut PostureSource, invalid_draws: &mut u64) -> Result<Option<(f64, f64)>> {
        let mut in_a_row = 0u64;
        loop {
            let Some((s, e)) = source.next_posture() else {
                return Ok(None);
            };
            if self.start_plant(s, e)? {
                return Ok(Some((s, e)));
            }
            *invalid_draws += 1;
            in_a_row += 1;
            if in_a_row >= MAX_INVALID_IN_A_ROW {
                bail!(
                    "{MAX_INVALID_IN_A_ROW} start postures in a row touch the cup or handle right after initialization: check the plant's geometry"
                );
            }
        }
    }

    /// The plant's current outputs as trajectory row `k` (EPs not yet known: NaN).
    #[inline]
    pub fn sample(&self, k: u32) -> TrajRow {
        let s = &self.sys;
        let io = &self.io;
        TrajRow {
            time: k as f64 * DT,
            shoulder: s.real(io.shoulder),
            elbow: s.real(io.elbow),
            tip: [s.real(io.tip[0]), s.real(io.tip[1]), s.real(io.tip[2])],
            gaze: [s.real(io.gaze[0]), s.real(io.gaze[1])],
            ep: [f64::NAN; 2],
            ep_desired: [f64::NAN; 2],
            cup_contact: s.boolean(io.cup),
            handle_contact: s.boolean(io.handle),
            reward: s.real(io.reward),
        }
    }

    /// The learner's last outputs: the EPs it issued and its desired EPs (EP_d).
    #[inline]
    pub fn eps(&self) -> ([f64; 2], [f64; 2]) {
        let (s, io) = (&self.sys, &self.io);
        ([s.real(io.ep[0]), s.real(io.ep[1])], [s.real(io.ep_desired[0]), s.real(io.ep_desired[1])])
    }

    /// One learner step with these plant outputs in the store (the slots the learner's
    /// inputs are connected to), learning on: for replaying the learner alone (`reach
    /// bench`).
    pub fn step_learner_with(&mut self, row: &TrajRow, trial_start: bool, ability: f64) -> Result<()> {
        let io = &self.io;
        let s = &mut self.sys;
        s.set_real(io.shoulder, row.shoulder);
        s.set_real(io.elbow, row.elbow);
        s.set_real(io.gaze[0], row.gaze[0]);
        s.set_real(io.gaze[1], row.gaze[1]);
        s.set_real(io.reward, row.reward);
        let tl = self.learner_steps as f64 * DT;
        let f = self.sys.fmu_mut(self.io.learner);
        f.set_real(&[self.io.l_ability], &[ability], tl)?;
        f.set_boolean(&self.io.l_flags, &[trial_start as i32, 1], tl)?;
        self.sys.step(self.io.learner, tl, DT)?;
        self.learner_steps += 1;
        Ok(())
    }

    /// What the learner makes of one input, without learning: one learner step with this
    /// posture and gaze in the store (the slots its inputs are connected to), reward 0,
    /// `learning` false, no trial start, at `ability`; returns its outputs EP_d (the actor's
    /// desired EP, before the noise) and `value` (the critic's v). With learning off no
    /// weight or trace changes (docs/design.md 2.3); the noise generator and v_{t-1} move.
    /// For the report's maps of what a saved learner knows.
    pub fn probe_learner(&mut self, posture: (f64, f64), gaze: [f64; 2], ability: f64) -> Result<([f64; 2], f64)> {
        let io = &self.io;
        let s = &mut self.sys;
        s.set_real(io.shoulder, posture.0);
        s.set_real(io.elbow, posture.1);
        s.set_real(io.gaze[0], gaze[0]);
        s.set_real(io.gaze[1], gaze[1]);
        s.set_real(io.reward, 0.0);
        let tl = self.learner_steps as f64 * DT;
        let f = self.sys.fmu_mut(self.io.learner);
        f.set_real(&[self.io.l_ability], &[ability], tl)?;
        f.set_boolean(&self.io.l_flags, &[0, 0], tl)?;
        self.sys.step(self.io.learner, tl, DT)?;
        self.learner_steps += 1;
        let ep = [self.sys.real(self.io.ep_desired[0]), self.sys.real(self.io.ep_desired[1])];
        let t = self.learner_time();
        match self.sys.fmu_mut(self.io.learner).get_value("value", t)? {
            Value::Real(v) => Ok((ep, v)),
            v => Err(anyhow!("learner.value is not Real ({v})")),
        }
    }

    /// Which hand part touched the handle on the plant's last step, as the plant reports
    /// it (`handle_touch_part`, `handle_touch_fingertip`); None when the plant does not
    /// report it or nothing touched. `k` is the plant's step count in the trial.
    pub fn handle_touch(&mut self, k: u32) -> Result<Option<Touch>> {
        let Some([part, tip]) = self.io.touch else { return Ok(None) };
        let f = self.sys.fmu_mut(self.io.plant);
        let t = k as f64 * DT;
        let (mut code, mut fingertip) = ([0i32], [0i32]);
        f.get_integer(&[part], &mut code, t)?;
        f.get_boolean(&[tip], &mut fingertip, t)?;
        Ok(Touch::from_code(code[0], fingertip[0] != 0))
    }

    /// The plant's contact flags (cup, handle) as they are now (after a start or a step).
    pub fn plant_contacts(&self) -> (bool, bool) {
        (self.sys.boolean(self.io.cup), self.sys.boolean(self.io.handle))
    }

    /// One plant step at cycle `k` of a trial with these EPs in the learner's output
    /// slots (which the plant's inputs are connected to), the learner not stepped.
    pub fn step_plant_with(&mut self, k: u32, ep: [f64; 2]) -> Result<()> {
        self.sys.set_real(self.io.ep[0], ep[0]);
        self.sys.set_real(self.io.ep[1], ep[1]);
        self.sys.step(self.io.plant, k as f64 * DT, DT)?;
        Ok(())
    }

    /// A plant variable through fmi2Get* of its type (e.g. a declared parameter).
    pub fn plant_value(&mut self, name: &str) -> Result<Value> {
        let p = self.io.plant;
        self.sys.fmu_mut(p).get_value(name, 0.0)
    }

    /// A Real plant variable through fmi2GetReal (e.g. a geometry parameter).
    pub fn plant_real(&mut self, name: &str) -> Result<f64> {
        match self.plant_value(name)? {
            Value::Real(x) => Ok(x),
            v => Err(anyhow!("plant.{name} is not Real ({v})")),
        }
    }

    /// Serialize the learner's current state.
    pub fn learner_state(&mut self) -> Result<Vec<u8>> {
        let l = self.io.learner;
        let t = self.learner_time();
        self.sys.fmu_mut(l).save_state(CKPT_SLOT, t)?;
        Ok(self.sys.fmu_mut(l).serialize_state(CKPT_SLOT, t)?)
    }

    /// Replace the learner's state by serialized bytes.
    pub fn set_learner_state(&mut self, bytes: &[u8]) -> Result<()> {
        let l = self.io.learner;
        let t = self.learner_time();
        Ok(self.sys.fmu_mut(l).load_serialized_state(bytes, t)?)
    }

    /// A saved learner state and the learner's step count at it.
    pub fn load_learner(&mut self, state: &[u8], learner_steps: u64) -> Result<()> {
        self.learner_steps = learner_steps;
        self.set_learner_state(state)
    }

    /// fmi2Terminate of both FMUs.
    pub fn terminate(&mut self) -> Result<()> {
        let t = self.learner_time();
        if self.plant_initialized {
            self.sys.fmu_mut(self.io.plant).terminate(0.0)?;
        }
        self.sys.fmu_mut(self.io.learner).terminate(t)?;
        Ok(())
    }
}
