//! What a sweep is: grids of parameter values x seeds, fixed overrides, the run length and
//! the backend. Written as `DIR/sweep.toml` so that a sweep is reproducible from its
//! folder alone; the same TOML is what `reach sweep --spec FILE.toml` reads.
//!
//! ```toml
//! seeds = 10          # seeds seed .. seed + seeds - 1, as `reach train --seeds`
//! seed = 1
//! cycles = 400000
//! set = ["learner.eta=0.05"]      # fixed overrides, before the grid's
//! report = false                  # figures and report.md in every run folder
//! mode = "train"                  # or "screen": no training (docs/calibration.md v3.2)
//!
//! [[grid]]                        # the cartesian product of the axes, in this order
//! name = "plant.kp"
//! values = [700, 800]
//!
//! [[points]]                      # and/or settings listed one by one (each point with
//! set = ["plant.cup_x=-0.1", "plant.cup_y=0.3"]   # every grid setting)
//!
//! [backend]
//! kind = "local"                  # or "slurm"
//! threads = 0                     # local: 0 = every core
//! max_array = 1000                # slurm: at most this many array tasks
//! cpus_per_task = 1
//! partition = "batch"             # optional: partition, time, mem
//! ```

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use crate::protocol::region;

/// The format of sweep.toml this version writes and reads.
pub const SPEC_FORMAT: u32 = 1;

/// A grid value: a number, a Boolean or text in TOML, kept as its spelling (typed like
/// `--set` by the FMU's variable).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GridValue {
    Bool(bool),
    Int(i64),
    Float(f64),
    Text(String),
}

impl GridValue {
    /// The value as `--set` would spell it.
    pub fn spelling(&self) -> String {
        match self {
            GridValue::Bool(b) => b.to_string(),
            GridValue::Int(i) => i.to_string(),
            GridValue::Float(x) => format!("{x:?}"),
            GridValue::Text(s) => s.clone(),
        }
    }
}

/// One axis of the grid: a parameter `COMPONENT.NAME` and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub name: String,
    pub values: Vec<GridValue>,
}

/// One setting listed explicitly: its overrides `COMPONENT.NAME=VALUE`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    #[serde(with = "crate::protocol::config::set_args")]
    pub set: Vec<ssp::SetArg>,
}

/// What each run of a sweep does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum, Default)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The paper's experiment (`reach train`) and the measures of its trained learner.
    #[default]
    Train,
    /// The training-free screen (docs/calibration.md v3.2): the world check, the untrained
    /// evaluation and Fig. 7, no training.
    Screen,
}

impl Mode {
    fn is_train(&self) -> bool {
        *self == Mode::Train
    }
}

/// Where the runs execute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum, Default)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// Every core of this machine.
    #[default]
    Local,
    /// A Slurm job array (`DIR/slurm/sweep.sbatch`).
    Slurm,
}

/// Backend options (they do not change any result).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Backend {
    #[serde(default)]
    pub kind: BackendKind,
    /// Local: runs at a time (0: one per core).
    #[serde(default)]
    pub threads: usize,
    /// Slurm: the job array has at most this many tasks (Slurm's default MaxArraySize
    /// is 1001, so 1000).
    #[serde(default = "default_max_array")]
    pub max_array: usize,
    /// Slurm: CPUs per task (a task runs that many of its runs at a time).
    #[serde(default = "one")]
    pub cpus_per_task: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partition: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mem: Option<String>,
}

fn default_max_array() -> usize {
    1000
}
fn one() -> usize {
    1
}

impl Default for Backend {
    fn default() -> Backend {
        Backend {
            kind: BackendKind::Local,
            threads: 0,
            max_array: default_max_array(),
            cpus_per_task: 1,
            partition: None,
            time: None,
            mem: None,
        }
    }
}

/// A sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    #[serde(default = "spec_format")]
    pub format: u32,
    pub seeds: u64,
    #[serde(default = "one_u64")]
    pub seed: u64,
    #[serde(default = "paper_cycles")]
    pub cycles: u64,
    /// The system (absolute once the sweep is created; `None`: the repository's default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub system: Option<PathBuf>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<PathBuf>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learner: Option<PathBuf>,
    /// Fixed overrides `COMPONENT.NAME=VALUE`, applied before the grid's.
    #[serde(default, with = "crate::protocol::config::set_args")]
    pub set: Vec<ssp::SetArg>,
    /// Figures and report in every run folder.
    #[serde(default)]
    pub report: bool,
    #[serde(default)]
    pub grid: Vec<Axis>,
    /// Settings listed one by one; each is combined with every grid setting (the points
    /// slowest). Empty: the grid alone.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<Point>,
    /// Train (the default) or screen.
    #[serde(default, skip_serializing_if = "Mode::is_train")]
    pub mode: Mode,
    /// Where the evaluations start (default: the cell centres).
    #[serde(default, skip_serializing_if = "is_centres")]
    pub eval_grid: crate::protocol::EvalGrid,
    #[serde(default)]
    pub backend: Backend,
    /// Every run's cup region (`--cup-region`; a `cup_region` grid axis overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cup_region: Option<region::CupRegion>,
    /// Every run's evaluation over cup places (`--eval-places`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval_places: Option<region::PlaceSet>,
}

fn is_centres(g: &crate::protocol::EvalGrid) -> bool {
    *g == crate::protocol::EvalGrid::Centres
}

fn spec_format() -> u32 {
    SPEC_FORMAT
}
fn one_u64() -> u64 {
    1
}
fn paper_cycles() -> u64 {
    crate::protocol::PAPER_CYCLES
}

/// One `--grid COMPONENT.NAME=V1,V2,...` argument.
pub fn parse_grid_arg(arg: &str) -> Result<Axis, String> {
    let bad = |why: &str| format!("--grid {arg}: {why} (expected COMPONENT.NAME=V1,V2,..., e.g. plant.kp=700,800)");
    let (name, values) = arg.split_once('=').ok_or_else(|| bad("no '='"))?;
    if name.trim() == region::AXIS {
        return parse_axis_arg(values).map(|values| Axis { name: name.trim().to_owned(), values });
    }
    let values: Vec<GridValue> = values.split(',').map(|v| GridValue::Text(v.trim().to_owned())).collect();
    if values.iter().any(|v| v.spelling().is_empty()) {
        return Err(bad("an empty value"));
    }
    // The name and every value must make a valid --set argument.
    for v in &values {
        ssp::parse_set(&format!("{}={}", name.trim(), v.spelling())).map_err(|e| bad(&e))?;
    }
    Ok(Axis { name: name.trim().to_owned(), values })
}

impl SweepSpec {
    /// Read a sweep spec (a `--spec` file or a sweep's `sweep.toml`).
    pub fn read(path: &Path) -> Result<SweepSpec> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let spec: SweepSpec = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if spec.format > SPEC_FORMAT {
            bail!(
                "{}: sweep format {} is newer than this reach reads (format {SPEC_FORMAT})",
                path.display(),
                spec.format
            );
        }
        Ok(spec)
    }

    /// The spec as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a sweep spec serializes")
    }

    /// Checks that need no FMU: seeds, cycles, the grid's names and values, the backend.
    pub fn check(&self) -> Result<()> {
        if self.seeds == 0 {
            bail!("--seeds must be at least 1");
        }
        if self.cycles == 0 {
            bail!("--cycles must be at least 1");
        }
        for (i, a) in self.grid.iter().enumerate() {
            if a.values.is_empty() {
                bail!("--grid {}: no values", a.name);
            }
            if self.grid[..i].iter().any(|b| b.name == a.name) {
                bail!("--grid {}: the parameter has two grids", a.name);
            }
            for (k, v) in a.values.iter().enumerate() {
                let s = v.spelling();
                if a.name == region::AXIS {
                    region::CupRegion::parse_axis(&s).map_err(|e| anyhow::anyhow!("--grid {}: {e}", a.name))?;
                } else {
                    ssp::parse_set(&format!("{}={s}", a.name))
                        .map_err(|e| anyhow::anyhow!("--grid {}: {e}", a.name))?;
                }
                if a.values[..k].iter().any(|w| w.spelling() == s) {
                    bail!("--grid {}: the value {s} is repeated", a.name);
                }
            }
        }
        for (i, p) in self.points.iter().enumerate() {
            if p.set.is_empty() {
                bail!("points[{i}]: no overrides (a point needs at least one COMPONENT.NAME=VALUE)");
            }
            let written = |q: &Point| q.set.iter().map(|a| a.as_str().to_owned()).collect::<Vec<_>>();
            if self.points[..i].iter().any(|q| written(q) == written(p)) {
                bail!("points[{i}]: the same overrides as an earlier point ({})", written(p).join(" "));
            }
            if let Some(a) =
                self.grid.iter().find(|a| p.set.iter().any(|s| format!("{}.{}", s.component, s.name) == a.name))
            {
                bail!("points[{i}]: {} is also a grid axis", a.name);
            }
        }
        if self.backend.max_array == 0 || self.backend.cpus_per_task == 0 {
            bail!("--max-array and --cpus-per-task must be at least 1");
        }
        Ok(())
    }

    /// What differs between two specs in what the runs compute (backend options aside),
    /// one line per field; empty if they describe the same runs.
    pub fn differences(&self, other: &SweepSpec) -> Vec<String> {
        let mut d = Vec::new();
        let mut cmp = |name: &str, a: String, b: String| {
            if a != b {
                d.push(format!("{name}: {a} here, {b} in the folder"));
            }
        };
        cmp("seeds", self.seeds.to_string(), other.seeds.to_string());
        cmp("seed", self.seed.to_string(), other.seed.to_string());
        cmp("cycles", self.cycles.to_string(), other.cycles.to_string());
        cmp("system", format!("{:?}", self.system), format!("{:?}", other.system));
        cmp("plant", format!("{:?}", self.plant), format!("{:?}", other.plant));
        cmp("learner", format!("{:?}", self.learner), format!("{:?}", other.learner));
        let written = |v: &[ssp::SetArg]| format!("{:?}", v.iter().map(ssp::SetArg::as_str).collect::<Vec<_>>());
        cmp("set", written(&self.set), written(&other.set));
        cmp("eval_grid", format!("{:?}", self.eval_grid), format!("{:?}", other.eval_grid));
        let grid = |s: &SweepSpec| {
            s.grid
                .iter()
                .map(|a| {
                    format!("{}={}", a.name, a.values.iter().map(GridValue::spelling).collect::<Vec<_>>().join(","))
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        cmp("grid", grid(self), grid(other));
        let written = |v: &[ssp::SetArg]| v.iter().map(|a| a.as_str().to_owned()).collect::<Vec<_>>();
        let points = |s: &SweepSpec| format!("{:?}", s.points.iter().map(|p| written(&p.set)).collect::<Vec<_>>());
        cmp("points", points(self), points(other));
        cmp("mode", format!("{:?}", self.mode), format!("{:?}", other.mode));
        let text = |x: Option<String>| x.unwrap_or_else(|| "none".into());
        cmp(
            "cup_region",
            text(self.cup_region.as_ref().map(|r| r.to_string())),
            text(other.cup_region.as_ref().map(|r| r.to_string())),
        );
        cmp(
            "eval_places",
            text(self.eval_places.as_ref().map(|r| r.to_string())),
            text(other.eval_places.as_ref().map(|r| r.to_string())),
        );
        d
    }
}

/// The values of a `cup_region` grid axis as `--grid` writes them: regions (or `none`)
/// separated by `|`, each checked.
pub fn parse_axis_arg(values: &str) -> Result<Vec<GridValue>, String> {
    values
        .split('|')
        .map(|v| {
            let v = v.trim();
            region::CupRegion::parse_axis(v).map_err(|e| format!("--grid {}={values}: {e}", region::AXIS))?;
            Ok(GridValue::Text(v.to_owned()))
        })
        .collect()
}

/// Every cup region a sweep trains on (its fixed `cup_region` and its `cup_region` axis's
/// values), each once, for the checks before the sweep starts.
pub fn regions_of(spec: &SweepSpec) -> Result<Vec<region::CupRegion>> {
    let mut v: Vec<region::CupRegion> = spec.cup_region.iter().cloned().collect();
    for a in spec.grid.iter().filter(|a| a.name == region::AXIS) {
        for value in &a.values {
            if let Some(r) = region::CupRegion::parse_axis(&value.spelling()).map_err(anyhow::Error::msg)? {
                if !v.contains(&r) {
                    v.push(r);
                }
            }
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SweepSpec {
        SweepSpec {
            format: SPEC_FORMAT,
            seeds: 2,
            seed: 1,
            cycles: 2000,
            system: None,
            plant: None,
            learner: None,
            set: vec![ssp::SetArg::parse("learner.eta=0.05").unwrap()],
            report: false,
            grid: vec![parse_grid_arg("plant.kp=700,800").unwrap()],
            points: Vec::new(),
            mode: Mode::Train,
            eval_grid: Default::default(),
            backend: Backend::default(),
            cup_region: None,
            eval_places: None,
        }
    }

    #[test]
    fn toml_round_trip_and_typed_values() {
        let s = spec();
        let back: SweepSpec = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(back.differences(&s), Vec::<String>::new());
        let t: SweepSpec =
            toml::from_str("seeds = 3\n[[grid]]\nname = \"learner.eta\"\nvalues = [0.03, 1, true, \"x\"]\n").unwrap();
        let v: Vec<String> = t.grid[0].values.iter().map(GridValue::spelling).collect();
        assert_eq!(v, ["0.03", "1", "true", "x"]);
        assert_eq!((t.seed, t.cycles, t.backend.max_array), (1, 400_000, 1000));
        assert!(toml::from_str::<SweepSpec>("seeds = 1\nseedz = 2\n").is_err());
    }

    #[test]
    fn bad_grids_are_refused_with_their_argument() {
        for (arg, why) in [
            ("plant.kp", "no '='"),
            ("kp=1,2", "no '.'"),
            ("plant.kp=1,,2", "empty value"),
            ("plant.kp=", "empty value"),
        ] {
            let e = parse_grid_arg(arg).unwrap_err();
            assert!(e.contains(why) && e.contains(arg), "{arg}: {e}");
        }
        let mut s = spec();
        s.grid.push(parse_grid_arg("plant.kp=1").unwrap());
        assert!(s.check().unwrap_err().to_string().contains("two grids"));
        let mut s = spec();
        s.grid[0] = parse_grid_arg("plant.kp=700,700").unwrap();
        assert!(s.check().unwrap_err().to_string().contains("700 is repeated"));
        let mut s = spec();
        s.seeds = 0;
        assert!(s.check().unwrap_err().to_string().contains("--seeds"));
    }

    #[test]
    fn differences_name_the_field_but_ignore_the_backend() {
        let a = spec();
        let mut b = spec();
        b.backend.kind = BackendKind::Slurm;
        b.backend.threads = 7;
        assert!(a.differences(&b).is_empty());
        b.grid[0] = parse_grid_arg("plant.kp=700,900").unwrap();
        b.cycles = 10;
        let d = a.differences(&b);
        assert_eq!(d.len(), 2, "{d:?}");
        assert!(d[0].starts_with("cycles: 2000 here, 10"), "{d:?}");
        assert!(d[1].contains("plant.kp=700,800 here, plant.kp=700,900"), "{d:?}");
    }
}
