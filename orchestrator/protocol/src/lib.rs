//! The reaching experiment's protocol, over FMI only (docs/design.md, section 3): the layer
//! the report and the `reach` binary build on, and which knows neither.
//!
//! | module | job |
//! | --- | --- |
//! | [`protocol`] | the rig, the one trial loop, schedule, postures, evaluations, training, checkpoints, cup places, the co-simulation probes |
//! | [`runfolder`] | the run folder's files, one type per file |
//! | [`world`] | the world check's measurement (the verdict is the report's) |
//! | [`geometry`] | where the cup and the handle stand |
//! | [`paper`] | the paper's numbers and postures |
//! | [`locate`] | finding the repository's default system and built FMUs |
//! | [`output`] | the output sink (progress bar, log, quiet) and the context every command gets |

pub mod geometry;
pub mod locate;
pub mod output;
pub mod paper;
pub mod protocol;
pub mod runfolder;
pub mod world;
