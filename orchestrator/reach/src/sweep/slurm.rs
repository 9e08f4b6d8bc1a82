//! The Slurm backend: `DIR/slurm/sweep.sbatch`, a job array whose task k runs the k-th
//! chunk of the sweep's runs through `reach sweep --task k DIR` (each task writes only
//! its own run folders; collecting is a separate step, so nothing races on a shared
//! file), and `--submit` through `sbatch`.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use super::plan::Plan;
use super::spec::SweepSpec;
use crate::runfolder::write_atomic;

/// A word for a shell script, in single quotes.
fn sh_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The job array's script.
pub fn sbatch_script(spec: &SweepSpec, plan: &Plan, dir: &Path, reach: &Path) -> String {
    let b = &spec.backend;
    let (tasks, per) = plan.chunks(b.max_array);
    let mut s = String::from("#!/bin/bash\n");
    s.push_str("#SBATCH --job-name=reach-sweep\n");
    s.push_str(&format!("#SBATCH --array=0-{}\n", tasks - 1));
    s.push_str(&format!("#SBATCH --cpus-per-task={}\n", b.cpus_per_task));
    s.push_str(&format!("#SBATCH --output={}\n", dir.join("slurm").join("task-%a.log").display()));
    for (k, v) in [("partition", &b.partition), ("time", &b.time), ("mem", &b.mem)] {
        if let Some(v) = v {
            s.push_str(&format!("#SBATCH --{k}={v}\n"));
        }
    }
    s.push_str(&format!(
        "# Written by `reach sweep --backend slurm`: {} runs in {tasks} array tasks of up to {per} runs each.\n\
         # Each task runs its runs with --cpus-per-task of them at a time and writes only their folders.\n\
         # When all are done: reach sweep --collect {}\n",
        plan.runs.len(),
        dir.display()
    ));
    s.push_str(&format!(
        "exec {} sweep --task \"$SLURM_ARRAY_TASK_ID\" {}\n",
        sh_quote(&reach.display().to_string()),
        sh_quote(&dir.display().to_string())
    ));
    s
}

/// Write `DIR/slurm/sweep.sbatch`; returns its path.
pub fn write(spec: &SweepSpec, plan: &Plan, dir: &Path) -> Result<PathBuf> {
    let reach = std::env::current_exe().context("cannot find the reach executable")?;
    let reach = std::fs::canonicalize(&reach).unwrap_or(reach);
    let sd = dir.join("slurm");
    std::fs::create_dir_all(&sd).with_context(|| format!("cannot create {}", sd.display()))?;
    let p = sd.join("sweep.sbatch");
    write_atomic(&p, sbatch_script(spec, plan, dir, &reach).as_bytes())?;
    Ok(p)
}

/// `sbatch` is on PATH (checked before any run starts when `--submit` is given).
pub fn check_sbatch() -> Result<()> {
    match Command::new("sbatch").arg("--version").output() {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => {
            bail!("--submit: `sbatch --version` failed ({}): {}", o.status, String::from_utf8_lossy(&o.stderr).trim())
        }
        Err(e) => bail!(
            "--submit: sbatch is not on PATH ({e}); write the script without --submit and submit it on the cluster"
        ),
    }
}

/// Submit the script; returns the job id (also written to `DIR/slurm/job_id`).
pub fn submit(script: &Path, dir: &Path) -> Result<String> {
    let o = Command::new("sbatch").arg("--parsable").arg(script).output().context("cannot run sbatch")?;
    if !o.status.success() {
        bail!("sbatch {} failed ({}): {}", script.display(), o.status, String::from_utf8_lossy(&o.stderr).trim());
    }
    let out = String::from_utf8_lossy(&o.stdout);
    let id = out.trim().split(';').next().unwrap_or("").to_owned();
    if id.is_empty() {
        bail!("sbatch printed no job id: {out}");
    }
    write_atomic(&dir.join("slurm").join("job_id"), format!("{id}\n").as_bytes())?;
    Ok(id)
}

#[cfg(test)]
mod tests {
    use super::super::spec::{parse_grid_arg, Backend, SweepSpec, SPEC_FORMAT};
    use super::*;

    #[test]
    fn script_sizes_the_array_and_quotes_paths() {
        let mut spec = SweepSpec {
            format: SPEC_FORMAT,
            seeds: 3,
            seed: 1,
            cycles: 10,
            system: None,
            plant: None,
            learner: None,
            set: vec![],
            report: false,
            grid: vec![parse_grid_arg("plant.kp=1,2,3,4,5").unwrap()],
            points: Vec::new(),
            mode: Default::default(),
            eval_grid: Default::default(),
            backend: Backend::default(),
            cup_region: None,
            eval_places: None,
        };
        spec.backend.max_array = 4;
        spec.backend.partition = Some("short".into());
        let plan = Plan::new(&spec, Path::new("/d/it's"));
        let s = sbatch_script(&spec, &plan, Path::new("/d/it's"), Path::new("/bin/reach"));
        // 15 runs, at most 4 tasks: 4 runs per task, tasks 0..3
        assert!(s.contains("#SBATCH --array=0-3\n"), "{s}");
        assert!(s.contains("#SBATCH --partition=short\n") && !s.contains("--time"), "{s}");
        assert!(s.contains("#SBATCH --output=/d/it's/slurm/task-%a.log\n"), "{s}");
        assert!(s.ends_with("exec '/bin/reach' sweep --task \"$SLURM_ARRAY_TASK_ID\" '/d/it'\\''s'\n"), "{s}");
    }
}
