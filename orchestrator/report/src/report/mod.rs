//! The paper's figures and the report of a training run (`reach report DIR`).
//!
//! [`write_report`] is a short sequence: read the run's files ([`inputs`]), run the few
//! extra co-simulations the figures need through FMI ([`cosims`]), compute the numbers
//! ([`numbers`]), draw each figure with its CSV (one module per figure), and write
//! report.json, report.md and report.html ([`text`]).

pub mod canvas;
pub mod cosims;
pub mod doc;
pub mod dynamics;
pub mod fig3;
pub mod fig4;
pub mod fig5;
pub mod fig6;
pub mod fig7;
pub mod fig8;
pub mod inputs;
pub mod knowledge;
pub mod learning_curve;
pub mod numbers;
pub mod phenomena;
pub mod places;
pub mod text;
pub mod workspace;

use std::path::{Path, PathBuf};

use anyhow::Result;

pub use doc::Doc;
pub use numbers::{CondNumbers, ReportNumbers};

use crate::claims;
use crate::runfolder::write_json;

/// Everything [`write_report`] produced.
pub struct ReportOut {
    pub markdown: PathBuf,
    pub html: PathBuf,
    pub numbers: ReportNumbers,
}

/// Regenerate every figure, its CSV and the report of the run in `dir`.
pub fn write_report(dir: &Path) -> Result<ReportOut> {
    let inp = inputs::RunInputs::load(dir)?;
    let sims = cosims::run(&inp)?;
    let cfg = &inp.run.config;
    let edge = sims.kinematics.workspace_edge(sims.ranges.shoulder, sims.ranges.elbow, 90);
    let ctx = canvas::canvas(dir, sims.geometry, edge);
    let mut n = ReportNumbers::new(cfg.seed, cfg.cycles, &inp.conds, &inp.moments, sims.kinematics, sims.geometry);

    fig3::draw(&ctx, &n, sims.grids.get("after_3_contacts"))?;
    fig4::draw(&ctx, &inp)?;
    fig5::draw(&ctx, &inp, &sims.kinematics)?;
    fig6::draw(&ctx, &sims.grids)?;
    if let Some(runs) = &sims.fig7 {
        n.fig7_spread_m = fig7::draw(&ctx, &sims.kinematics, runs)?;
    }
    let leads = fig8::draw(&ctx, sims.fig8.as_deref())?;
    [n.lead_shoulder, n.lead_elbow] = leads.correlation;
    [n.inversion_lead_shoulder_s, n.inversion_lead_elbow_s] = leads.inversion_s;
    learning_curve::draw(&ctx, &inp.trials, cfg.timeout_cycles)?;
    workspace::draw(&ctx, &sims)?;
    knowledge::draw_ep_field(&ctx, &sims.knowledge)?;
    knowledge::draw_value_map(&ctx, &sims.knowledge)?;
    n.knowledge = sims.knowledge.numbers();
    phenomena::measure(&mut n, &inp, &sims);
    n.fig8_south = sims.fig8.as_deref().zip(sims.geometry.as_ref()).map(|(r, g)| fig8::passes_south(r, g));
    if let Some(w) = &sims.world {
        crate::world::write(w, dir)?;
        n.world = Some(numbers::WorldNumbers::of(w, inp.conds.get("trained")));
    }
    places::draw(&ctx)?;

    let spread: Vec<f64> = n.fig7_spread_m.iter().map(|s| s.1).collect();
    let m = claims::measures::of_run(&claims::measures::RunFacts {
        conditions: &inp.conds,
        summary: Some(&inp.summary),
        world: sims.world.as_ref(),
        leads: leads.inversion_s,
        south: n.fig8_south,
        fig7_cells_a01: n.fig7_cells_a01,
        fig7_spread_m: &spread,
        ep: n.ep,
    });
    n.measures = claims::Measures::NAMES
        .iter()
        .filter_map(|k| m.get(k).filter(|x| x.is_finite()).map(|x| (k.to_string(), x)))
        .collect();
    let params = &inp.run.parameters;
    let judged = claims::judge(&[m], claims::protocol::departures(params), claims::protocol::contradictions(params));

    write_json(&dir.join("report.json"), &n)?;
    let (md, html) = text::render(&inp, &n, &judged, sims.fk_residual, &sims.notes);
    let markdown = dir.join("report.md");
    let html_path = dir.join("report.html");
    ctx.write("report.md", &md)?;
    ctx.write("report.html", &html)?;
    Ok(ReportOut { markdown, html: html_path, numbers: n })
}
