//! What a saved learner knows: the actor's desired EP and the critic's value over the joint
//! space, for one gaze.
//!
//! ```sh
//! cargo run --release -p reach-learner --example inspect -- RUN/learner_after_3_contacts.bin \
//!     [pan_deg tilt_deg] [--grid N | --units] [--csv] > field.csv
//! ```
//!
//! The file is a learner state as `reach` writes it (`learner_*.bin`, an FMU state of the
//! export layer wrapping the learner's own bytes) or a bare [`Learner::to_bytes`] state. The
//! gaze defaults to the converged gaze of the default plant (pan 0, tilt -46.77 deg).
//!
//! For each posture of an N x N grid over the joint ranges (default 9 x 8 cell centres; with
//! `--units` the 21 x 21 preferred postures of the arm map's units, shoulder-major) it
//! computes, from the stored weights directly (no step is taken, nothing changes):
//! EP_d with both input maps, EP_d with the gaze map alone (what generalises over every
//! posture), the summed output activation, and the critic's value. `--csv` prints one line
//! per posture; without it a summary (means, spreads, where EP_d points) is printed.
//!
//! ```sh
//! cargo run --release -p reach-learner --example inspect -- --weights RUN/snapshots/*.bin > weights.csv
//! ```
//!
//! `--weights` prints one CSV line per state file instead: its learning steps, the actor's
//! weights from the arm map and from the gaze map (mean, RMS and largest |w|, and the share
//! above 0.01), and the critic's weights (mean, min, max): how the weights change over a
//! training run whose learners `reach train --snapshot-every N` saved.

use reach_learner::maps::{encode, readout, Axis, INPUTS, INTERVALS, UNITS};
use reach_learner::Learner;

/// The learner's bytes inside an export-layer snapshot (`FMI2SNAP`), or the bytes as they are.
fn learner_bytes(b: &[u8]) -> Result<&[u8], String> {
    if b.len() < 8 || &b[..8] != b"FMI2SNAP" {
        return Ok(b);
    }
    let mut p = 12usize;
    let u32_at = |p: usize| u32::from_le_bytes(b[p..p + 4].try_into().unwrap()) as usize;
    let glen = u32_at(p);
    p += 4 + glen + 1 + 1 + 8;
    let n = u32_at(p);
    p += 4 + 8 * n;
    if b.get(p) != Some(&1) {
        return Err("the snapshot holds no model".into());
    }
    p += 1;
    let len = u64::from_le_bytes(b[p..p + 8].try_into().unwrap()) as usize;
    p += 8;
    b.get(p..p + len).ok_or_else(|| "truncated snapshot".to_string())
}

struct Probe {
    w: Vec<f32>,
    critic: Vec<f64>,
    axes: [Axis; 4],
    floor: f64,
}

/// What [`Probe::at`] reads at one posture: (EP_d with both maps, EP_d with the gaze map
/// only, sum of activations, value); EP in rad.
type Row = ([f64; 2], Option<[f64; 2]>, f64, f64);

impl Probe {
    /// (EP_d with both maps, EP_d with the gaze map only, sum of activations, value); EP in rad.
    fn at(&self, s: f64, e: f64, pan: f64, tilt: f64) -> Row {
        let mut x = vec![0f32; INPUTS];
        let mut active = Vec::new();
        let jg = [self.axes[0].to_grid(s), self.axes[1].to_grid(e)];
        encode(jg[0], jg[1], self.floor, &mut x[..UNITS], 0, &mut active);
        encode(self.axes[2].to_grid(pan), self.axes[3].to_grid(tilt), self.floor, &mut x[UNITS..], UNITS, &mut active);
        let act = |rows: &mut dyn Iterator<Item = usize>| -> Vec<f64> {
            let mut y = vec![0f64; UNITS];
            for i in rows {
                if x[i] != 0.0 {
                    for (yj, &w) in y.iter_mut().zip(&self.w[i * UNITS..(i + 1) * UNITS]) {
                        *yj += w as f64 * x[i] as f64;
                    }
                }
            }
            y.iter().map(|v| v.tanh().max(0.0)).collect()
        };
        let both = act(&mut (0..INPUTS));
        let gaze = act(&mut (UNITS..INPUTS));
        let to_rad = |g: [f64; 2]| [self.axes[0].from_grid(g[0]), self.axes[1].from_grid(g[1])];
        let ep = readout(&both).map(to_rad).unwrap_or([s, e]);
        let ep_gaze = readout(&gaze).map(to_rad);
        let value: f64 = (0..UNITS).map(|i| self.critic[i] * x[i] as f64).sum();
        (ep, ep_gaze, both.iter().sum(), value)
    }
}

/// `--weights`: one line per state file.
fn weights(files: &[String]) {
    println!("file,steps,arm_mean,arm_rms,arm_max_abs,arm_share_above_0.01,gaze_mean,gaze_rms,gaze_max_abs,gaze_share_above_0.01,critic_mean,critic_min,critic_max");
    for path in files {
        let raw = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let l = Learner::from_bytes(learner_bytes(&raw).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"));
        let w = l.actor_weights();
        let stats = |rows: std::ops::Range<usize>| {
            let v: Vec<f64> = w[rows.start * UNITS..rows.end * UNITS].iter().map(|&x| x as f64).collect();
            let n = v.len() as f64;
            (
                v.iter().sum::<f64>() / n,
                (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
                v.iter().map(|x| x.abs()).fold(0.0, f64::max),
                v.iter().filter(|x| x.abs() > 0.01).count() as f64 / n,
            )
        };
        let (a, g) = (stats(0..UNITS), stats(UNITS..INPUTS));
        let c = l.critic_weights();
        println!(
            "{path},{},{},{},{},{},{},{},{},{},{},{},{}",
            l.steps(),
            a.0,
            a.1,
            a.2,
            a.3,
            g.0,
            g.1,
            g.2,
            g.3,
            c.iter().sum::<f64>() / c.len() as f64,
            c.iter().copied().fold(f64::MAX, f64::min),
            c.iter().copied().fold(f64::MIN, f64::max)
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--weights") {
        return weights(&args[1..]);
    }
    let mut pos = Vec::new();
    let mut csv = false;
    let mut grid: Option<usize> = None;
    let mut units = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--csv" => csv = true,
            "--grid" => grid = it.next().and_then(|v| v.parse().ok()),
            "--units" => units = true,
            _ => pos.push(a.clone()),
        }
    }
    let Some(path) = pos.first() else {
        eprintln!("usage: inspect STATE.bin [pan_deg tilt_deg] [--grid N | --units] [--csv]");
        std::process::exit(2);
    };
    let raw = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let l = Learner::from_bytes(learner_bytes(&raw).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"));
    let deg = std::f64::consts::PI / 180.0;
    let pan = pos.get(1).map(|v| v.parse::<f64>().unwrap() * deg).unwrap_or(0.0);
    let tilt = pos.get(2).map(|v| v.parse::<f64>().unwrap() * deg).unwrap_or(-46.77 * deg);
    let c = l.config();
    let p = Probe {
        w: l.actor_weights(),
        critic: l.critic_weights().to_vec(),
        axes: [
            Axis { min: c.shoulder_min, max: c.shoulder_max },
            Axis { min: c.elbow_min, max: c.elbow_max },
            Axis { min: c.pan_min, max: c.pan_max },
            Axis { min: c.tilt_min, max: c.tilt_max },
        ],
        floor: c.input_cutoff.max(reach_learner::maps::X_FLOOR),
    };
    // Postures: an N x N grid of cell centres, the 9 x 8 grid of the issue's measurement, or
    // the arm map's 21 x 21 units (their preferred postures, both range ends included).
    let (ns, ne) = grid.map(|n| (n, n)).unwrap_or((9, 8));
    let mut rows = Vec::new();
    if units {
        for i in 0..UNITS {
            let (s, e) = (p.axes[0].from_grid((i / 21) as f64), p.axes[1].from_grid((i % 21) as f64));
            rows.push((s, e, p.at(s, e, pan, tilt)));
        }
    } else {
        for i in 0..ns {
            for k in 0..ne {
                let s = c.shoulder_min + (i as f64 + 0.5) * (c.shoulder_max - c.shoulder_min) / ns as f64;
                let e = c.elbow_min + (k as f64 + 0.5) * (c.elbow_max - c.elbow_min) / ne as f64;
                rows.push((s, e, p.at(s, e, pan, tilt)));
            }
        }
    }
    if csv {
        println!("shoulder_deg,elbow_deg,ep_d_shoulder_deg,ep_d_elbow_deg,ep_gaze_shoulder_deg,ep_gaze_elbow_deg,activation_sum,value");
        for (s, e, (ep, g, a, v)) in &rows {
            let g = g.unwrap_or([f64::NAN; 2]);
            println!(
                "{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.9}",
                s / deg,
                e / deg,
                ep[0] / deg,
                ep[1] / deg,
                g[0] / deg,
                g[1] / deg,
                a,
                v
            );
        }
        return;
    }
    let n = rows.len() as f64;
    let mean = |f: &dyn Fn(&Row) -> f64| rows.iter().map(|r| f(&r.2)).sum::<f64>() / n;
    let sd = |f: &dyn Fn(&Row) -> f64| {
        let m = mean(f);
        (rows.iter().map(|r| (f(&r.2) - m).powi(2)).sum::<f64>() / n).sqrt()
    };
    println!(
        "state {path}: {} steps, gaze ({:.2}, {:.2}) deg, {} postures",
        l.steps(),
        pan / deg,
        tilt / deg,
        rows.len()
    );
    println!(
        "EP_d (both maps):      shoulder {:.1} +- {:.1} deg, elbow {:.1} +- {:.1} deg",
        mean(&|r| r.0[0] / deg),
        sd(&|r| r.0[0] / deg),
        mean(&|r| r.0[1] / deg),
        sd(&|r| r.0[1] / deg)
    );
    let g0 = rows[0].2 .1;
    match g0 {
        Some(g) => println!(
            "EP_d (gaze map only):  shoulder {:.1} deg, elbow {:.1} deg (the same at every posture)",
            g[0] / deg,
            g[1] / deg
        ),
        None => println!("EP_d (gaze map only):  no unit active"),
    }
    println!(
        "output activation sum: {:.3} +- {:.3} (uniform initial weights 0.001: about {:.3})",
        mean(&|r| r.2),
        sd(&|r| r.2),
        uniform_sum(&p, pan, tilt)
    );
    println!(
        "critic value:          {:.4} +- {:.4} (max {:.4})",
        mean(&|r| r.3),
        sd(&|r| r.3),
        rows.iter().map(|r| r.2 .3).fold(f64::MIN, f64::max)
    );
    // Where the learnt bump is: the output unit with the largest gaze-driven activation.
    let mut x = vec![0f32; INPUTS];
    let mut active = Vec::new();
    encode(p.axes[2].to_grid(pan), p.axes[3].to_grid(tilt), p.floor, &mut x[UNITS..], UNITS, &mut active);
    let mut y = vec![0f64; UNITS];
    for (i, &xi) in x.iter().enumerate().skip(UNITS) {
        if xi != 0.0 {
            for (yj, &w) in y.iter_mut().zip(&p.w[i * UNITS..(i + 1) * UNITS]) {
                *yj += w as f64 * xi as f64;
            }
        }
    }
    let (jmax, ymax) = y.iter().enumerate().fold((0, f64::MIN), |b, (j, &v)| if v > b.1 { (j, v) } else { b });
    let ymin = y.iter().cloned().fold(f64::MAX, f64::min);
    let unit = |j: usize| [p.axes[0].from_grid((j / 21) as f64) / deg, p.axes[1].from_grid((j % 21) as f64) / deg];
    let u = unit(jmax);
    println!(
        "gaze-driven net input: max {:.4} at unit ({:.0}, {:.0}) deg, min {:.4}; grid centre = ({:.0}, {:.0}) deg",
        ymax,
        u[0],
        u[1],
        ymin,
        p.axes[0].from_grid(INTERVALS / 2.0) / deg,
        p.axes[1].from_grid(INTERVALS / 2.0) / deg
    );
    // Mass of the activation above the uniform background, and its centre.
    let bg = (0.001f64 * x.iter().map(|&v| v as f64).sum::<f64>()).tanh();
    let (mut m, mut cs, mut ce) = (0.0, 0.0, 0.0);
    for (j, &yj) in y.iter().enumerate() {
        let a = yj.tanh().max(0.0) - bg;
        if a > 0.0 {
            m += a;
            let uj = unit(j);
            cs += a * uj[0];
            ce += a * uj[1];
        }
    }
    if m > 0.0 {
        println!(
            "gaze-driven activation above the uniform background ({bg:.4} per unit): mass {m:.3} centred at ({:.1}, {:.1}) deg; background mass {:.3}",
            cs / m,
            ce / m,
            bg * UNITS as f64
        );
    }
}

/// The activation sum of the initial, uniform weights (0.001) at this gaze and a central posture.
fn uniform_sum(p: &Probe, pan: f64, tilt: f64) -> f64 {
    let mut x = vec![0f32; INPUTS];
    let mut active = Vec::new();
    encode(10.0, 10.0, p.floor, &mut x[..UNITS], 0, &mut active);
    encode(p.axes[2].to_grid(pan), p.axes[3].to_grid(tilt), p.floor, &mut x[UNITS..], UNITS, &mut active);
    let s: f64 = x.iter().map(|&v| v as f64).sum();
    UNITS as f64 * (0.001 * s).tanh()
}
