//! Cup places, beyond the paper ([docs/generalization.md](../../../../docs/generalization.md)):
//! where the cup stands in each training trial, and the evaluation over places.
//!
//! - [`CupRegion`] (`reach train --cup-region`): a disc, a rectangle or a list of places on the
//!   table (the cup's axis, m, world frame; the handle stays on the cup's wall at the system's
//!   `handle_angle`). A training run with a region draws the place of every training trial from
//!   it ([`PlaceSource`], a ChaCha8 stream of its own: stream [`PLACE_STREAM`] of the run's
//!   seed, so the start postures' stream 0 is untouched) and sets it on the plant at the
//!   trial's reset (`cup_x`, `cup_y`, contract parameters), with the start posture. The
//!   evaluations of the paper (before, after the third contact, trained) stay at the system's
//!   place. Without a region nothing changes: the paper's one place, byte-identical files.
//! - [`check_region`]: the region's probe places through the world check
//!   ([`crate::world::measure`]): a place with no valid start, or where the hand cannot reach
//!   the handle, is refused before anything runs.
//! - [`PlaceSet`] (`--eval-places`, default [`CupRegion::default_eval`]) and
//!   [`evaluate_run`]: the 64-start evaluation at each place of the set, learning off, with
//!   the learner before training and after it, and each place's world check: `places.json`
//!   ([`PlacesFile`]) and `places.csv` in the run folder.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};

use super::evaluation::EvalRun;
pub use super::region::*;
use super::rig::Rig;
use super::{contract, DT, GRID};
use crate::runfolder::{read_json, write_json, LearnerMoment};

/// The system's own cup place (`None`: the plant has no `cup_x`/`cup_y`): where the paper's
/// evaluations put the cup in a run with a region.
pub fn home(rig: &mut Rig) -> Result<Option<Place>> {
    if !contract::has_all(rig.plant(), &PLACE_VARS) {
        return Ok(None);
    }
    let saved = rig.place.take();
    let p = (|| -> Result<Place> {
        rig.start_plant(rig.ranges.centre().0, rig.ranges.centre().1)?;
        Ok((rig.plant_real("cup_x")?, rig.plant_real("cup_y")?))
    })();
    rig.place = saved;
    p.map(Some)
}

/// The world check with the cup at `p` (the rig's place restored after).
pub fn world_at(rig: &mut Rig, p: Place) -> Result<crate::world::WorldFile> {
    let saved = rig.place.replace(p);
    let w = crate::world::measure(rig, crate::world::RESOLUTION_DEG);
    rig.place = saved;
    w
}

/// Refuse a region the plant cannot train on: a plant without `cup_x`/`cup_y`, or a probe
/// place ([`CupRegion::probes`]) where the world check finds no valid start or no posture
/// with the hand on the handle off the cup. The error names every such place.
pub fn check_region(rig: &mut Rig, region: &CupRegion) -> Result<()> {
    if !contract::has_all(rig.plant(), &PLACE_VARS) {
        bail!(
            "--cup-region {region}: the plant {} has no cup_x / cup_y parameters (the contract's, docs/design.md 2.1) to put the cup there",
            rig.plant().file
        );
    }
    let mut bad = Vec::new();
    for p in region.probes() {
        let w = world_at(rig, p).with_context(|| format!("--cup-region {region}: the cup at ({}, {}) m", p.0, p.1))?;
        bad.extend(place_fault(p, w.valid_starts, w.handle_cells));
    }
    if !bad.is_empty() {
        bail!(
            "--cup-region {region}: {} (the world check, `reach world --set plant.cup_x=X --set plant.cup_y=Y`)",
            bad.join("; ")
        );
    }
    Ok(())
}

/// Why a place cannot be trained at, from its world check: no valid evaluation start, or no
/// posture with the hand on the handle off the cup; `None` if it can.
pub fn place_fault(p: Place, valid_starts: u32, handle_cells: usize) -> Option<String> {
    if valid_starts == 0 {
        Some(format!("at ({}, {}) m no evaluation start is valid (each touches the cup or the handle)", p.0, p.1))
    } else if handle_cells == 0 {
        Some(format!("at ({}, {}) m the hand cannot reach the handle (no posture touches it off the cup)", p.0, p.1))
    } else {
        None
    }
}

/// The world check's counts at a place.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlaceWorld {
    /// Valid evaluation starts (of 64).
    pub valid_starts: u32,
    /// Valid starts with no cup-free path to the handle.
    pub forced_starts: u32,
    /// Valid starts with no cup-free straight line to the handle.
    pub need_curve_starts: u32,
    /// Postures (1 deg grid) with the hand on the handle and the arm off the cup.
    pub handle_cells: u32,
}

/// One evaluation (64 starts) at one place.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlaceCondition {
    /// Mean time to reach over the valid starts, s (a timeout counts 6 s); `None`: no valid start.
    pub mean_time_s: Option<f64>,
    pub valid_postures: u32,
    pub reached: u32,
    /// Valid trials that touched the cup before the handle (or timed out after touching it).
    pub cup_hits: u32,
}

/// One place of the evaluation over places.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaceResult {
    pub x: f64,
    pub y: f64,
    /// The place lies in the training region (a listed place; the system's place for a run
    /// without a region); else held out.
    pub trained: bool,
    /// The distance to the nearest place trained on, m ([`CupRegion::distance`]; to the
    /// system's place without a region).
    pub distance_m: f64,
    pub world: PlaceWorld,
    /// `before` (the learner before training) and `trained`.
    pub before: PlaceCondition,
    pub after: PlaceCondition,
}

/// The mean over places of their mean times, for trained or held-out places.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlaceGroup {
    /// Places in the group (with a valid start).
    pub places: u32,
    /// The mean over those places of each one's mean time to reach, s (`None`: no place).
    pub before_s: Option<f64>,
    pub after_s: Option<f64>,
    /// After training: reached and cup-hit trials over the group's valid starts.
    pub after_reached: u32,
    pub after_cup_hits: u32,
    pub valid_postures: u32,
}

/// places.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlacesFile {
    pub format: u32,
    /// The training region (`None`: the system's one place).
    pub region: Option<CupRegion>,
    pub eval_places: PlaceSet,
    /// The system's cup place.
    pub home: Place,
    /// The abilities of the two evaluations (the paper's before and trained).
    pub ability_before: f64,
    pub ability_after: f64,
    pub places: Vec<PlaceResult>,
    pub trained_places: PlaceGroup,
    pub held_out_places: PlaceGroup,
}

impl PlacesFile {
    /// Read `DIR/places.json` (refusing a newer format).
    pub fn read(dir: &Path) -> Result<PlacesFile> {
        let p = dir.join(PLACES_FILE);
        let f: PlacesFile = read_json(&p)?;
        if f.format > PLACES_FORMAT {
            bail!("{}: format {} is newer than this reach reads ({PLACES_FORMAT})", p.display(), f.format);
        }
        Ok(f)
    }
}

fn condition(runs: &[EvalRun]) -> PlaceCondition {
    let valid: Vec<_> = runs.iter().filter_map(|r| r.out).collect();
    let n = valid.len() as u32;
    PlaceCondition {
        mean_time_s: (n > 0).then(|| valid.iter().map(|o| o.cycles as f64 * DT).sum::<f64>() / n as f64),
        valid_postures: n,
        reached: valid.iter().filter(|o| o.reached).count() as u32,
        cup_hits: valid.iter().filter(|o| o.cup_hit).count() as u32,
    }
}

fn group(places: &[PlaceResult], trained: bool) -> PlaceGroup {
    let g: Vec<&PlaceResult> = places.iter().filter(|p| p.trained == trained && p.after.valid_postures > 0).collect();
    let mean = |f: &dyn Fn(&PlaceResult) -> Option<f64>| {
        let v: Vec<f64> = g.iter().filter_map(|p| f(p)).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    PlaceGroup {
        places: g.len() as u32,
        before_s: mean(&|p| p.before.mean_time_s),
        after_s: mean(&|p| p.after.mean_time_s),
        after_reached: g.iter().map(|p| p.after.reached).sum(),
        after_cup_hits: g.iter().map(|p| p.after.cup_hits).sum(),
        valid_postures: g.iter().map(|p| p.after.valid_postures).sum(),
    }
}

/// The evaluation places of a run (`None`: the run has none: no region, no `eval_places`).
pub fn eval_set(cfg: &super::RunConfig) -> Option<PlaceSet> {
    cfg.eval_places.clone().or_else(|| cfg.cup_region.as_ref().map(CupRegion::default_eval))
}

/// The evaluation over places of a finished training run in `dir`: at each place of the
/// run's [`eval_set`], its world check and the 64-start evaluation (learning off) with the
/// learner before training (`learner_before.bin`, ability `ability_before`) and with the
/// rig's learner as it is now (the trained one, ability `ability_after`); writes places.json
/// and places.csv. The rig's learner and place are restored after.
pub fn evaluate_run(rig: &mut Rig, cfg: &super::RunConfig, dir: &Path, abilities: (f64, f64)) -> Result<PlacesFile> {
    let set = eval_set(cfg).ok_or_else(|| anyhow!("the run has no evaluation places"))?;
    let home = home(rig)?.ok_or_else(|| {
        anyhow!("the plant {} has no cup_x / cup_y parameters: no evaluation over places", rig.plant().file)
    })?;
    let places = set.places();
    let trained_state = rig.learner_state()?;
    let trained_steps = rig.learner_steps;
    let before_bin = dir.join("learner_before.bin");
    let before_state = std::fs::read(&before_bin)
        .with_context(|| format!("cannot read {} (the learner before training)", before_bin.display()))?;
    let before_steps = LearnerMoment::read(&before_bin)?.learner_steps;
    let saved_place = rig.place;
    let starts = rig.ranges.evaluation(GRID, rig.eval_grid);
    let csv_path = dir.join(PLACES_CSV);
    let mut csv =
        BufWriter::new(File::create(&csv_path).with_context(|| format!("cannot write {}", csv_path.display()))?);
    csv.write_all(b"condition,cup_x,cup_y,trial,start_shoulder,start_elbow,valid,cycles,reached,cup_hit\n")?;
    let mut results = Vec::with_capacity(places.len());
    let result = (|| -> Result<()> {
        for &p in &places {
            let w = world_at(rig, p)?;
            rig.place = Some(p);
            rig.load_learner(&before_state, before_steps)?;
            let before = rig.evaluate_postures(&starts, abilities.0, cfg.timeout_cycles, false)?;
            rig.load_learner(&trained_state, trained_steps)?;
            let after = rig.evaluate_postures(&starts, abilities.1, cfg.timeout_cycles, false)?;
            for (name, runs) in [("before", &before), ("trained", &after)] {
                for (k, r) in runs.iter().enumerate() {
                    let t = r.eval_trial();
                    writeln!(
                        csv,
                        "{name},{},{},{},{},{},{},{},{},{}",
                        p.0,
                        p.1,
                        k + 1,
                        t.start_shoulder,
                        t.start_elbow,
                        t.valid as u8,
                        t.cycles,
                        t.reached as u8,
                        t.cup_hit as u8
                    )?;
                }
            }
            let (trained, distance_m) = match &cfg.cup_region {
                Some(r) => (r.contains(p), r.distance(p)),
                None => (same_place(p, home), (p.0 - home.0).hypot(p.1 - home.1)),
            };
            results.push(PlaceResult {
                x: p.0,
                y: p.1,
                trained,
                distance_m,
                world: PlaceWorld {
                    valid_starts: w.valid_starts,
                    forced_starts: w.forced_starts,
                    need_curve_starts: w.need_curve_starts,
                    handle_cells: w.handle_cells as u32,
                },
                before: condition(&before),
                after: condition(&after),
            });
        }
        Ok(())
    })();
    rig.place = saved_place;
    rig.load_learner(&trained_state, trained_steps)?;
    result?;
    csv.flush()?;
    let file = PlacesFile {
        format: PLACES_FORMAT,
        region: cfg.cup_region.clone(),
        eval_places: set,
        home,
        ability_before: abilities.0,
        ability_after: abilities.1,
        trained_places: group(&results, true),
        held_out_places: group(&results, false),
        places: results,
    };
    write_json(&dir.join(PLACES_FILE), &file)?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    #[test]
    fn regions_parse_and_spell_back() {
        for s in ["disc:0,0.3,0.05", "rect:-0.04,0.3,0.04,0.38", "places:-0.04,0.3;0.04,0.38", "places:0,0.3"] {
            let r = CupRegion::parse(s).unwrap();
            assert_eq!(r.to_string(), s);
            assert_eq!(CupRegion::parse(&r.to_string()).unwrap(), r);
            let j = serde_json::to_string(&r).unwrap();
            assert_eq!(serde_json::from_str::<CupRegion>(&j).unwrap(), r);
        }
        assert_eq!(
            CupRegion::parse(" places: 0.1, 0.2 ; -0.1,0.3 ;").unwrap(),
            CupRegion::Places(vec![(0.1, 0.2), (-0.1, 0.3)])
        );
        assert_eq!(CupRegion::parse_axis("none").unwrap(), None);
        for s in ["grid:-0.08,0.26,0.08,0.42,5,5", "places:0,0.3;0.01,0.3"] {
            assert_eq!(PlaceSet::parse(s).unwrap().to_string(), s);
        }
    }

    /// Malformed regions are refused with the argument and the reason.
    #[test]
    fn bad_regions_are_refused_naming_the_fault() {
        for (s, why) in [
            ("disc0,0.3,0.05", "no kind"),
            ("circle:0,0.3,0.05", "unknown kind 'circle'"),
            ("disc:0,0.3", "a disc is X,Y,R"),
            ("disc:0,0.3,-0.1", "radius must be positive"),
            ("disc:0,x,0.1", "'x' is not a finite number"),
            ("disc:0,NaN,0.1", "'NaN' is not a finite number"),
            ("rect:0.1,0.3,0,0.4", "X0 < X1"),
            ("places:", "no places"),
            ("places:0.1", "not a place X,Y"),
            ("places:0,0.3;5,0.3", "(5, 0.3) m is off the table"),
            ("disc:0,0.9,0.2", "off the table"),
        ] {
            let e = CupRegion::parse(s).unwrap_err();
            assert!(e.contains(s) && e.contains(why), "{s}: {e}");
            assert!(e.starts_with("--cup-region"), "{e}");
        }
        for (s, why) in [
            ("grid:0,0.3,0.1,0.4,5", "X0,Y0,X1,Y1,NX,NY"),
            ("grid:0,0.3,0.1,0.4,2.5,2", "whole numbers"),
            ("grid:0,0.3,0.1,0.4,0,2", "whole numbers"),
            ("grid:0,0.3,0.1,0.4,30,30", "900 places"),
            ("grid:0.1,0.3,0,0.4,2,2", "X0 < X1"),
        ] {
            let e = PlaceSet::parse(s).unwrap_err();
            assert!(e.contains(s) && e.contains(why), "{s}: {e}");
        }
    }

    #[test]
    fn draws_cover_the_region_and_only_it() {
        let disc = CupRegion::Disc { x: 0.0, y: 0.3, r: 0.05 };
        let mut src = PlaceSource::new(3, disc.clone());
        let draws: Vec<Place> = (0..4000).map(|_| src.next_place()).collect();
        assert!(draws.iter().all(|&p| disc.contains(p)));
        // uniform in area: a quarter of the draws within half the radius, about
        let inner = draws.iter().filter(|p| (p.0).hypot(p.1 - 0.3) < 0.025).count() as f64 / 4000.0;
        assert!((inner - 0.25).abs() < 0.03, "{inner}");
        let east = draws.iter().filter(|p| p.0 > 0.0).count() as f64 / 4000.0;
        assert!((east - 0.5).abs() < 0.03, "{east}");
        let rect = CupRegion::Rect { x0: -0.02, y0: 0.3, x1: 0.04, y1: 0.32 };
        let mut src = PlaceSource::new(3, rect.clone());
        assert!((0..1000).map(|_| src.next_place()).all(|p| rect.contains(p)));
        let list = CupRegion::Places(vec![(0.0, 0.3), (0.04, 0.34), (-0.04, 0.34)]);
        let mut src = PlaceSource::new(3, list.clone());
        let mut counts = [0usize; 3];
        for _ in 0..3000 {
            let p = src.next_place();
            let CupRegion::Places(v) = &list else { unreachable!() };
            counts[v.iter().position(|q| *q == p).expect("a listed place")] += 1;
        }
        assert!(counts.iter().all(|&c| (900..1100).contains(&c)), "{counts:?}");
    }

    /// The place stream is stream 1 of the seed: not the postures' stream 0, the same for
    /// the same seed, resumable at its position.
    #[test]
    fn the_place_stream_is_its_own_and_resumes() {
        let region = CupRegion::Rect { x0: 0.0, y0: 0.0, x1: 1.0, y1: 1.0 };
        let mut a = PlaceSource::new(7, region.clone());
        let mut postures = ChaCha8Rng::seed_from_u64(7);
        let first = a.next_place();
        let (u, v): (f64, f64) = (postures.random(), postures.random());
        assert_ne!(first, (u, v), "not the postures' stream");
        let pos = a.position();
        let want = a.next_place();
        let mut b = PlaceSource::new(7, region.clone());
        b.seek(&pos).unwrap();
        assert_eq!(b.next_place(), want);
        assert_eq!(PlaceSource::new(7, region).next_place(), first);
        assert!(a.seek("x").is_err());
    }

    #[test]
    fn default_evaluation_places_hold_the_region_its_gaps_and_its_outside() {
        // four places on a square: the 5 x 5 grid at their spacing's half
        let square = CupRegion::Places(vec![(-0.04, 0.3), (0.04, 0.3), (-0.04, 0.38), (0.04, 0.38)]);
        let set = square.default_eval();
        assert_eq!(set, PlaceSet::Grid { x0: -0.08, y0: 0.26, x1: 0.08, y1: 0.42, nx: 5, ny: 5 });
        let places = set.places();
        assert_eq!(places.len(), 25);
        assert_eq!((places[0], places[4], places[24]), ((-0.08, 0.26), (0.08, 0.26), (0.08, 0.42)));
        assert_eq!(places.iter().filter(|p| square.contains(**p)).count(), 4, "each listed place once");
        assert!(places.iter().any(|p| same_place(*p, (0.0, 0.34))), "the centre between them");
        // a disc of radius 5 cm: spacing 5 cm, its centre and the edge's 4 points inside
        let disc = CupRegion::Disc { x: 0.0, y: 0.3, r: 0.05 };
        let p = disc.default_eval().places();
        assert_eq!(p.iter().filter(|q| disc.contains(**q)).count(), 5);
        // one place: a 4 cm box, the place at its centre
        let one = CupRegion::Places(vec![(0.0, 0.3)]);
        let p = one.default_eval().places();
        assert_eq!(p.len(), 25);
        assert!(same_place(p[12], (0.0, 0.3)));
        // listed places off the grid are added
        let odd = CupRegion::Places(vec![(0.0, 0.3), (0.01, 0.3), (0.1, 0.3)]);
        let p = odd.default_eval().places();
        assert_eq!(p.len(), 26, "(0.01, 0.3) is off the 5 x 5 grid");
        assert!(p.iter().filter(|q| odd.contains(**q)).count() == 3);
    }

    #[test]
    fn a_place_without_a_valid_start_or_a_handle_posture_is_a_fault() {
        assert_eq!(place_fault((0.0, 0.3), 57, 384), None);
        let e = place_fault((0.1, 0.2), 0, 384).unwrap();
        assert!(e.contains("(0.1, 0.2)") && e.contains("no evaluation start is valid"), "{e}");
        let e = place_fault((0.0, 0.6), 64, 0).unwrap();
        assert!(e.contains("(0, 0.6)") && e.contains("cannot reach the handle"), "{e}");
    }

    #[test]
    fn distances_to_the_region() {
        let d = CupRegion::Disc { x: 0.0, y: 0.3, r: 0.05 };
        assert_eq!(d.distance((0.01, 0.3)), 0.0);
        assert!((d.distance((0.0, 0.4)) - 0.05).abs() < 1e-12);
        let r = CupRegion::Rect { x0: 0.0, y0: 0.3, x1: 0.1, y1: 0.4 };
        assert_eq!(r.distance((0.05, 0.35)), 0.0);
        assert!((r.distance((0.13, 0.44)) - 0.05).abs() < 1e-12);
        let l = CupRegion::Places(vec![(0.0, 0.3), (0.06, 0.3)]);
        assert!((l.distance((0.03, 0.34)) - 0.05).abs() < 1e-12);
        assert_eq!(l.distance((0.06, 0.3)), 0.0);
    }

    #[test]
    fn probes_are_the_regions_centre_and_edge() {
        let d = CupRegion::Disc { x: 0.0, y: 0.3, r: 0.1 };
        let p = d.probes();
        assert_eq!(p.len(), 9);
        assert_eq!(p[0], (0.0, 0.3));
        assert!(p[1..].iter().all(|q| ((q.0).hypot(q.1 - 0.3) - 0.1).abs() < 1e-9 && d.contains(*q)));
        let r = CupRegion::Rect { x0: 0.0, y0: 0.2, x1: 0.1, y1: 0.4 };
        assert_eq!(r.probes().len(), 9);
        assert!(r.probes().contains(&(0.05, 0.3)) && r.probes().contains(&(0.1, 0.4)));
    }
}
