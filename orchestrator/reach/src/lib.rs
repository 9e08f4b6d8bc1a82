//! `reach`: the reaching experiment of Caligiore, Guglielmelli, Borghi, Parisi and
//! Baldassarre (ICDL 2010) as a co-simulation master of FMI 2.0 and 3.0 FMUs.
//!
//! It drives FMUs only through FMI (the `fmu-host` crate, which imports them with the
//! `fmi` crate): any plant FMU with the contract's variables can replace ArmPlant.
//! docs/design.md is the contract. Three crates, each using only the ones before it
//! (Cargo keeps the direction):
//!
//! - `reach-protocol` ([`protocol`], [`runfolder`], [`world`]'s measurement, [`locate`],
//!   [`output`]): the experiment over FMI;
//! - `reach-report` ([`claims`], [`report`], [`figures`], [`analysis`], [`world`]'s
//!   verdict and figure, [`screen`]): what the runs show;
//! - this crate, the binary's glue:
//!
//! | module | job |
//! | --- | --- |
//! | [`cli`], [`commands`] | the command line and one function per subcommand |
//! | [`sweep`] | `reach sweep`: parameter grids x seeds, locally or on Slurm (`reach train --seeds N` is a sweep without a grid) |
//! | [`mod@bench`] | `reach bench` |

pub mod bench;
pub mod cli;
pub mod commands;
pub mod sweep;

pub use reach_protocol::{geometry, locate, output, paper, protocol, runfolder};
pub use reach_report::{analysis, claims, figures, report, screen, world};
