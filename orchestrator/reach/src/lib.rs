//! `reach`: the reaching experiment of Caligiore, Guglielmelli, Borghi, Parisi and
//! Baldassarre (ICDL 2010) as a co-simulation master of FMI 2.0 and 3.0 FMUs.
//!
//! It drives FMUs only through FMI (the `fmu-host` crate, which imports them with the
//! `fmi` crate): any plant FMU with the contract's variables can replace ArmPlant.
//! docs/design.md is the contract; this crate holds the experiment:
//!
//! | module | job |
//! | --- | --- |
//! | [`protocol`] | the rig, the one trial loop, schedule, postures, evaluations, training, checkpoints |
//! | [`runfolder`] | the run folder's files, one type per file |
//! | [`report`] | the paper's figures (a module each) and the report text |
//! | [`figures`] | drawing figures with plotters (PNG and SVG) |
//! | [`analysis`] | leads, spreads, confidence intervals, planar kinematics |
//! | [`bench`] | `reach bench` |
//! | [`sweep`] | `reach sweep`: parameter grids x seeds, locally or on Slurm (`reach train --seeds N` is a sweep without a grid) |
//! | [`cli`], [`commands`] | the command line and one function per subcommand |
//! | [`locate`] | finding the repository's default system and built FMUs |
//! | [`claims`] | the paper's claims, one definition each: thresholds, measures, verdicts, objective v3 (docs/calibration.md) |
//! | [`screen`] | the training-free screen of a world (`reach sweep --screen`) |
//! | [`world`] | the world check (`reach world`) |
//! | [`output`] | the output sink (progress bar, log, quiet) and the context every command gets |

pub mod analysis;
pub mod bench;
pub mod claims;
pub mod cli;
pub mod commands;
pub mod figures;
pub mod locate;
pub mod output;
pub mod protocol;
pub mod report;
pub mod runfolder;
pub mod screen;
pub mod sweep;
pub mod world;
