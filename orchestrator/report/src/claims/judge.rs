//! A setting judged over its seeds by objective v3 (docs/calibration.md v3.1): each
//! constraint's verdict with what was seen, the numbers met, J, the departures and the
//! contradictions, and the lexicographic key that ranks settings; the screen's judgement
//! of a world without training (v3.2); and the verdict per claim of the paper.

use std::cmp::Ordering;

use super::*;

/// One claim's verdict on a setting.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// `C1`, `C2`, ..., `untrained`, `Fig. 6`, ...
    pub id: &'static str,
    /// What it asks, in a few words.
    pub name: &'static str,
    /// Held (not measured counts as not held).
    pub holds: bool,
    /// What was seen.
    pub seen: String,
}

fn verdict(id: &'static str, name: &'static str, holds: bool, seen: String) -> Verdict {
    Verdict { id, name, holds, seen }
}

/// Per measure, the mean of its finite values over the seeds (NaN: none).
pub fn means(seeds: &[Measures]) -> Measures {
    Measures::from_fn(|name| {
        let v: Vec<f64> = seeds.iter().filter_map(|m| m.get(name)).filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    })
}

/// The seeds for which `f` holds.
fn count(seeds: &[Measures], f: impl Fn(&Measures) -> bool) -> usize {
    seeds.iter().filter(|m| f(m)).count()
}

fn share_ok(k: usize, n: usize) -> bool {
    n > 0 && k as f64 >= SEED_SHARE * n as f64 - 1e-9
}

fn c1(m: &Measures) -> Verdict {
    verdict(
        "C1",
        "the paper's geometry",
        m.c1 == 1.0,
        format!("forced {:.0} (at most {MAX_FORCED:.0}), need a curve {:.0}", m.forced_starts, m.need_curve_starts),
    )
}

fn c4(m: &Measures) -> Verdict {
    let (cells, ratio) = (m.fig7_cells_a01, m.fig7_spread_ratio);
    verdict(
        "C4",
        "Fig. 7: exploration covers the space and shrinks",
        cells >= COVERAGE * CELLS && ratio < MAX_SPREAD_RATIO,
        format!("{cells:.0} of 441 cells at A = 0.1, spread ratio 0.9 / 0.1 {ratio:.2}"),
    )
}

/// One setting judged by objective v3.
#[derive(Debug, Clone, PartialEq)]
pub struct Judged {
    /// Finished seeds.
    pub seeds: usize,
    /// The means over the seeds.
    pub means: Measures,
    /// C1, C2, C2d, C3, C4, C5, in the key's order.
    pub constraints: Vec<Verdict>,
    /// The untrained, after-3 and trained times in range, at least 60 valid starts.
    pub numbers: Vec<Verdict>,
    /// Checked, not ranked: Fig. 6, Fig. 5's clusters, variable EPs.
    pub held_out: Vec<Verdict>,
    /// J of the means.
    pub j: f64,
    pub departures: Vec<String>,
    pub contradictions: Vec<String>,
}

/// Judge a setting from its finished seeds.
pub fn judge(seeds: &[Measures], departures: Vec<String>, contradictions: Vec<String>) -> Judged {
    let n = seeds.len();
    let m = means(seeds);
    let (hits, valid, forced_hits) = (m.trained_cup_hits, m.valid_postures, m.trained_hits_forced);
    let (need, detours) = (m.need_curve_starts, m.learned_detours);
    let fig8 = count(seeds, |s| s.fig8_leads_in_range == 1.0 && s.fig8_south == 1.0);
    let below = count(seeds, |s| s.after_3_below_before == 1.0);
    let constraints = vec![
        c1(&m),
        verdict(
            "C2",
            "few trained cup hits",
            hits <= max_hits(valid) && forced_hits <= MAX_FORCED_HITS,
            format!(
                "{hits:.1} of {valid:.0} hit the cup (at most {:.1}), {forced_hits:.1} at forced starts",
                max_hits(valid)
            ),
        ),
        verdict(
            "C2d",
            "learned detours",
            need >= MIN_NEED_CURVE && detours >= MIN_DETOUR_SHARE * need,
            format!(
                "{detours:.1} of {need:.0} need-curve starts reached without a cup hit (at least {:.0} %{})",
                MIN_DETOUR_SHARE * 100.0,
                if need < MIN_NEED_CURVE {
                    format!("; untestable with fewer than {MIN_NEED_CURVE:.0}")
                } else {
                    String::new()
                }
            ),
        ),
        verdict(
            "C3",
            "Fig. 8: anticipatory EPs, the reach below the cup",
            share_ok(fig8, n),
            format!(
                "{fig8} of {n} seeds (leads {:.3} / {:.3} s)",
                m.inversion_lead_shoulder_s, m.inversion_lead_elbow_s
            ),
        ),
        c4(&m),
        verdict(
            "C5",
            "scaffolding: after 3 contacts below untrained",
            share_ok(below, n),
            format!("{below} of {n} seeds ({:.2} s against {:.2} s)", m.after_3_contacts_s, m.before_s),
        ),
    ];
    let range = |id, name, x: f64, r: (f64, f64)| {
        verdict(id, name, within(x, r), format!("{x:.2} s (target {}-{} s)", r.0, r.1))
    };
    let numbers = vec![
        range("untrained", "untrained time", m.before_s, TARGET_BEFORE_S),
        range("after 3", "time after 3 contacts", m.after_3_contacts_s, TARGET_AFTER_3_S),
        range("trained", "trained time", m.trained_s, TARGET_TRAINED_S),
        verdict("valid", "at least 60 valid starts", valid >= PREFERRED_VALID, format!("{valid:.0} of 64")),
    ];
    let (tips, told) = (m.trained_fingertip_touches, m.trained_touches_reported);
    let mut clusters: Vec<f64> = seeds.iter().map(|s| s.ep_clusters).filter(|x| x.is_finite()).collect();
    clusters.sort_by(f64::total_cmp);
    let median = if clusters.is_empty() { f64::NAN } else { clusters[clusters.len() / 2] };
    let held_out = vec![
        verdict(
            "Fig. 6",
            "trained touches with the fingertips",
            told > 0.0 && tips > FINGERTIP_SHARE * told,
            format!("{tips:.1} of {told:.1} reported touches"),
        ),
        verdict(
            "Fig. 5",
            "the EPs in three clusters",
            median == PAPER_EP_CLUSTERS,
            format!(
                "median {median:.0} clusters over the seeds (mean {:.1}; largest {:.0} % of the samples)",
                m.ep_clusters,
                m.ep_largest_cluster_share * 100.0
            ),
        ),
        verdict(
            "variable EPs",
            "EP_d varies within a trial",
            m.ep_within_trial_deg >= MIN_EP_WITHIN_TRIAL_DEG,
            format!(
                "within a trial {:.1} deg RMS (at least {MIN_EP_WITHIN_TRIAL_DEG:.0}), between starts {:.1} deg",
                m.ep_within_trial_deg, m.ep_between_starts_deg
            ),
        ),
    ];
    let j = super::j(m.before_s, m.after_3_contacts_s, m.trained_s, hits / valid);
    Judged { seeds: n, means: m, constraints, numbers, held_out, j, departures, contradictions }
}

/// The lexicographic key shared by [`Judged`] and [`ScreenJudged`] (smaller is better):
/// contradictions, each constraint in order (failing first), numbers not met, J, departures.
type Key = (bool, Vec<bool>, usize, f64, usize);

fn key(contradictions: &[String], constraints: &[Verdict], numbers: &[Verdict], j: f64, departures: &[String]) -> Key {
    (
        !contradictions.is_empty(),
        constraints.iter().map(|c| !c.holds).collect(),
        numbers.iter().filter(|c| !c.holds).count(),
        if j.is_finite() { j } else { f64::MAX },
        departures.len(),
    )
}

fn cmp_keys(a: &Key, b: &Key) -> Ordering {
    a.0.cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)).then(a.3.total_cmp(&b.3)).then(a.4.cmp(&b.4))
}

impl Judged {
    /// Objective v3's key (smaller is better).
    pub fn key(&self) -> Key {
        key(&self.contradictions, &self.constraints, &self.numbers, self.j, &self.departures)
    }

    /// The order of objective v3.
    pub fn cmp_by_key(&self, other: &Judged) -> Ordering {
        cmp_keys(&self.key(), &other.key())
    }

    /// "k of 4: names met".
    pub fn numbers_met(&self) -> String {
        met(&self.numbers)
    }
}

fn met(v: &[Verdict]) -> String {
    let names: Vec<&str> = v.iter().filter(|c| c.holds).map(|c| c.id).collect();
    if names.is_empty() {
        format!("0 of {}", v.len())
    } else {
        format!("{} of {}: {}", names.len(), v.len(), names.join(", "))
    }
}

/// A world judged by the screen (objective v3's training-free part).
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenJudged {
    pub seeds: usize,
    pub means: Measures,
    /// C1, C2 predicted, the south pass predicted, C4.
    pub constraints: Vec<Verdict>,
    /// The untrained time in range, at least 60 valid starts.
    pub numbers: Vec<Verdict>,
    /// J_screen of the means.
    pub j: f64,
    pub departures: Vec<String>,
    pub contradictions: Vec<String>,
}

/// Judge a screened world from its seeds.
pub fn judge_screen(seeds: &[Measures], departures: Vec<String>, contradictions: Vec<String>) -> ScreenJudged {
    let m = means(seeds);
    let predicted = m.need_curve_starts + m.forced_starts;
    let valid = m.valid_postures;
    let constraints = vec![
        c1(&m),
        verdict(
            "C2 predicted",
            "few trained hits (predicted by the need-curve starts)",
            predicted <= max_hits(valid),
            format!("{predicted:.0} of {valid:.0} starts need a curve or are forced (at most {:.1})", max_hits(valid)),
        ),
        verdict(
            "south predicted",
            "the straight reach from 90/90 deg passes below the cup",
            m.aim_cup_free == 1.0 && m.aim_south == 1.0,
            format!("the line to the aim is cup-free {:.0}, passes south {:.0}", m.aim_cup_free, m.aim_south),
        ),
        c4(&m),
    ];
    let numbers = vec![
        verdict(
            "untrained",
            "untrained time",
            within(m.before_s, TARGET_BEFORE_S),
            format!("{:.2} s (target {}-{} s)", m.before_s, TARGET_BEFORE_S.0, TARGET_BEFORE_S.1),
        ),
        verdict("valid", "at least 60 valid starts", valid >= PREFERRED_VALID, format!("{valid:.0} of 64")),
    ];
    let j = j_screen(m.before_s, predicted / valid);
    ScreenJudged { seeds: seeds.len(), means: m, constraints, numbers, j, departures, contradictions }
}

impl ScreenJudged {
    /// The screen's key (smaller is better).
    pub fn key(&self) -> Key {
        key(&self.contradictions, &self.constraints, &self.numbers, self.j, &self.departures)
    }

    /// The order of the screen.
    pub fn cmp_by_key(&self, other: &ScreenJudged) -> Ordering {
        cmp_keys(&self.key(), &other.key())
    }

    /// The key as one number for an optimizer (smaller is better): a contradiction 10^5, a
    /// failed constraint 1000 x 2^(3 - its position) (so one failure outweighs every later
    /// one), a number not met 100, J_screen capped at 99, a departure 0.001. It orders
    /// settings as [`Self::key`] does except between settings whose J differ by less than
    /// 0.001 times their departures.
    pub fn score(&self) -> f64 {
        let k = self.key();
        let mut s = if k.0 { 1e5 } else { 0.0 };
        let n = k.1.len();
        for (i, fail) in k.1.iter().enumerate() {
            if *fail {
                s += 1000.0 * 2f64.powi((n - 1 - i) as i32);
            }
        }
        s + 100.0 * k.2 as f64 + k.3.min(99.0) + 0.001 * k.4 as f64
    }
}

/// How a claim of the paper fares.
#[derive(Debug, Clone, PartialEq)]
pub enum Reproduction {
    Reproduced,
    /// Reproduced by another mechanism than the paper's, named.
    OtherMechanism(String),
    NotReproduced,
}

impl Reproduction {
    /// "reproduced", "reproduced by another mechanism: ...", "not reproduced".
    pub fn label(&self) -> String {
        match self {
            Reproduction::Reproduced => "reproduced".into(),
            Reproduction::OtherMechanism(m) => format!("reproduced by another mechanism: {m}"),
            Reproduction::NotReproduced => "not reproduced".into(),
        }
    }
}

/// The verdict on one claim of the paper.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperVerdict {
    /// The claim, in the paper's terms.
    pub claim: &'static str,
    pub verdict: Reproduction,
    /// What was measured.
    pub evidence: String,
}

fn find<'a>(v: &'a [Verdict], id: &str) -> &'a Verdict {
    v.iter().find(|c| c.id == id).expect("a claim of the judgement")
}

fn plain(holds: bool) -> Reproduction {
    if holds {
        Reproduction::Reproduced
    } else {
        Reproduction::NotReproduced
    }
}

/// The verdict per claim of the paper on a judged setting.
pub fn paper_verdicts(j: &Judged) -> Vec<PaperVerdict> {
    let c = |id| find(&j.constraints, id);
    let h = |id| find(&j.held_out, id);
    let m = &j.means;
    let numbers: Vec<&Verdict> = j.numbers.iter().take(3).collect();
    let hits = c("C2");
    let detours = c("C2d");
    let curved = match (hits.holds, detours.holds) {
        (true, true) => Reproduction::Reproduced,
        (true, false) => Reproduction::OtherMechanism(format!(
            "the hits are the starts whose straight joint-space line crosses the cup ({:.1} of the {:.0} need-curve starts hit, {:.1} of the other starts), the clean reaches are straight joint-space reaches, curves in the plane, not learned detours",
            m.trained_hits_need_curve,
            m.need_curve_starts,
            m.trained_cup_hits - m.trained_hits_need_curve
        )),
        (false, _) => Reproduction::NotReproduced,
    };
    let ep_ok = h("Fig. 5").holds && h("variable EPs").holds;
    vec![
        PaperVerdict {
            claim: "the task: the hand left of the cup must go round it to the handle on its right (Sect. II-A)",
            verdict: plain(c("C1").holds),
            evidence: c("C1").seen.clone(),
        },
        PaperVerdict {
            claim: "learning speeds reaching up: 1.79 s untrained, 1.40 s after 3 contacts, 0.47 s trained (Fig. 3a)",
            verdict: plain(numbers.iter().all(|v| v.holds)),
            evidence: numbers.iter().map(|v| format!("{} {}", v.id, v.seen)).collect::<Vec<_>>().join("; "),
        },
        PaperVerdict {
            claim: "three contacts scaffold reaching: after 3 contacts faster than untrained (Fig. 3)",
            verdict: plain(c("C5").holds),
            evidence: c("C5").seen.clone(),
        },
        PaperVerdict {
            claim: "learned curved trajectories round the cup: 13 of 64 trained trials hit it (Fig. 4)",
            verdict: curved,
            evidence: format!("{}; {}", hits.seen, detours.seen),
        },
        PaperVerdict {
            claim: "variable EPs in three clusters (Fig. 5)",
            verdict: plain(ep_ok),
            evidence: format!("{}; {}", h("Fig. 5").seen, h("variable EPs").seen),
        },
        PaperVerdict {
            claim: "trained touches with the fingertips (Fig. 6)",
            verdict: plain(h("Fig. 6").holds),
            evidence: h("Fig. 6").seen.clone(),
        },
        PaperVerdict {
            claim: "the noise explores the whole space at A = 0.1 and focuses as A rises (Fig. 7)",
            verdict: plain(c("C4").holds),
            evidence: c("C4").seen.clone(),
        },
        PaperVerdict {
            claim: "anticipatory EPs: both EPs invert before their joints, the reach passes below the cup (Fig. 8)",
            verdict: plain(c("C3").holds),
            evidence: c("C3").seen.clone(),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seed at the paper: every constraint held.
    fn paper_seed() -> Measures {
        Measures {
            before_s: 1.79,
            after_3_contacts_s: 1.40,
            trained_s: 0.47,
            trained_cup_hits: 13.0,
            valid_postures: 64.0,
            c1: 1.0,
            forced_starts: 1.0,
            need_curve_starts: 40.0,
            trained_hits_forced: 1.0,
            trained_hits_need_curve: 12.0,
            learned_detours: 28.0,
            fig8_leads_in_range: 1.0,
            fig8_south: 1.0,
            fig7_cells_a01: 400.0,
            fig7_spread_ratio: 0.1,
            after_3_below_before: 1.0,
            trained_touches_reported: 50.0,
            trained_fingertip_touches: 40.0,
            ep_clusters: 3.0,
            ep_within_trial_deg: 12.0,
            ..Measures::none()
        }
    }

    fn with(f: impl Fn(&mut Measures)) -> Measures {
        let mut m = paper_seed();
        f(&mut m);
        m
    }

    fn fails(seeds: &[Measures]) -> Vec<&'static str> {
        judge(seeds, Vec::new(), Vec::new()).constraints.iter().filter(|c| !c.holds).map(|c| c.id).collect()
    }

    #[test]
    fn the_paper_holds_every_claim() {
        let j = judge(&[paper_seed(); 10], Vec::new(), Vec::new());
        assert!(j.constraints.iter().chain(&j.numbers).chain(&j.held_out).all(|c| c.holds), "{j:?}");
        assert!(j.j < 1e-20);
        assert!(paper_verdicts(&j).iter().all(|v| v.verdict == Reproduction::Reproduced));
    }

    #[test]
    fn each_constraint_fails_on_its_own_boundary() {
        assert_eq!(fails(&[with(|m| m.c1 = 0.0); 10]), ["C1"]);
        assert_eq!(fails(&[with(|m| m.trained_hits_forced = 3.0); 10]), ["C2"]);
        // 20 of 64 allowed; 17.19 of 55
        assert_eq!(fails(&[with(|m| m.trained_cup_hits = 20.0); 4]), Vec::<&str>::new());
        assert_eq!(
            fails(&[with(|m| {
                m.valid_postures = 55.0;
                m.trained_cup_hits = 17.5
            })]),
            ["C2"]
        );
        // 70 % of 40 need-curve starts is 28: 28 holds, 27.9 fails; 7 need-curve starts are untestable
        assert_eq!(fails(&[with(|m| m.learned_detours = 27.9)]), ["C2d"]);
        assert_eq!(
            fails(&[with(|m| {
                m.need_curve_starts = 7.0;
                m.learned_detours = 7.0
            })]),
            ["C2d"]
        );
        // C3 and C5: 8 of 10 seeds
        let mut s = vec![paper_seed(); 8];
        s.extend([with(|m| m.fig8_south = 0.0), with(|m| m.fig8_leads_in_range = f64::NAN)]);
        assert_eq!(fails(&s), Vec::<&str>::new());
        s[0].fig8_leads_in_range = 0.0;
        assert_eq!(fails(&s), ["C3"]);
        let mut s = vec![paper_seed(); 7];
        s.extend([with(|m| m.after_3_below_before = 0.0); 3]);
        assert_eq!(fails(&s), ["C5"]);
        // C4: 75 % of 441 is 330.75
        assert_eq!(fails(&[with(|m| m.fig7_cells_a01 = 330.0)]), ["C4"]);
        assert_eq!(fails(&[with(|m| m.fig7_spread_ratio = 0.5)]), ["C4"]);
        assert_eq!(fails(&[with(|m| m.fig7_cells_a01 = f64::NAN)]), ["C4"], "not measured fails");
    }

    #[test]
    fn the_order_is_contradictions_constraints_numbers_j_departures() {
        let t = |x: f64| with(|m| m.trained_s = x);
        let j = |s: Measures, d: &[&str], c: &[&str]| {
            judge(&[s; 4], d.iter().map(|x| x.to_string()).collect(), c.iter().map(|x| x.to_string()).collect())
        };
        let a = j(t(0.47), &["learner.eval_noise_scale=2"], &[]);
        let b = j(t(0.50), &[], &[]);
        assert_eq!(a.cmp_by_key(&b), Ordering::Less, "J before departures");
        let c = j(t(0.70), &[], &[]);
        assert_eq!(b.cmp_by_key(&c), Ordering::Less, "a number met");
        let d = j(with(|m| m.c1 = 0.0), &[], &[]);
        assert_eq!(c.cmp_by_key(&d), Ordering::Less, "C1 before the numbers");
        let e = j(t(0.47), &[], &["plant.cup_contact_reward=-0.05"]);
        assert_eq!(d.cmp_by_key(&e), Ordering::Less, "a contradiction last of all");
        assert_eq!(j(t(0.47), &[], &[]).cmp_by_key(&a), Ordering::Less, "fewer departures at the same J");
        assert_eq!(b.numbers_met(), "4 of 4: untrained, after 3, trained, valid");
    }

    /// The straight-reach world: few hits because few starts need a curve, and no detour.
    #[test]
    fn hits_that_are_the_need_curve_starts_are_another_mechanism() {
        let s = with(|m| {
            m.need_curve_starts = 13.0;
            m.trained_hits_need_curve = 13.0;
            m.learned_detours = 0.0;
            m.trained_hits_forced = 0.0
        });
        let v = paper_verdicts(&judge(&[s], Vec::new(), Vec::new()));
        let curved = &v[3];
        assert!(
            matches!(&curved.verdict, Reproduction::OtherMechanism(why) if why.contains("13.0 of the 13 need-curve")),
            "{curved:?}"
        );
        let many = paper_verdicts(&judge(&[with(|m| m.trained_cup_hits = 47.0)], Vec::new(), Vec::new()));
        assert_eq!(many[3].verdict, Reproduction::NotReproduced);
    }

    #[test]
    fn the_screen_predicts_from_the_world_and_scores_lexicographically() {
        let world = |need: f64, forced: f64, south: f64, before: f64| Measures {
            before_s: before,
            valid_postures: 64.0,
            c1: 1.0,
            need_curve_starts: need,
            forced_starts: forced,
            aim_cup_free: 1.0,
            aim_south: south,
            fig7_cells_a01: 400.0,
            fig7_spread_ratio: 0.1,
            ..Measures::none()
        };
        let good = judge_screen(&[world(12.0, 1.0, 1.0, 1.79)], Vec::new(), Vec::new());
        assert!(good.constraints.iter().all(|c| c.holds), "{good:?}");
        // ((13 / 64 - 13 / 64) = 0
        assert!(good.j.abs() < 1e-12 && good.score() < 1e-9);
        let many = judge_screen(&[world(20.0, 1.0, 1.0, 1.79)], Vec::new(), Vec::new());
        assert!(!many.constraints[1].holds, "21 predicted hits > 20");
        let north = judge_screen(&[world(12.0, 1.0, 0.0, 1.79)], Vec::new(), Vec::new());
        let slow = judge_screen(&[world(12.0, 1.0, 1.0, 4.0)], Vec::new(), Vec::new());
        for (a, b) in [(&good, &slow), (&slow, &north), (&north, &many)] {
            assert_eq!(a.cmp_by_key(b), Ordering::Less);
            assert!(a.score() < b.score(), "{} {}", a.score(), b.score());
        }
    }
}
