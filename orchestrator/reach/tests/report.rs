//! The figures, their data files and the report after a short run, and the seed sweep
//! (through the built FMUs, see tests/common).

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::*;

fn csv_rows(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut lines = text.lines();
    let head: Vec<String> =
        lines.next().unwrap_or_else(|| panic!("{} is empty", p.display())).split(',').map(str::to_owned).collect();
    let rows: Vec<Vec<String>> =
        lines.filter(|l| !l.is_empty()).map(|l| l.split(',').map(str::to_owned).collect()).collect();
    for r in &rows {
        assert_eq!(r.len(), head.len(), "{}: ragged row {r:?}", p.display());
    }
    (head, rows)
}

fn col(head: &[String], name: &str) -> usize {
    head.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {head:?}"))
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn short_run_writes_every_figure_its_data_and_the_report() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    let o = train_ok(&out, &["--cycles", "3000", "--seed", "3"]);
    // a quiet run prints one line: where the report is
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.trim().ends_with("report.md"), "stdout: {stdout}");

    for stem in ["fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "learning_curve", "workspace"] {
        for ext in ["png", "svg"] {
            let p = out.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&p).unwrap_or_else(|_| panic!("{} missing", p.display())).len();
            assert!(len > 1000, "{} is only {len} bytes", p.display());
        }
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
    let eval = json(&out.join("eval.json"));
    let trained = &eval["conditions"]["trained"];
    let valid = trained["valid_postures"].as_u64().unwrap() as usize;

    // Fig. 3a: the three conditions with the paper's numbers beside ours
    let (h, rows) = csv_rows(&out.join("fig3a.csv"));
    let names: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert!(names.contains(&"before") && names.contains(&"trained"), "{names:?}");
    let paper: Vec<f64> = rows.iter().map(|r| r[col(&h, "paper_mean_time_s")].parse().unwrap()).collect();
    assert!(paper.contains(&1.79) && paper.contains(&0.47));

    // Fig. 4: one trajectory per valid grid posture, split by cup hit as in eval.json
    let (h, rows) = csv_rows(&out.join("fig4.csv"));
    let mut per: BTreeMap<usize, (u8, usize)> = BTreeMap::new();
    for r in &rows {
        let k: usize = r[col(&h, "trial")].parse().unwrap();
        let hit: u8 = r[col(&h, "cup_hit")].parse().unwrap();
        let e = per.entry(k).or_insert((hit, 0));
        assert_eq!(e.0, hit);
        e.1 += 1;
    }
    assert_eq!(per.len(), valid, "fig4 trajectories vs valid postures");
    let hits = per.values().filter(|v| v.0 == 1).count() as u64;
    assert_eq!(hits, trained["cup_hits"].as_u64().unwrap());
    for (k, (_, n)) in &per {
        let c = trained["trials"][*k]["cycles"].as_u64().unwrap() as usize;
        assert_eq!(*n, c + 1, "trial {k}: samples = cycles + 1");
    }

    // Fig. 5: EP dots for every step of the trained trials, a density, one trial
    let (_, rows) = csv_rows(&out.join("fig5.csv"));
    let steps: u64 = trained["trials"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["valid"].as_bool().unwrap())
        .map(|t| t["cycles"].as_u64().unwrap())
        .sum();
    assert!(rows.len() as u64 >= steps, "{} EPs for {steps} steps", rows.len());
    let (h, rows) = csv_rows(&out.join("fig5b_density.csv"));
    let total: u64 = rows.iter().map(|r| r[col(&h, "count")].parse::<u64>().unwrap()).sum();
    assert!(total > 0);
    let (_, rows) = csv_rows(&out.join("fig5c.csv"));
    assert!(rows.len() >= 2);

    // Fig. 3b / 6: the 3 x 3 grid
    let (h, rows) = csv_rows(&out.join("fig6.csv"));
    for c in ["before", "trained"] {
        assert_eq!(rows.iter().filter(|r| r[col(&h, "condition")] == c).count(), 9);
    }
    let (h, rows) = csv_rows(&out.join("fig6b.csv"));
    let trials: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[col(&h, "trial")].as_str()).collect();
    assert!(!trials.is_empty() && trials.len() <= 9);
    assert!(out.join("fig3b.csv").is_file());

    // Fig. 7: four panels of 3000 points, exploration shrinking as A rises
    let (h, rows) = csv_rows(&out.join("fig7.csv"));
    let mut by_a: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for r in &rows {
        by_a.entry(r[col(&h, "ability")].clone())
            .or_default()
            .push((r[col(&h, "fingertip_x")].parse().unwrap(), r[col(&h, "fingertip_y")].parse().unwrap()));
    }
    assert_eq!(by_a.keys().cloned().collect::<Vec<_>>(), ["0.1", "0.3", "0.6", "0.9"]);
    for v in by_a.values() {
        assert_eq!(v.len(), 3000);
    }
    let spread = |p: &[(f64, f64)]| reach::analysis::rms_spread(p);
    let s: Vec<f64> = ["0.1", "0.3", "0.6", "0.9"].iter().map(|a| spread(&by_a[*a])).collect();
    assert!(s[3] < 0.25 * s[0], "spread at A = 0.9 ({}) not well below A = 0.1 ({})", s[3], s[0]);
    // with the default's unit-power noise (docs/calibration.md v3.5) the exploration at A = 0.1
    // and 0.3 both fill the working space (about 0.26 m each), then it shrinks
    assert!(s[0].min(s[1]) > s[2] && s[2] > s[3], "spreads {s:?}");
    let (h, rows) = csv_rows(&out.join("fig7_spread.csv"));
    assert_eq!(rows.len(), 4);
    let rs: Vec<f64> = rows.iter().map(|r| r[col(&h, "rms_spread_m")].parse().unwrap()).collect();
    for (a, b) in rs.iter().zip(&s) {
        assert!((a - b).abs() < 1e-9);
    }

    // Fig. 8: one trial from 90/90 deg, and its lead computed by analysis::lead_time
    let (h, rows) = csv_rows(&out.join("fig8.csv"));
    assert!(rows.len() >= 2);
    let first_s: f64 = rows[0][col(&h, "shoulder_deg")].parse().unwrap();
    let first_e: f64 = rows[0][col(&h, "elbow_deg")].parse().unwrap();
    assert!((first_s - 90.0).abs() < 0.5 && (first_e - 90.0).abs() < 0.5);
    let lead = json(&out.join("fig8_lead.json"));
    assert!(lead["method"].as_str().unwrap().contains("cross-correlation"));
    assert!(lead.get("inversion_lead_shoulder_s").is_some() && lead.get("inversion_lead_elbow_s").is_some());
    let get = |c: &str| -> Vec<f64> {
        rows.iter().filter_map(|r| r[col(&h, c)].parse::<f64>().ok()).map(f64::to_radians).collect()
    };
    let (ep, j) = (get("ep_desired_shoulder_deg"), get("shoulder_deg"));
    let n = ep.len();
    let l = reach::analysis::lead_time(&ep, &j[..n], 0.01, 30);
    match (l, lead["shoulder"].as_object()) {
        (Some(l), Some(o)) => assert_eq!(Some(l.shift), o["shift"].as_i64()),
        (None, None) => {}
        (a, b) => panic!("lead mismatch {a:?} vs {b:?}"),
    }

    // learning curve and workspace
    let (_, rows) = csv_rows(&out.join("learning_curve.csv"));
    assert!(!rows.is_empty());
    let (h, rows) = csv_rows(&out.join("workspace.csv"));
    for kind in ["edge", "arm", "eye", "cup", "handle"] {
        assert!(rows.iter().any(|r| r[col(&h, "kind")] == kind), "workspace.csv lacks {kind}");
    }
    let g = json(&out.join("geometry.json"));
    assert!(g["fk_check_residual_m"].as_f64().unwrap() < 2e-3, "{g}");

    // the report: paper vs this run, every figure, in Markdown and HTML
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for needle in ["1.79", "1.40", "0.47", "13 of 64", "GUID", "seed 3", "Fig. 8 lead"] {
        assert!(md.contains(needle), "report.md lacks {needle:?}");
    }
    for stem in ["fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "learning_curve", "workspace"] {
        assert!(md.contains(&format!("({stem}.png)")), "report.md lacks {stem}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("<img src=\"fig7.png\""));
    // no absolute path of this machine in the report
    assert!(!md.contains(d.path().to_str().unwrap()));

    // `reach report DIR` regenerates the same data
    let before = std::fs::read(out.join("fig7.csv")).unwrap();
    std::fs::remove_file(out.join("fig7.csv")).unwrap();
    let o = run(&["report", "--quiet", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("fig7.csv")).unwrap(), before);
}

#[test]
fn seed_sweep_of_two_short_seeds_gives_a_ci_table() {
    // `train --seeds N` is a sweep without a grid: its runs in OUT/seed-<s>/, sweep.csv
    // (one row per run) and summary.csv (the mean and 95% CI over the seeds).
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("sweep");
    let o = train_ok(&out, &["--cycles", "1500", "--seed", "5", "--seeds", "2"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.trim().ends_with("sweep.md"), "stdout: {stdout}");
    for s in ["seed-5", "seed-6"] {
        assert!(out.join(s).join("eval.json").is_file());
        assert!(out.join(s).join("report.md").is_file());
    }
    let (h, rows) = csv_rows(&out.join("sweep.csv"));
    assert_eq!(rows.iter().map(|r| r[col(&h, "seed")].as_str()).collect::<Vec<_>>(), ["5", "6"]);
    assert!(rows.iter().all(|r| r[col(&h, "status")] == "ok"), "{rows:?}");
    let (hs, sums) = csv_rows(&out.join("summary.csv"));
    assert_eq!(sums.len(), 1);
    assert_eq!(sums[0][col(&hs, "n")], "2");
    for (cond, m) in [("before", "before_s"), ("trained", "trained_s")] {
        let mean = num(&hs, &sums[0], &format!("{m}_mean"));
        let (lo, hi) = (num(&hs, &sums[0], &format!("{m}_ci95_lo")), num(&hs, &sums[0], &format!("{m}_ci95_hi")));
        assert!(lo <= mean && mean <= hi, "{m}: {lo} {mean} {hi}");
        // the mean is the mean of the two seeds' eval.json
        let per: Vec<f64> = ["seed-5", "seed-6"]
            .iter()
            .map(|s| json(&out.join(s).join("eval.json"))["conditions"][cond]["mean_time_s"].as_f64().unwrap())
            .collect();
        assert!((mean - (per[0] + per[1]) / 2.0).abs() < 1e-9);
        assert_eq!(rows.iter().map(|r| num(&h, r, m)).collect::<Vec<_>>(), per);
    }
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(md.contains("1 settings x 2 seeds") && md.contains("`seed-<s>/`"), "{md}");
    assert!(out.join("sweep.html").is_file() && out.join("sweep.toml").is_file());
}

/// (header, rows) of a CSV as numbers by column name.
fn num(h: &[String], r: &[String], c: &str) -> f64 {
    r[col(h, c)].parse().unwrap_or_else(|_| panic!("{c}: {:?}", r[col(h, c)]))
}

#[test]
fn ep_field_and_value_map_read_through_fmi_equal_what_inspect_computes_from_the_weights() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    train_ok(&out, &["--cycles", "3000", "--seed", "3"]);
    let (h, rows) = csv_rows(&out.join("ep_field.csv"));
    let (hv, vrows) = csv_rows(&out.join("value_map.csv"));
    assert_eq!(rows.len(), vrows.len());
    let moments: std::collections::BTreeSet<String> = rows.iter().map(|r| r[col(&h, "moment")].clone()).collect();
    assert!(moments.contains("before") && moments.contains("trained"), "{moments:?}");
    // inspect, built from the learner crate, reads the same saved states' weights directly
    let cargo = std::process::Command::new(env!("CARGO"))
        .args(["build", "--release", "--quiet", "-p", "reach-learner", "--example", "inspect"])
        .current_dir(repo_root())
        .output()
        .unwrap();
    assert!(cargo.status.success(), "{}", stderr(&cargo));
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo_root().join("target"));
    let inspect = target.join("release").join("examples").join("inspect");
    for (moment, file) in [
        ("before", "learner_before.bin"),
        ("after_3_contacts", "learner_after_3_contacts.bin"),
        ("trained", "learner_state.bin"),
    ] {
        let ours: Vec<&Vec<String>> = rows.iter().filter(|r| r[col(&h, "moment")] == moment).collect();
        let values: Vec<&Vec<String>> = vrows.iter().filter(|r| r[col(&hv, "moment")] == moment).collect();
        if !out.join(file).is_file() {
            assert!(ours.is_empty(), "{moment}: a field without a saved learner");
            continue;
        }
        assert_eq!(ours.len(), 441, "{moment}: the arm map's 21 x 21 units");
        let (pan, tilt) = (num(&h, ours[0], "gaze_pan_deg"), num(&h, ours[0], "gaze_tilt_deg"));
        let o = std::process::Command::new(&inspect)
            .arg(out.join(file))
            .args([pan.to_string(), tilt.to_string()])
            .args(["--units", "--csv"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        let mut lines = text.lines();
        let ih: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
        let irows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_owned).collect()).collect();
        assert_eq!(irows.len(), 441);
        let mut worst = (0f64, 0f64);
        for ((r, v), i) in ours.iter().zip(&values).zip(&irows) {
            for (a, b) in [("shoulder_deg", "shoulder_deg"), ("elbow_deg", "elbow_deg")] {
                assert!((num(&h, r, a) - num(&ih, i, b)).abs() < 1e-5, "{moment}: postures differ {r:?} {i:?}");
            }
            for (a, b) in [("ep_desired_shoulder_deg", "ep_d_shoulder_deg"), ("ep_desired_elbow_deg", "ep_d_elbow_deg")]
            {
                worst.0 = worst.0.max((num(&h, r, a) - num(&ih, i, b)).abs());
            }
            worst.1 = worst.1.max((num(&hv, v, "value") - num(&ih, i, "value")).abs());
        }
        assert!(worst.0 < 1e-4, "{moment}: EP_d through FMI and from the weights differ by {} deg", worst.0);
        assert!(worst.1 < 1e-8, "{moment}: value through FMI and from the weights differ by {}", worst.1);
        if moment == "before" {
            // the initial weights are uniform: EP_d is the middle of the output map, v = 0
            for (r, v) in ours.iter().zip(&values) {
                assert!((num(&h, r, "ep_desired_shoulder_deg") - 90.0).abs() < 1e-6, "{r:?}");
                assert!((num(&h, r, "ep_desired_elbow_deg") - 80.0).abs() < 1e-6, "{r:?}");
                assert_eq!(num(&hv, v, "value"), 0.0);
            }
        }
    }
    // the report shows both figures and the table of what the learner knows
    for stem in ["ep_field", "value_map"] {
        assert!(std::fs::metadata(out.join(format!("{stem}.png"))).unwrap().len() > 1000);
        assert!(out.join(format!("{stem}.svg")).is_file());
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("What the learner knows") && md.contains("(ep_field.png)") && md.contains("(value_map.png)"));
    let rep = json(&out.join("report.json"));
    let k = &rep["knowledge"]["before"];
    assert!((k["ep_desired_mean_deg"][0].as_f64().unwrap() - 90.0).abs() < 1e-6, "{k}");
}

/// The phenomena table has every row of the paper's claims, and the HTML renders the
/// emphasis of its cells.
#[test]
fn phenomena_table_covers_issue_15_and_html_renders_emphasis() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    train_ok(&out, &["--cycles", "2000", "--seed", "4"]);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let table: Vec<&str> = md
        .split("### Do the paper's phenomena appear?")
        .nth(1)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with('|'))
        .collect();
    assert_eq!(table[0], "| phenomenon | paper | this run | verdict |");
    for needle in [
        "untrained exploration",
        "three contacts",
        "trained reaching",
        "a minority hit it",
        "fingertips (Fig. 6)",
        "handle_touch_fingertip",
        "lead both joints (Fig. 8",
        "covers the working space (Fig. 7)",
        "time out",
        "arm-map cells",
    ] {
        assert!(table.iter().any(|l| l.contains(needle)), "the table lacks {needle:?}:\n{}", table.join("\n"));
    }
    // a 2000-cycle run is far from the paper: some verdict is a bold no
    assert!(table.iter().any(|l| l.contains("**no**")));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<strong>no</strong>"), "no emphasis in report.html");
    assert!(!html.contains("**"), "literal ** in report.html");
    // the coverage of the untrained evaluation, counted independently from eval_before.csv
    let (h, rows) = csv_rows(&out.join("eval_before.csv"));
    let mut cells = std::collections::BTreeSet::new();
    for r in &rows {
        let (s, e) = (num(&h, r, "shoulder").to_degrees(), num(&h, r, "elbow").to_degrees());
        cells.insert(((s / 9.0).round() as i64, (e / 8.0).round() as i64));
    }
    let rep = json(&out.join("report.json"));
    assert_eq!(rep["untrained_cells"].as_u64().unwrap() as usize, cells.len());
}

/// The planar kinematics the report draws with, against the plant's own fingertip at
/// every start posture of an evaluation (the formula of docs/design.md's frame).
fn check_kinematics_against_the_plant(out: &Path) -> f64 {
    let g = json(&out.join("geometry.json"));
    let k = &g["kinematics"];
    let l1 = k["upper_arm_length"].as_f64().unwrap();
    let (a, b) = (k["tip_offset"][0].as_f64().unwrap(), k["tip_offset"][1].as_f64().unwrap());
    let m = if k["mirrored"].as_bool().unwrap() { -1.0 } else { 1.0 };
    let (h, rows) = csv_rows(&out.join("eval_before.csv"));
    let mut worst = 0f64;
    let mut n = 0;
    for r in rows.iter().filter(|r| num(&h, r, "time") == 0.0) {
        let (s, e) = (num(&h, r, "shoulder"), num(&h, r, "elbow"));
        let x = l1 * s.cos() + a * (s + e).cos() - b * (s + e).sin();
        let y = l1 * s.sin() + a * (s + e).sin() + b * (s + e).cos();
        let d = (m * x - num(&h, r, "fingertip_x")).hypot(y - num(&h, r, "fingertip_y"));
        worst = worst.max(d);
        n += 1;
    }
    assert!(n > 30, "{n} start postures");
    worst
}

#[test]
fn mirrored_arm_and_turned_handle_are_drawn_where_the_plant_puts_them() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    let angle = 2.5f64;
    let set = format!("plant.handle_angle={angle}");
    train_ok(&out, &["--cycles", "1500", "--seed", "2", "--set", "plant.mirror=true", "--set", &set]);
    let g = json(&out.join("geometry.json"));
    assert!(g["kinematics"]["mirrored"].as_bool().unwrap(), "{g}");
    let res = g["fk_check_residual_m"].as_f64().unwrap();
    assert!(res < 2e-3, "fk check residual {res} m under mirror");
    let worst = check_kinematics_against_the_plant(&out);
    assert!(worst < 2e-3, "the report's kinematics miss the plant's fingertip by {worst} m");
    // the handle where handle_angle puts it on the default cup (-0.205, 0.365), radius 0.0275
    // (systems/paper, docs/calibration.md v3.5)
    let (h, rows) = csv_rows(&out.join("workspace.csv"));
    let handle = rows.iter().find(|r| r[col(&h, "kind")] == "handle").unwrap();
    let (hx, hy) = (num(&h, handle, "x"), num(&h, handle, "y"));
    assert!(
        (hx - (-0.205 + 0.0275 * angle.cos())).abs() < 1e-9 && (hy - (0.365 + 0.0275 * angle.sin())).abs() < 1e-9,
        "handle at ({hx}, {hy})"
    );
    // the arm at 90/90 deg: a left arm's forearm points to +x (a right arm's to -x)
    let arm: Vec<(f64, f64)> =
        rows.iter().filter(|r| r[col(&h, "kind")] == "arm").map(|r| (num(&h, r, "x"), num(&h, r, "y"))).collect();
    assert!(arm.last().unwrap().0 > 0.05, "{arm:?}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains(&format!("at {:.1} deg about the cup axis", angle.to_degrees())),
        "report.md does not name the handle angle"
    );
}

#[test]
fn default_arm_kinematics_match_the_plant_at_every_start_posture() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    // the right arm: the stated system (systems/mirrored binds mirror = true)
    let stated = stated_system();
    train_ok(&out, &["--cycles", "1000", "--seed", "2", "--system", stated.to_str().unwrap()]);
    let g = json(&out.join("geometry.json"));
    assert!(!g["kinematics"]["mirrored"].as_bool().unwrap(), "{g}");
    let worst = check_kinematics_against_the_plant(&out);
    assert!(worst < 2e-3, "the report's kinematics miss the plant's fingertip by {worst} m");
}
