//! Cup places as the protocol names them (beyond the paper, docs/generalization.md): a
//! region of the table ([`CupRegion`], `--cup-region`), a set of evaluation places
//! ([`PlaceSet`], `--eval-places`), their spellings, and the training trials' draws
//! ([`PlaceSource`]). Plain settings: what runs at the places is [`super::places`].

use std::fmt;

use anyhow::{anyhow, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The ChaCha8 stream of the place draws (the start postures are stream 0 of the same seed).
pub const PLACE_STREAM: u64 = 1;
/// How far from the shoulder a place may lie in x and in y, m: the table (the arm reaches
/// about 0.36 m; whether it reaches the handle is the world check's to say).
pub const TABLE_M: f64 = 1.0;
/// Places in an evaluation set at most.
pub const MAX_EVAL_PLACES: usize = 400;
/// Two places closer than this are the same place, m (an evaluation place on a listed
/// training place is a trained place).
pub const SAME_PLACE_M: f64 = 1e-6;
/// The file of the evaluation over places, and its trials.
pub const PLACES_FILE: &str = "places.json";
pub const PLACES_CSV: &str = "places.csv";
/// The training trials' places (a run with a region): `trial,cup_x,cup_y`.
pub const TRIAL_PLACES_CSV: &str = "trial_places.csv";
pub const TRIAL_PLACES_HEADER: &str = "trial,cup_x,cup_y\n";
/// The format of places.json this version writes and reads.
pub const PLACES_FORMAT: u32 = 1;
/// The plant parameters a place sets.
pub const PLACE_VARS: [&str; 2] = ["cup_x", "cup_y"];
/// The sweep grid axis of the cup region (`--grid "cup_region=none|disc:0,0.3,0.05"`, values
/// separated by `|`, since a region's spelling has commas; `none`: the system's one place).
pub const AXIS: &str = "cup_region";

/// A place on the table: the cup's axis (x, y), m.
pub type Place = (f64, f64);

/// Where the cup stands in training trials: every trial's place is drawn from it.
#[derive(Debug, Clone, PartialEq)]
pub enum CupRegion {
    /// Uniform over the disc of radius `r` about (`x`, `y`) (uniform in area).
    Disc { x: f64, y: f64, r: f64 },
    /// Uniform over the rectangle [`x0`, `x1`] x [`y0`, `y1`].
    Rect { x0: f64, y0: f64, x1: f64, y1: f64 },
    /// One of these places, each with the same probability.
    Places(Vec<Place>),
}

/// Where the evaluation over places puts the cup.
#[derive(Debug, Clone, PartialEq)]
pub enum PlaceSet {
    /// `nx` x `ny` places from (`x0`, `y0`) to (`x1`, `y1`), ends included, x fastest.
    Grid { x0: f64, y0: f64, x1: f64, y1: f64, nx: usize, ny: usize },
    /// These places, in order.
    Places(Vec<Place>),
}

/// The numbers of `text` after `prefix:` (comma-separated), or why not.
fn numbers(what: &str, text: &str, body: &str) -> Result<Vec<f64>, String> {
    body.split(',')
        .map(|t| {
            let t = t.trim();
            match t.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(format!("{what} {text}: '{t}' is not a finite number")),
            }
        })
        .collect()
}

fn on_table(what: &str, text: &str, p: Place) -> Result<Place, String> {
    if p.0.abs() > TABLE_M || p.1.abs() > TABLE_M {
        return Err(format!(
            "{what} {text}: the place ({}, {}) m is off the table (|x| and |y| at most {TABLE_M} m from the shoulder)",
            p.0, p.1
        ));
    }
    Ok(p)
}

/// `X,Y;X,Y;...`
fn place_list(what: &str, text: &str, body: &str) -> Result<Vec<Place>, String> {
    let mut v = Vec::new();
    for item in body.split(';').map(str::trim).filter(|s| !s.is_empty()) {
        let n = numbers(what, text, item)?;
        if n.len() != 2 {
            return Err(format!("{what} {text}: '{item}' is not a place X,Y (metres)"));
        }
        v.push(on_table(what, text, (n[0], n[1]))?);
    }
    if v.is_empty() {
        return Err(format!("{what} {text}: no places"));
    }
    Ok(v)
}

fn fmt_places(f: &mut fmt::Formatter<'_>, v: &[Place]) -> fmt::Result {
    f.write_str("places:")?;
    for (k, p) in v.iter().enumerate() {
        write!(f, "{}{},{}", if k > 0 { ";" } else { "" }, p.0, p.1)?;
    }
    Ok(())
}

impl CupRegion {
    /// The spellings `reach train --cup-region` takes, for messages.
    pub const SPELLINGS: &'static str = "disc:X,Y,R | rect:X0,Y0,X1,Y1 | places:X,Y;X,Y;... (metres)";

    /// Parse `disc:X,Y,R`, `rect:X0,Y0,X1,Y1` or `places:X,Y;X,Y;...` (metres); the error
    /// names the argument and what is wrong with it.
    pub fn parse(text: &str) -> Result<CupRegion, String> {
        let what = "--cup-region";
        let bad = |why: &str| format!("{what} {text}: {why} (expected {})", Self::SPELLINGS);
        let (kind, body) = text.trim().split_once(':').ok_or_else(|| bad("no kind before ':'"))?;
        let r = match kind.trim() {
            "disc" => {
                let n = numbers(what, text, body)?;
                if n.len() != 3 {
                    return Err(bad("a disc is X,Y,R"));
                }
                if n[2] <= 0.0 {
                    return Err(format!("{what} {text}: the radius must be positive"));
                }
                on_table(what, text, (n[0] - n[2], n[1] - n[2]))?;
                on_table(what, text, (n[0] + n[2], n[1] + n[2]))?;
                CupRegion::Disc { x: n[0], y: n[1], r: n[2] }
            }
            "rect" => {
                let n = numbers(what, text, body)?;
                if n.len() != 4 {
                    return Err(bad("a rectangle is X0,Y0,X1,Y1"));
                }
                if n[0] >= n[2] || n[1] >= n[3] {
                    return Err(format!("{what} {text}: a rectangle needs X0 < X1 and Y0 < Y1"));
                }
                on_table(what, text, (n[0], n[1]))?;
                on_table(what, text, (n[2], n[3]))?;
                CupRegion::Rect { x0: n[0], y0: n[1], x1: n[2], y1: n[3] }
            }
            "places" => CupRegion::Places(place_list(what, text, body)?),
            k => return Err(bad(&format!("unknown kind '{k}'"))),
        };
        Ok(r)
    }

    /// A grid axis's value: `none` (the system's one place) or a region.
    pub fn parse_axis(text: &str) -> Result<Option<CupRegion>, String> {
        if text.trim() == "none" {
            Ok(None)
        } else {
            CupRegion::parse(text).map(Some)
        }
    }

    /// A draw from the region with two uniform numbers in [0, 1).
    fn place_at(&self, u: f64, v: f64) -> Place {
        match self {
            CupRegion::Disc { x, y, r } => {
                let (rho, a) = (r * u.sqrt(), std::f64::consts::TAU * v);
                (x + rho * a.cos(), y + rho * a.sin())
            }
            CupRegion::Rect { x0, y0, x1, y1 } => (x0 + u * (x1 - x0), y0 + v * (y1 - y0)),
            CupRegion::Places(p) => p[((u * p.len() as f64) as usize).min(p.len() - 1)],
        }
    }

    /// How far the place lies from the region, m: 0 inside a disc or a rectangle, else the
    /// distance to its edge; for a list, to the nearest listed place.
    pub fn distance(&self, p: Place) -> f64 {
        match self {
            CupRegion::Disc { x, y, r } => ((p.0 - x).hypot(p.1 - y) - r).max(0.0),
            CupRegion::Rect { x0, y0, x1, y1 } => {
                let dx = (x0 - p.0).max(p.0 - x1).max(0.0);
                let dy = (y0 - p.1).max(p.1 - y1).max(0.0);
                dx.hypot(dy)
            }
            CupRegion::Places(v) => v.iter().map(|q| (q.0 - p.0).hypot(q.1 - p.1)).fold(f64::INFINITY, f64::min),
        }
    }

    /// The place lies between the region's places: inside its bounding box (with 1 um to
    /// spare; for a list, a held-out place there lies between listed ones).
    pub fn between(&self, p: Place) -> bool {
        let (x0, y0, x1, y1) = self.bounds();
        p.0 >= x0 - SAME_PLACE_M && p.0 <= x1 + SAME_PLACE_M && p.1 >= y0 - SAME_PLACE_M && p.1 <= y1 + SAME_PLACE_M
    }

    /// The place lies in the region (a listed place, for a list).
    pub fn contains(&self, p: Place) -> bool {
        const EPS: f64 = 1e-9;
        match self {
            CupRegion::Disc { x, y, r } => (p.0 - x).hypot(p.1 - y) <= r + EPS,
            CupRegion::Rect { x0, y0, x1, y1 } => {
                p.0 >= x0 - EPS && p.0 <= x1 + EPS && p.1 >= y0 - EPS && p.1 <= y1 + EPS
            }
            CupRegion::Places(v) => v.iter().any(|q| same_place(*q, p)),
        }
    }

    /// The places the world check tries before training: a disc's centre and 8 points on its
    /// edge, a rectangle's centre, corners and edge midpoints, every listed place.
    pub fn probes(&self) -> Vec<Place> {
        match self {
            CupRegion::Disc { x, y, r } => std::iter::once((*x, *y))
                .chain((0..8).map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / 8.0;
                    (nm(x + r * a.cos()), nm(y + r * a.sin()))
                }))
                .collect(),
            CupRegion::Rect { x0, y0, x1, y1 } => {
                let xs = [*x0, nm(0.5 * (x0 + x1)), *x1];
                let ys = [*y0, nm(0.5 * (y0 + y1)), *y1];
                ys.iter().flat_map(|&y| xs.iter().map(move |&x| (x, y))).collect()
            }
            CupRegion::Places(v) => v.clone(),
        }
    }

    /// The region's bounding box (x0, y0, x1, y1).
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        match self {
            CupRegion::Disc { x, y, r } => (x - r, y - r, x + r, y + r),
            CupRegion::Rect { x0, y0, x1, y1 } => (*x0, *y0, *x1, *y1),
            CupRegion::Places(v) => v.iter().fold((f64::MAX, f64::MAX, f64::MIN, f64::MIN), |b, p| {
                (b.0.min(p.0), b.1.min(p.1), b.2.max(p.0), b.3.max(p.1))
            }),
        }
    }

    /// The default evaluation over places: a 5 x 5 grid over the region's bounding box widened
    /// by half its width and height on each side (a side shorter than 1 cm counts as 4 cm), so
    /// that it holds places inside the region, between its places and just outside it; for a
    /// list, its places off that grid are added.
    pub fn default_eval(&self) -> PlaceSet {
        let (x0, y0, x1, y1) = self.bounds();
        let widen = |a: f64, b: f64| {
            let (c, w) = (0.5 * (a + b), if b - a < 0.01 { 0.04 } else { b - a });
            (c - w, c + w)
        };
        let ((gx0, gx1), (gy0, gy1)) = (widen(x0, x1), widen(y0, y1));
        let grid = PlaceSet::Grid { x0: nm(gx0), y0: nm(gy0), x1: nm(gx1), y1: nm(gy1), nx: 5, ny: 5 };
        match self {
            CupRegion::Places(v) => {
                let mut all = grid.places();
                for p in v {
                    if !all.iter().any(|q| same_place(*q, *p)) {
                        all.push(*p);
                    }
                }
                if all.len() == 25 {
                    grid
                } else {
                    PlaceSet::Places(all)
                }
            }
            _ => grid,
        }
    }
}

impl fmt::Display for CupRegion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CupRegion::Disc { x, y, r } => write!(f, "disc:{x},{y},{r}"),
            CupRegion::Rect { x0, y0, x1, y1 } => write!(f, "rect:{x0},{y0},{x1},{y1}"),
            CupRegion::Places(v) => fmt_places(f, v),
        }
    }
}

/// A coordinate computed from others (a grid place, a region's probe) rounded to the
/// nanometre, so that it prints as the decimal it stands for (0.26, not 0.25999999999999995).
fn nm(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// Two places are the same (within [`SAME_PLACE_M`]).
pub fn same_place(a: Place, b: Place) -> bool {
    (a.0 - b.0).abs() <= SAME_PLACE_M && (a.1 - b.1).abs() <= SAME_PLACE_M
}

impl PlaceSet {
    /// The spellings `--eval-places` takes, for messages.
    pub const SPELLINGS: &'static str = "grid:X0,Y0,X1,Y1,NX,NY | places:X,Y;X,Y;... (metres)";

    /// Parse `grid:X0,Y0,X1,Y1,NX,NY` or `places:X,Y;X,Y;...` (metres).
    pub fn parse(text: &str) -> Result<PlaceSet, String> {
        let what = "--eval-places";
        let bad = |why: &str| format!("{what} {text}: {why} (expected {})", Self::SPELLINGS);
        let (kind, body) = text.trim().split_once(':').ok_or_else(|| bad("no kind before ':'"))?;
        let s = match kind.trim() {
            "grid" => {
                let n = numbers(what, text, body)?;
                if n.len() != 6 {
                    return Err(bad("a grid is X0,Y0,X1,Y1,NX,NY"));
                }
                let count = |x: f64| (x >= 1.0 && x.fract() == 0.0).then_some(x as usize);
                let (Some(nx), Some(ny)) = (count(n[4]), count(n[5])) else {
                    return Err(format!("{what} {text}: NX and NY must be whole numbers of at least 1"));
                };
                if nx * ny > MAX_EVAL_PLACES {
                    return Err(format!("{what} {text}: {} places (at most {MAX_EVAL_PLACES})", nx * ny));
                }
                if (nx > 1 && n[0] >= n[2]) || (ny > 1 && n[1] >= n[3]) {
                    return Err(format!("{what} {text}: a grid needs X0 < X1 and Y0 < Y1"));
                }
                on_table(what, text, (n[0], n[1]))?;
                on_table(what, text, (n[2], n[3]))?;
                PlaceSet::Grid { x0: n[0], y0: n[1], x1: n[2], y1: n[3], nx, ny }
            }
            "places" => {
                let v = place_list(what, text, body)?;
                if v.len() > MAX_EVAL_PLACES {
                    return Err(format!("{what} {text}: {} places (at most {MAX_EVAL_PLACES})", v.len()));
                }
                PlaceSet::Places(v)
            }
            k => return Err(bad(&format!("unknown kind '{k}'"))),
        };
        Ok(s)
    }

    /// The places, in order (a grid row by row from `y0`, x fastest).
    pub fn places(&self) -> Vec<Place> {
        match self {
            PlaceSet::Grid { x0, y0, x1, y1, nx, ny } => {
                let at = |a: f64, b: f64, k: usize, n: usize| {
                    if n > 1 {
                        nm(a + (b - a) * k as f64 / (n - 1) as f64)
                    } else {
                        a
                    }
                };
                (0..*ny).flat_map(|j| (0..*nx).map(move |i| (at(*x0, *x1, i, *nx), at(*y0, *y1, j, *ny)))).collect()
            }
            PlaceSet::Places(v) => v.clone(),
        }
    }
}

impl fmt::Display for PlaceSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlaceSet::Grid { x0, y0, x1, y1, nx, ny } => write!(f, "grid:{x0},{y0},{x1},{y1},{nx},{ny}"),
            PlaceSet::Places(v) => fmt_places(f, v),
        }
    }
}

macro_rules! spelled_serde {
    ($t:ty) => {
        impl Serialize for $t {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }
        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = String::deserialize(d)?;
                <$t>::parse(&s).map_err(serde::de::Error::custom)
            }
        }
    };
}
spelled_serde!(CupRegion);
spelled_serde!(PlaceSet);

/// The places of training trials: draws from a region with a ChaCha8 stream of the run's
/// seed (two draws per place).
#[derive(Debug, Clone)]
pub struct PlaceSource {
    rng: ChaCha8Rng,
    region: CupRegion,
}

impl PlaceSource {
    /// Places from `region`, stream [`PLACE_STREAM`] of `seed`.
    pub fn new(seed: u64, region: CupRegion) -> PlaceSource {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(PLACE_STREAM);
        PlaceSource { rng, region }
    }

    /// The next training trial's place.
    pub fn next_place(&mut self) -> Place {
        let u: f64 = self.rng.random();
        let v: f64 = self.rng.random();
        self.region.place_at(u, v)
    }

    /// The stream's word position (decimal u128), as a checkpoint records it.
    pub fn position(&self) -> String {
        self.rng.get_word_pos().to_string()
    }

    /// Continue from a recorded [`Self::position`].
    pub fn seek(&mut self, word_pos: &str) -> Result<()> {
        let pos: u128 = word_pos.parse().map_err(|_| anyhow!("bad place RNG position '{word_pos}'"))?;
        self.rng.set_word_pos(pos);
        Ok(())
    }
}
