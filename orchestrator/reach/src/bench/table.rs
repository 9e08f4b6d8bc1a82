//! The table `reach bench` prints.

use std::fmt::Write as _;

use super::Report;

impl Report {
    /// The markdown tables and context lines of `reach bench`.
    pub fn table(&self) -> String {
        let r = &self.run;
        let mut s = String::new();
        let mut row = |k: &str, v: String| {
            let _ = writeln!(s, "| {k} | {v} |");
        };
        row("measure", "value".into());
        row("---", "---".into());
        row("master cycles (trials, resets, evaluation off)", format!("{}", r.cycles));
        row("cycles per second", format!("{:.0}", r.cycles_per_s));
        row("time per cycle (closed loop)", format!("{:.2} us", r.loop_us));
        row(
            "  of it: learner / plant / master (timed inside the loop)",
            format!("{:.2} / {:.2} / {:.2} us", r.loop_learner_us, r.loop_plant_us, r.loop_master_us),
        );
        row("plant step alone, replaying the loop's trials (set + doStep + get)", format!("{:.2} us", r.plant_us));
        row("learner step alone, replaying the loop's inputs (set + doStep + get)", format!("{:.2} us", r.learner_us));
        row(
            "learner step, dense reference path (dense_updates=true)",
            match (self.learner_dense_us, self.learner_dense_steps) {
                (Some(u), Some(n)) => format!("{u:.2} us ({n} steps)"),
                _ => format!("not measured: {}", self.learner_dense_missing.as_deref().unwrap_or("?")),
            },
        );
        row("plant reset + initialization", format!("{:.2} us", r.plant_reset_init_us));
        if let Some(p) = &r.places {
            row(&format!("  at the next place of {}", p.cup_region), format!("{:.2} us", p.plant_reset_place_us));
            row(
                &format!(
                    "trial start (reset + {} steps): at a new place / at the same place",
                    super::measure::START_STEPS
                ),
                format!("{:.1} / {:.1} us", p.trial_start_new_place_us, p.trial_start_same_place_us),
            );
        }
        row("loop minus the FMUs alone and the resets", format!("{:.3} us", r.master_overhead_us));
        row(
            "peak RSS of reach (VmHWM)",
            self.peak_rss_mb.map(|m| format!("{m:.1} MB")).unwrap_or_else(|| "not available".into()),
        );
        match (&self.reference, self.speedup) {
            (Some(x), Some(sp)) => {
                row(
                    &format!("NumPy+fmpy reference loop, per cycle ({} cycles)", x.cycles),
                    format!("{:.1} us", x.reference_us),
                );
                row("speedup over the reference", format!("{sp:.1}x"));
            }
            _ => {
                row(
                    "NumPy+fmpy reference loop, per cycle",
                    format!("not measured: {}", self.reference_missing.as_deref().unwrap_or("?")),
                );
                row("speedup over the reference", "-".into());
            }
        }
        if let Some(rows) = &self.scaling {
            s.push('\n');
            s.push_str("| threads | seeds x cycles | wall | seeds/s | cycles/s | speedup | parallel efficiency |\n");
            s.push_str("| --- | --- | --- | --- | --- | --- | --- |\n");
            for x in rows {
                let _ = writeln!(
                    s,
                    "| {} | {} x {} | {:.2} s | {:.3} | {:.0} | {:.2}x | {:.0} % |",
                    x.threads,
                    x.seeds,
                    x.cycles_per_seed,
                    x.wall_s,
                    x.seeds_per_s,
                    x.cycles_per_s,
                    x.speedup,
                    x.efficiency * 100.0
                );
            }
        }
        s.push('\n');
        let m = &self.machine;
        let _ = writeln!(
            s,
            "reach {} on {} ({} cores, {}-{}), learner kernels {}",
            self.reach_version,
            m.cpu.as_deref().unwrap_or("an unknown CPU"),
            m.cores,
            m.arch,
            m.os,
            self.kernels_simd
        );
        let _ = writeln!(s, "plant {}", self.fmus.plant.file);
        let _ = writeln!(s, "learner {}", self.fmus.learner.file);
        if !self.set.is_empty() {
            let _ = writeln!(s, "parameter overrides: --set {}", self.set.join(" --set "));
        }
        if let Some(x) = &self.reference {
            let _ = writeln!(
                s,
                "reference: Python {}, NumPy {}, fmpy {}, {} actor ({})",
                x.python_version.as_deref().unwrap_or("?"),
                x.numpy.as_deref().unwrap_or("?"),
                x.fmpy.as_deref().unwrap_or("?"),
                x.dtype.as_deref().unwrap_or("?"),
                x.python
            );
        }
        s
    }
}
