//! The run folder: one typed file format per file, written and read by the same type,
//! so that a missing or mistyped field is an error naming the file and the field (and
//! an older or newer format is read or refused by its number).
//!
//! | file | type | written by |
//! | --- | --- | --- |
//! | `run.json` | [`RunFile`] | `reach train` at the start |
//! | `trials.csv` | rows of [`TRIALS_HEADER`] | every training trial |
//! | `eval.json` | [`EvalFile`] | `reach train` at the end, `reach evaluate` |
//! | `eval_<condition>.csv` | [`trajectory`] rows | each evaluation |
//! | `learner_<moment>.bin` / `.json` | the learner's FMU state / [`LearnerMoment`] | the evaluations (`learner_state.*`: after training) |
//! | `summary.json` | [`Summary`] | `reach train` at the end |
//! | `checkpoint.bin`, `checkpoint.prev.bin` | [`crate::protocol::checkpoint`] | every `--checkpoint-every` cycles |
//!
//! JSON files are written with their keys in alphabetical order (through
//! `serde_json::Value`), whatever the field order of the type.

pub mod cells;
pub mod trajectory;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use cells::number as csv_number;
pub use fmu_host::files::write_atomic;
pub use trajectory::TrajRow;

use crate::protocol::{Ranges, RunConfig};

/// The format of run.json this version writes (and the newest it reads). Files written
/// before the field existed have no `format` and are format 1.
pub const RUN_FORMAT: u32 = 1;

/// The header line of trials.csv (angles in degrees).
pub const TRIALS_HEADER: &str = "trial,start_shoulder,start_elbow,cycles,reached,cup_hit\n";
/// The header line of trace.csv.
pub const TRACE_HEADER: &str = "cycle,trial,ability,reward,handle_contact,cup_contact,ep_shoulder,ep_elbow\n";

/// Read a JSON file as `T`: an error names the file and, for a missing or mistyped
/// field, its path inside the file (e.g. `config.cycles`).
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let at = e.path().to_string();
        if at == "." || at.is_empty() {
            anyhow::anyhow!("{}: {}", path.display(), e.inner())
        } else {
            anyhow::anyhow!("{}: field `{at}`: {}", path.display(), e.inner())
        }
    })
}

/// Write `value` as pretty JSON with sorted keys, atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let v = serde_json::to_value(value).with_context(|| format!("cannot encode {}", path.display()))?;
    write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())
}

/// An FMU as a run used it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FmuRecord {
    /// Its path.
    pub file: String,
    pub guid: String,
    pub model_identifier: String,
}

/// run.json: the settings and FMUs of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFile {
    /// See [`RUN_FORMAT`].
    #[serde(default = "format_1")]
    pub format: u32,
    pub config: RunConfig,
    /// The system file.
    pub system: PathBuf,
    pub plant: FmuRecord,
    pub learner: FmuRecord,
    /// The learner's joint ranges (random postures and the grids cover them).
    pub ranges_rad: Ranges,
    /// The master step, s.
    pub step_s: f64,
    pub reach_version: String,
    /// The parameter values the system binds, by component and variable name, after the
    /// run's `--set` overrides (every other parameter keeps its FMU's start value): what a
    /// replay of the run outside FMI needs (`models/examples/touches.rs`). Absent in run
    /// folders written before it was recorded.
    #[serde(default)]
    pub parameters: BTreeMap<String, BTreeMap<String, serde_json::Value>>,
}

fn format_1() -> u32 {
    1
}

impl RunFile {
    /// Read `DIR/run.json`, refusing a format newer than this version reads.
    pub fn read(dir: &Path) -> Result<RunFile> {
        let p = dir.join("run.json");
        let r: RunFile = read_json(&p)?;
        if r.format > RUN_FORMAT {
            bail!(
                "{}: run.json format {} is newer than this reach reads (format {RUN_FORMAT}); use the reach that wrote it (version {})",
                p.display(),
                r.format,
                r.reach_version
            );
        }
        Ok(r)
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        write_json(&dir.join("run.json"), self)
    }
}

/// One evaluation trial (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalTrial {
    pub start_shoulder: f64,
    pub start_elbow: f64,
    pub cycles: u32,
    pub reached: bool,
    pub cup_hit: bool,
    /// false: the posture touched the cup (or the handle) right after initialization and
    /// was skipped (then cycles = 0).
    pub valid: bool,
    /// For a reached trial on a plant that reports it (`handle_touch_part`): the hand part
    /// that touched the handle (`wrist`, `palm`, `index`, `middle`, `ring`, `little`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub touch_part: Option<String>,
    /// With `touch_part`: the touch was made with a finger's distal third.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub touch_fingertip: Option<bool>,
}

/// Which hand part touched the handle, as the plant reports it (`handle_touch_part`:
/// 1 wrist, 2 palm, 3-6 index, middle, ring, little finger; `handle_touch_fingertip`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Touch {
    pub part: HandPart,
    pub fingertip: bool,
}

/// A hand part of [`Touch`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandPart {
    Wrist,
    Palm,
    /// 0 index, 1 middle, 2 ring, 3 little.
    Finger(u8),
}

impl Touch {
    /// From the plant's outputs; None for code 0 (no touch) or an unknown code.
    pub fn from_code(code: i32, fingertip: bool) -> Option<Touch> {
        let part = match code {
            1 => HandPart::Wrist,
            2 => HandPart::Palm,
            3..=6 => HandPart::Finger((code - 3) as u8),
            _ => return None,
        };
        Some(Touch { part, fingertip: fingertip && matches!(part, HandPart::Finger(_)) })
    }
}

impl std::fmt::Display for HandPart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            HandPart::Wrist => "wrist",
            HandPart::Palm => "palm",
            HandPart::Finger(0) => "index",
            HandPart::Finger(1) => "middle",
            HandPart::Finger(2) => "ring",
            _ => "little",
        })
    }
}

/// One evaluation condition of eval.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// Mean time to reach over the valid postures, cycles x 0.01 s (a timeout counts 6 s).
    pub mean_time_s: f64,
    pub cup_hits: u32,
    pub valid_postures: u32,
    pub trials: Vec<EvalTrial>,
}

impl Condition {
    /// The mean time, cup hits and valid postures of these trials.
    pub fn from_trials(trials: Vec<EvalTrial>, dt: f64) -> Condition {
        let valid: Vec<&EvalTrial> = trials.iter().filter(|t| t.valid).collect();
        let n = valid.len() as u32;
        let mean = if n == 0 { f64::NAN } else { valid.iter().map(|t| t.cycles as f64 * dt).sum::<f64>() / n as f64 };
        Condition {
            mean_time_s: mean,
            cup_hits: valid.iter().filter(|t| t.cup_hit).count() as u32,
            valid_postures: n,
            trials,
        }
    }

    /// Valid trials that did not reach the handle.
    pub fn timeouts(&self) -> u32 {
        self.trials.iter().filter(|t| t.valid && !t.reached).count() as u32
    }

    /// Of the reached trials whose hand part the plant reported: (fingertip touches,
    /// reported touches). None when the plant reported none (it lacks the outputs).
    pub fn fingertip_touches(&self) -> Option<(u32, u32)> {
        let told: Vec<&EvalTrial> =
            self.trials.iter().filter(|t| t.valid && t.reached && t.touch_part.is_some()).collect();
        if told.is_empty() {
            return None;
        }
        Some((told.iter().filter(|t| t.touch_fingertip == Some(true)).count() as u32, told.len() as u32))
    }
}

/// eval.json: `{"conditions": {"before": C, "after_3_contacts": C, "trained": C}}`; a
/// condition that never happened (no third contact) is `null`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalFile {
    pub conditions: BTreeMap<String, Option<Condition>>,
}

impl EvalFile {
    pub fn read(dir: &Path) -> Result<EvalFile> {
        read_json(&dir.join("eval.json"))
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        write_json(&dir.join("eval.json"), self)
    }

    /// The conditions that happened.
    pub fn present(&self) -> BTreeMap<String, Condition> {
        self.conditions.iter().filter_map(|(k, v)| v.clone().map(|c| (k.clone(), c))).collect()
    }
}

/// `learner_<moment>.json` beside `learner_<moment>.bin`: the learner's time at the saved
/// state (a master must continue from it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerMoment {
    pub learner_guid: String,
    pub learner_steps: u64,
    pub time_s: f64,
}

impl LearnerMoment {
    /// The side file of a state file (`x.bin` -> `x.json`).
    pub fn path_of(bin: &Path) -> PathBuf {
        bin.with_extension("json")
    }

    pub fn read(bin: &Path) -> Result<LearnerMoment> {
        read_json(&Self::path_of(bin))
    }

    pub fn write(&self, bin: &Path) -> Result<()> {
        write_json(&Self::path_of(bin), self)
    }
}

/// An evaluation moment of a run, as summary.json lists them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalMoment {
    pub condition: String,
    pub ability: f64,
    pub at_cycle: u64,
    pub mean_time_s: f64,
    pub cup_hits: u32,
    pub valid_postures: u32,
}

/// summary.json: what `reach train` prints at the end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub cycles: u64,
    pub trials: u64,
    pub contacts: u64,
    pub invalid_draws: u64,
    pub reward_without_handle_contact: u64,
    pub learner_steps: u64,
    pub elapsed_s: f64,
    /// Seconds spent in the evaluations (included in elapsed_s).
    pub evaluation_s: f64,
    /// Training cycles per second of training time (evaluations excluded; on resume,
    /// only the cycles of this process).
    pub cycles_per_s: f64,
    pub evaluations: Vec<EvalMoment>,
}

impl Summary {
    pub fn read(dir: &Path) -> Result<Summary> {
        read_json(&dir.join("summary.json"))
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        write_json(&dir.join("summary.json"), self)
    }

    /// (ability, cycle) of each evaluation by condition.
    pub fn moments(&self) -> BTreeMap<String, (f64, u64)> {
        self.evaluations.iter().map(|e| (e.condition.clone(), (e.ability, e.at_cycle))).collect()
    }
}

/// One row of trials.csv.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct TrialRow {
    pub trial: u64,
    pub start_shoulder: f64,
    pub start_elbow: f64,
    pub cycles: u64,
    pub reached: u8,
    pub cup_hit: u8,
}

/// Read trials.csv of a run folder; a malformed row is an error naming the line.
pub fn read_trials(dir: &Path) -> Result<Vec<TrialRow>> {
    let p = dir.join("trials.csv");
    let mut rdr = csv::Reader::from_path(&p).with_context(|| format!("cannot read {}", p.display()))?;
    let mut out = Vec::new();
    for (i, r) in rdr.deserialize().enumerate() {
        out.push(r.with_context(|| format!("{}: line {}", p.display(), i + 2))?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_and_mistyped_fields_are_named() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("run.json"), "{}").unwrap();
        let e = format!("{:#}", RunFile::read(d.path()).unwrap_err());
        assert!(e.contains("run.json") && e.contains("missing field `config`"), "{e}");
        std::fs::write(d.path().join("summary.json"), r#"{"cycles": "many"}"#).unwrap();
        let e = format!("{:#}", Summary::read(d.path()).unwrap_err());
        assert!(e.contains("summary.json") && e.contains("field `cycles`"), "{e}");
    }

    #[test]
    fn a_newer_run_format_is_refused_by_number() {
        let d = tempfile::tempdir().unwrap();
        let mut r = RunFile {
            format: RUN_FORMAT + 1,
            config: RunConfig::paper(10, 1),
            system: "s.ssd".into(),
            plant: FmuRecord { file: "p.fmu".into(), guid: "g".into(), model_identifier: "P".into() },
            learner: FmuRecord { file: "l.fmu".into(), guid: "h".into(), model_identifier: "L".into() },
            ranges_rad: Ranges { shoulder: (0.0, 1.0), elbow: (0.0, 1.0) },
            step_s: 0.01,
            parameters: BTreeMap::new(),
            reach_version: "9.9.9".into(),
        };
        r.write(d.path()).unwrap();
        let e = format!("{:#}", RunFile::read(d.path()).unwrap_err());
        assert!(e.contains(&format!("format {}", RUN_FORMAT + 1)) && e.contains("9.9.9"), "{e}");
        // A file without the field (written before it existed) is format 1.
        r.format = RUN_FORMAT;
        let mut v = serde_json::to_value(&r).unwrap();
        v.as_object_mut().unwrap().remove("format");
        std::fs::write(d.path().join("run.json"), v.to_string()).unwrap();
        assert_eq!(RunFile::read(d.path()).unwrap().format, 1);
    }

    #[test]
    fn eval_json_keys_are_sorted_and_absent_conditions_null() {
        let d = tempfile::tempdir().unwrap();
        let c = Condition::from_trials(
            vec![EvalTrial {
                start_shoulder: 1.0,
                start_elbow: 2.0,
                cycles: 50,
                reached: true,
                cup_hit: false,
                valid: true,
                touch_part: None,
                touch_fingertip: None,
            }],
            0.01,
        );
        let mut conditions = BTreeMap::new();
        conditions.insert("before".to_owned(), Some(c));
        conditions.insert("after_3_contacts".to_owned(), None);
        EvalFile { conditions }.write(d.path()).unwrap();
        let text = std::fs::read_to_string(d.path().join("eval.json")).unwrap();
        let keys = [
            "\"after_3_contacts\": null",
            "\"before\"",
            "\"cup_hits\": 0",
            "\"mean_time_s\": 0.5",
            "\"trials\"",
            "\"cup_hit\": false",
            "\"cycles\": 50",
            "\"valid_postures\": 1",
        ];
        let mut at = 0;
        for k in keys {
            let i = text[at..].find(k).unwrap_or_else(|| panic!("{k} not after byte {at} in {text}"));
            at += i;
        }
        assert_eq!(EvalFile::read(d.path()).unwrap().present().len(), 1);
    }

    #[test]
    fn touch_codes_and_fingertip_counts() {
        assert_eq!(Touch::from_code(0, true), None);
        assert_eq!(Touch::from_code(7, false), None);
        assert_eq!(
            Touch::from_code(2, true),
            Some(Touch { part: HandPart::Palm, fingertip: false }),
            "only a finger has a tip"
        );
        let names: Vec<String> = (1..=6).map(|c| Touch::from_code(c, false).unwrap().part.to_string()).collect();
        assert_eq!(names, ["wrist", "palm", "index", "middle", "ring", "little"]);
        assert_eq!(Touch::from_code(5, true), Some(Touch { part: HandPart::Finger(2), fingertip: true }));
        let t = |reached: bool, valid: bool, part: Option<&str>, tip: Option<bool>| EvalTrial {
            start_shoulder: 0.0,
            start_elbow: 0.0,
            cycles: 1,
            reached,
            cup_hit: false,
            valid,
            touch_part: part.map(str::to_owned),
            touch_fingertip: tip,
        };
        let plain = Condition::from_trials(vec![t(true, true, None, None), t(false, true, None, None)], 0.01);
        assert_eq!(plain.fingertip_touches(), None, "a plant that reports no part");
        let c = Condition::from_trials(
            vec![
                t(true, true, Some("ring"), Some(true)),
                t(true, true, Some("palm"), Some(false)),
                t(true, true, Some("index"), Some(true)),
                t(false, true, None, None),
                // a skipped posture never counts
                t(true, false, Some("ring"), Some(true)),
            ],
            0.01,
        );
        assert_eq!(c.fingertip_touches(), Some((2, 3)));
        // written only when present, in key order
        let json = serde_json::to_string(&c.trials[0]).unwrap();
        assert!(json.contains("\"touch_part\":\"ring\"") && json.contains("\"touch_fingertip\":true"), "{json}");
        assert!(!serde_json::to_string(&c.trials[3]).unwrap().contains("touch"));
    }
}
