//! The reaching experiment's analysis (docs/design.md, section 3): it reads the run folder
//! and co-simulates through [`reach_protocol`], and knows nothing of the command line.
//!
//! | module | job |
//! | --- | --- |
//! | [`claims`] | the paper's claims, one definition each: thresholds, measures, verdicts, objective v3 (docs/calibration.md) |
//! | [`report`] | the paper's figures (a module each) and the report text |
//! | [`figures`] | drawing figures with plotters (PNG and SVG) |
//! | [`analysis`] | leads, spreads, confidence intervals, planar kinematics |
//! | [`world`] | the world check: the protocol's measurement, the claims' verdict, its figure |
//! | [`screen`] | the training-free screen of a world (`reach sweep --screen`) |

pub mod analysis;
pub mod claims;
pub mod figures;
pub mod report;
pub mod screen;
pub mod world;

// The protocol's modules under their names, so this crate's paths read as one tree.
pub use reach_protocol::{locate, output, protocol, runfolder};
