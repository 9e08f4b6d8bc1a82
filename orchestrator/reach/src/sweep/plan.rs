//! The runs of a sweep: every setting of the grid (the cartesian product of its axes,
//! the first axis slowest) for every seed, in a fixed order, each with its run folder
//! `DIR/runs/<setting>/seed-<s>/` (a sweep without a grid has one setting, the sweep's
//! folder itself: `DIR/seed-<s>/`, as `reach train --seeds` writes); and the chunks of a
//! Slurm job array.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::spec::SweepSpec;
use crate::protocol::RunConfig;
use ssp::SetArg;

/// Setting folder names longer than this become a hash (with settings.json beside).
const MAX_NAME: usize = 100;

/// One setting: the grid's (parameter, value) pairs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    pub values: Vec<(String, String)>,
}

impl Setting {
    /// `plant.kp=700,learner.eta=0.03`; `base` for an empty grid.
    pub fn label(&self) -> String {
        if self.values.is_empty() {
            return "base".into();
        }
        self.values.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",")
    }

    /// The folder name: the label when it is a short, safe file name, else `s-<hash>`.
    pub fn dir_name(&self) -> String {
        let l = self.label();
        let safe = l.chars().all(|c| c.is_ascii_alphanumeric() || "._=,+-".contains(c));
        if safe && l.len() <= MAX_NAME && !l.starts_with('.') {
            l
        } else {
            use std::hash::Hasher as _;
            let mut h = fnv::FnvHasher::default();
            h.write(l.as_bytes());
            format!("s-{:016x}", h.finish())
        }
    }
}

/// One run of a sweep.
#[derive(Debug, Clone)]
pub struct Run {
    /// Its index in the sweep's order.
    pub index: usize,
    pub setting: usize,
    pub seed: u64,
}

/// The sweep laid out.
pub struct Plan {
    pub dir: PathBuf,
    /// No grid: the one setting's folder is `dir`.
    flat: bool,
    pub settings: Vec<Setting>,
    pub runs: Vec<Run>,
}

/// Every setting: each point (or none) with every setting of the grid, the points slowest,
/// then the grid's first axis.
pub fn settings(spec: &SweepSpec) -> Vec<Setting> {
    let mut out: Vec<Setting> = if spec.points.is_empty() {
        vec![Setting { values: Vec::new() }]
    } else {
        spec.points
            .iter()
            .map(|p| Setting {
                values: p
                    .set
                    .iter()
                    .map(|a| {
                        let (n, v) = a.as_str().split_once('=').expect("a parsed --set argument has '='");
                        (n.trim().to_owned(), v.trim().to_owned())
                    })
                    .collect(),
            })
            .collect()
    };
    for axis in &spec.grid {
        let mut next = Vec::with_capacity(out.len() * axis.values.len());
        for s in &out {
            for v in &axis.values {
                let mut t = s.clone();
                t.values.push((axis.name.clone(), v.spelling()));
                next.push(t);
            }
        }
        out = next;
    }
    out
}

impl Plan {
    pub fn new(spec: &SweepSpec, dir: &Path) -> Plan {
        let settings = settings(spec);
        let mut runs = Vec::new();
        for s in 0..settings.len() {
            for k in 0..spec.seeds {
                runs.push(Run { index: runs.len(), setting: s, seed: spec.seed + k });
            }
        }
        Plan { dir: dir.to_owned(), flat: spec.grid.is_empty() && spec.points.is_empty(), settings, runs }
    }

    /// `DIR/runs/<setting>/`; `DIR` without a grid.
    pub fn setting_dir(&self, setting: usize) -> PathBuf {
        if self.flat {
            self.dir.clone()
        } else {
            self.dir.join("runs").join(self.settings[setting].dir_name())
        }
    }

    /// Where the runs are, for the report: `runs/<setting>/seed-<s>/` or `seed-<s>/`.
    pub fn layout(&self) -> &'static str {
        if self.flat {
            "seed-<s>/"
        } else {
            "runs/<setting>/seed-<s>/"
        }
    }

    /// `DIR/runs/<setting>/seed-<s>/`.
    pub fn run_dir(&self, run: &Run) -> PathBuf {
        self.setting_dir(run.setting).join(format!("seed-{}", run.seed))
    }

    /// The settings of a run: the spec's system and fixed overrides, then the grid's.
    pub fn config(&self, spec: &SweepSpec, run: &Run) -> Result<RunConfig, String> {
        let mut cfg = RunConfig::paper(spec.cycles, run.seed);
        cfg.system = spec.system.clone();
        cfg.plant = spec.plant.clone();
        cfg.learner = spec.learner.clone();
        cfg.eval_grid = spec.eval_grid;
        cfg.set = spec.set.clone();
        cfg.cup_region = spec.cup_region.clone();
        cfg.eval_places = spec.eval_places.clone();
        for (n, v) in &self.settings[run.setting].values {
            if n == crate::protocol::places::AXIS {
                cfg.cup_region = crate::protocol::places::CupRegion::parse_axis(v)?;
                continue;
            }
            cfg.set.push(SetArg::parse(&format!("{n}={v}"))?);
        }
        Ok(cfg)
    }

    /// The number of array tasks and the runs of task `k`: consecutive chunks of equal
    /// size (the last may be shorter), at most `max_array` tasks.
    pub fn chunks(&self, max_array: usize) -> (usize, usize) {
        let n = self.runs.len().max(1);
        let per = n.div_ceil(max_array.max(1));
        (n.div_ceil(per), per)
    }

    /// The runs of array task `k`.
    pub fn task_runs(&self, max_array: usize, k: usize) -> &[Run] {
        let (_, per) = self.chunks(max_array);
        let a = (k * per).min(self.runs.len());
        let b = ((k + 1) * per).min(self.runs.len());
        &self.runs[a..b]
    }

    /// The array task that runs `run`.
    pub fn task_of(&self, max_array: usize, run: &Run) -> usize {
        run.index / self.chunks(max_array).1
    }
}

#[cfg(test)]
mod tests {
    use super::super::spec::{parse_grid_arg, Backend, SweepSpec, SPEC_FORMAT};
    use super::*;

    fn spec(grids: &[&str], seeds: u64) -> SweepSpec {
        SweepSpec {
            format: SPEC_FORMAT,
            seeds,
            seed: 5,
            cycles: 100,
            system: None,
            plant: None,
            learner: None,
            set: vec![ssp::SetArg::parse("learner.eta=0.05").unwrap()],
            report: false,
            grid: grids.iter().map(|g| parse_grid_arg(g).unwrap()).collect(),
            points: Vec::new(),
            mode: Default::default(),
            eval_grid: Default::default(),
            backend: Backend::default(),
            cup_region: None,
            eval_places: None,
        }
    }

    #[test]
    fn cartesian_product_first_axis_slowest_seeds_inner() {
        let s = spec(&["plant.kp=700,800", "learner.eta=0.03,0.06,0.09"], 2);
        let p = Plan::new(&s, Path::new("D"));
        assert_eq!(p.settings.len(), 6);
        assert_eq!(p.settings[0].label(), "plant.kp=700,learner.eta=0.03");
        assert_eq!(p.settings[3].label(), "plant.kp=800,learner.eta=0.03");
        assert_eq!(p.runs.len(), 12);
        assert_eq!((p.runs[1].setting, p.runs[1].seed), (0, 6));
        let cfg = p.config(&s, &p.runs[3]).unwrap();
        assert_eq!(cfg.seed, 6);
        let written: Vec<&str> = cfg.set.iter().map(SetArg::as_str).collect();
        assert_eq!(written, ["learner.eta=0.05", "plant.kp=700", "learner.eta=0.06"]);
        assert_eq!(p.run_dir(&p.runs[3]), Path::new("D/runs/plant.kp=700,learner.eta=0.06/seed-6"));
        let flat = Plan::new(&spec(&[], 3), Path::new("D"));
        assert_eq!(flat.settings[0].label(), "base");
        assert_eq!(flat.run_dir(&flat.runs[1]), Path::new("D/seed-6"));
    }

    #[test]
    fn points_are_settings_each_with_every_grid_setting() {
        let mut s = spec(&["plant.kp=700,800"], 1);
        s.points = ["plant.cup_x=-0.1 plant.cup_y=0.3", "plant.cup_x=0.05"]
            .iter()
            .map(|p| super::super::spec::Point { set: p.split(' ').map(|a| SetArg::parse(a).unwrap()).collect() })
            .collect();
        s.check().unwrap();
        let p = Plan::new(&s, Path::new("D"));
        let labels: Vec<String> = p.settings.iter().map(Setting::label).collect();
        assert_eq!(
            labels,
            [
                "plant.cup_x=-0.1,plant.cup_y=0.3,plant.kp=700",
                "plant.cup_x=-0.1,plant.cup_y=0.3,plant.kp=800",
                "plant.cup_x=0.05,plant.kp=700",
                "plant.cup_x=0.05,plant.kp=800"
            ]
        );
        let written: Vec<String> = p.config(&s, &p.runs[2]).unwrap().set.iter().map(|a| a.to_string()).collect();
        assert_eq!(written, ["learner.eta=0.05", "plant.cup_x=0.05", "plant.kp=700"]);
        // a point on a grid axis, an empty point and a repeated one are refused
        let mut bad = s.clone();
        bad.points[1].set.push(SetArg::parse("plant.kp=1").unwrap());
        assert!(bad.check().unwrap_err().to_string().contains("plant.kp is also a grid axis"));
        let mut bad = s.clone();
        bad.points[1].set.clear();
        assert!(bad.check().unwrap_err().to_string().contains("points[1]: no overrides"));
        let mut bad = s.clone();
        bad.points[1] = bad.points[0].clone();
        assert!(bad.check().unwrap_err().to_string().contains("points[1]: the same overrides"));
        // points alone: not flat, one folder per point
        s.grid.clear();
        let p = Plan::new(&s, Path::new("D"));
        assert_eq!(p.run_dir(&p.runs[1]), Path::new("D/runs/plant.cup_x=0.05/seed-5"));
    }

    #[test]
    fn unsafe_or_long_labels_become_hashes() {
        let s = Setting { values: vec![("plant.x".into(), "a/b".into())] };
        assert!(s.dir_name().starts_with("s-") && s.dir_name().len() == 18);
        let long = Setting { values: (0..20).map(|i| (format!("plant.p{i}"), "1".to_owned())).collect() };
        assert!(long.dir_name().starts_with("s-"));
    }

    #[test]
    fn chunks_cover_every_run_once_within_the_array_limit() {
        let s = spec(&["plant.kp=1,2,3,4,5,6,7"], 3); // 21 runs
        let p = Plan::new(&s, Path::new("D"));
        for max in [1, 2, 5, 20, 21, 1000] {
            let (tasks, _) = p.chunks(max);
            assert!(tasks <= max && tasks >= 1, "{max}: {tasks}");
            let mut seen = Vec::new();
            for k in 0..tasks {
                for r in p.task_runs(max, k) {
                    assert_eq!(p.task_of(max, r), k);
                    seen.push(r.index);
                }
            }
            assert_eq!(seen, (0..21).collect::<Vec<_>>(), "max {max}");
        }
        assert_eq!(p.chunks(5), (5, 5));
        assert_eq!(p.chunks(1000), (21, 1));
    }
}
