//! Start postures: uniform random draws over the joint ranges (training), a list read
//! from a postures file, and the grids of cell centres (the 8 x 8 evaluation, the
//! report's 3 x 3). A posture that touches the cup right after initialization is invalid
//! (the paper's trials start from collision-free postures): [`super::Rig::start_next`]
//! draws again, at most [`MAX_INVALID_IN_A_ROW`] times in a row.

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Invalid start postures in a row after which a run gives up (the plant's geometry
/// leaves no room to start).
pub const MAX_INVALID_IN_A_ROW: u64 = 10_000;

/// Joint ranges (rad) of the arm map: random postures and the grids cover them.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Ranges {
    pub shoulder: (f64, f64),
    pub elbow: (f64, f64),
}

impl Ranges {
    /// The centres of an n x n grid of cells over the ranges, shoulder-major:
    /// min + (k + 1/2)(max - min)/n, k = 0..n-1 (the paper's 8 x 8 evaluation, Fig. 3a).
    pub fn grid(&self, n: usize) -> Vec<(f64, f64)> {
        let (s0, s1) = self.shoulder;
        let (e0, e1) = self.elbow;
        let mut g = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                g.push((s0 + (i as f64 + 0.5) * (s1 - s0) / n as f64, e0 + (j as f64 + 0.5) * (e1 - e0) / n as f64));
            }
        }
        g
    }

    /// An n x n grid from end to end of both ranges, shoulder-major: min + k (max - min) /
    /// (n - 1).
    pub fn vertices(&self, n: usize) -> Vec<(f64, f64)> {
        let (s0, s1) = self.shoulder;
        let (e0, e1) = self.elbow;
        let at = |a: f64, b: f64, k: usize| if n > 1 { a + k as f64 * (b - a) / (n - 1) as f64 } else { 0.5 * (a + b) };
        (0..n).flat_map(|i| (0..n).map(move |j| (at(s0, s1, i), at(e0, e1, j)))).collect()
    }

    /// The evaluation's n x n starts of `grid`.
    pub fn evaluation(&self, n: usize, grid: super::config::EvalGrid) -> Vec<(f64, f64)> {
        match grid {
            super::config::EvalGrid::Centres => self.grid(n),
            super::config::EvalGrid::Vertices => self.vertices(n),
        }
    }

    /// The middle of both ranges.
    pub fn centre(&self) -> (f64, f64) {
        ((self.shoulder.0 + self.shoulder.1) / 2.0, (self.elbow.0 + self.elbow.1) / 2.0)
    }
}

/// Where training start postures come from.
// One per training run (the trainer's): boxing the ChaCha8 state would save nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum PostureSource {
    /// Uniform over the ranges from a ChaCha8 stream seeded with the run's seed (two
    /// draws per posture: shoulder, then elbow).
    Random { rng: ChaCha8Rng, ranges: Ranges },
    /// A fixed list (rad), used in order; `next` is the index of the next one.
    List { postures: Vec<(f64, f64)>, next: usize },
}

impl PostureSource {
    /// Random postures from `seed`.
    pub fn random(seed: u64, ranges: Ranges) -> PostureSource {
        PostureSource::Random { rng: ChaCha8Rng::seed_from_u64(seed), ranges }
    }

    /// The next posture (rad), or `None` when a list is exhausted.
    pub fn next_posture(&mut self) -> Option<(f64, f64)> {
        match self {
            PostureSource::Random { rng, ranges } => {
                let (s0, s1) = ranges.shoulder;
                let (e0, e1) = ranges.elbow;
                let u: f64 = rng.random();
                let v: f64 = rng.random();
                Some((s0 + u * (s1 - s0), e0 + v * (e1 - e0)))
            }
            PostureSource::List { postures, next } => {
                let p = postures.get(*next).copied();
                if p.is_some() {
                    *next += 1;
                }
                p
            }
        }
    }

    /// The position in the source, as a checkpoint records it: the RNG's word position
    /// (decimal u128), or the list index.
    pub fn position(&self) -> (String, usize) {
        match self {
            PostureSource::Random { rng, .. } => (rng.get_word_pos().to_string(), 0),
            PostureSource::List { next, .. } => ("0".into(), *next),
        }
    }

    /// Continue from a recorded [`Self::position`].
    pub fn seek(&mut self, word_pos: &str, index: usize) -> Result<()> {
        match self {
            PostureSource::Random { rng, .. } => {
                let pos: u128 = word_pos.parse().map_err(|_| anyhow!("bad RNG position '{word_pos}'"))?;
                rng.set_word_pos(pos);
            }
            PostureSource::List { next, .. } => *next = index,
        }
        Ok(())
    }
}

/// Read a postures file: CSV with columns `start_shoulder,start_elbow` or
/// `shoulder,elbow`, in degrees.
pub fn read_postures(path: &Path) -> Result<Vec<(f64, f64)>> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read postures file {}", path.display()))?;
    let headers = rdr.headers().with_context(|| format!("{}: no header line", path.display()))?.clone();
    let find = |names: &[&str]| headers.iter().position(|h| names.contains(&h));
    let (Some(si), Some(ei)) = (find(&["start_shoulder", "shoulder"]), find(&["start_elbow", "elbow"])) else {
        bail!(
            "{}: needs columns start_shoulder,start_elbow (or shoulder,elbow) in degrees; found {:?}",
            path.display(),
            headers.iter().collect::<Vec<_>>()
        );
    };
    let mut out = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: line {}", path.display(), i + 2))?;
        let get = |k: usize| -> Result<f64> {
            let s = rec.get(k).unwrap_or("");
            s.parse::<f64>().map_err(|_| anyhow!("{}: line {}: '{s}' is not a number", path.display(), i + 2))
        };
        out.push((get(si)?.to_radians(), get(ei)?.to_radians()));
    }
    if out.is_empty() {
        bail!("{}: no postures", path.display());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_cell_centres_shoulder_major() {
        let r = Ranges { shoulder: (0.0, 8.0), elbow: (10.0, 14.0) };
        let g = r.grid(2);
        assert_eq!(g, vec![(2.0, 11.0), (2.0, 13.0), (6.0, 11.0), (6.0, 13.0)]);
        assert_eq!(r.grid(8).len(), 64);
        assert_eq!(r.grid(8)[0], (0.5, 10.25));
        assert_eq!(r.centre(), (4.0, 12.0));
    }

    #[test]
    fn grid_vertices_end_to_end_shoulder_major() {
        let r = Ranges { shoulder: (0.0, 7.0), elbow: (10.0, 24.0) };
        let v = r.vertices(8);
        assert_eq!(v.len(), 64);
        assert_eq!(v[0], (0.0, 10.0));
        assert_eq!(v[1], (0.0, 12.0));
        assert_eq!(v[8], (1.0, 10.0));
        assert_eq!(v[63], (7.0, 24.0));
        assert_eq!(r.evaluation(8, crate::protocol::EvalGrid::Vertices), v);
        assert_eq!(r.evaluation(8, crate::protocol::EvalGrid::Centres), r.grid(8));
    }

    #[test]
    fn random_source_resumes_at_its_position() {
        let r = Ranges { shoulder: (0.0, 1.0), elbow: (0.0, 2.0) };
        let mut a = PostureSource::random(7, r);
        a.next_posture();
        let (pos, idx) = a.position();
        let want = a.next_posture();
        let mut b = PostureSource::random(7, r);
        b.seek(&pos, idx).unwrap();
        assert_eq!(b.next_posture(), want);
        let p = want.unwrap();
        assert!((0.0..1.0).contains(&p.0) && (0.0..2.0).contains(&p.1));
    }

    #[test]
    fn list_source_runs_out() {
        let mut l = PostureSource::List { postures: vec![(1.0, 2.0)], next: 0 };
        assert_eq!(l.next_posture(), Some((1.0, 2.0)));
        assert_eq!(l.next_posture(), None);
        assert_eq!(l.position().1, 1);
    }
}
