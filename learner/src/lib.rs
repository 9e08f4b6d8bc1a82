//! `reach_learner`: the actor-critic reaching learner of the paper (Sect. II-B, II-C,
//! eqs. 3-6) with 21 x 21 neural maps; pure Rust, no FMI.
//!
//! - [`maps`]: the maps and their Gaussian population codes;
//! - [`actor`]: output activations, pseudo-activation, eq. 6 coefficients;
//! - [`critic`]: value, surprise (eq. 4), TD(lambda) (eq. 5);
//! - [`noise`] and [`rng`]: the noise generator of eq. 3 and its portable random numbers;
//! - [`traces`]: the element-wise trace rules and the subnormal flushing;
//! - [`dense`] and [`sparse`]: the reference and the fast actor update;
//! - [`Learner`]: one step in the order of docs/design.md; [`Learner::to_bytes`] saves it all.
//!
//! Angles are radians at the API and grid units inside. Actor weights and traces are f32
//! (memory bandwidth), everything else is f64.
#![warn(missing_docs)]
// Kernels take many slices and scalars by design; the tanh coefficients are quoted at the
// precision of their published source; index loops mirror the equations.
#![allow(clippy::too_many_arguments, clippy::excessive_precision, clippy::needless_range_loop)]

pub mod actor;
mod config;
pub mod critic;
pub mod dense;
pub mod dual;
mod error;
pub mod kernels;
mod learner;
pub mod maps;
pub mod noise;
pub mod rng;
pub mod sparse;
mod state;
pub mod toy;
pub mod traces;

pub use config::LearnerConfig;
pub use error::LearnerError;
pub use learner::{Learner, OpenLoop, StepDetail, StepInput, StepOutput};
pub use state::{checksum, FORMAT_VERSION, MAGIC};
