//! `reach_models`: the physical plant of the reaching model (paper Sect. II-A), built on
//! rapier3d and knowing nothing of FMI.
//!
//! - [`ArmPlant`]: a multibody arm (shoulder and elbow about the vertical axis) on a horizontal
//!   table, gravity off, with a hand whose fingers are held open by stiff springs, a cup with a
//!   handle anchored on the table, PD muscles (eq. 2), exact touch tests and an eye with the
//!   foveation reflex (eq. 1).
//! - [`ArmPlantAnalytic`]: the same arm as the Lagrangian 2-link equations (nalgebra, hand
//!   lumped rigidly onto the forearm, RK4), with the same outputs, geometric touch tests
//!   without collision response and the same eye; [`analytic::AnalyticArm`] is its bare
//!   dynamics, the accuracy reference of the rapier plant.
//!
//! Frames (docs/design.md): shoulder joint at the origin, x right, y forward, z up; shoulder angle 0
//! = upper arm along +x, elbow 0 = straight, both counter-clockwise seen from above. SI units,
//! angles in rad. See `README.md` of this crate for every documented choice and the measured
//! accuracy and costs.

#![warn(missing_docs)]

pub mod analytic;
mod config;
mod error;
pub mod eye;
mod framing;
mod grid;
mod impact;
mod joints;
mod outputs;
mod plant;
mod step;
mod touch;

pub use analytic::ArmPlantAnalytic;
pub use config::*;
pub use error::ModelError;
pub use eye::{default_gaze_range, GazeRange};
pub use grid::evaluation_postures;
pub use impact::{IMPACT_SUBSTEP_TRAVEL, PREDICTION_DISTANCE};
pub use joints::{clamp_elbow, clamp_shoulder, Joint, ELBOW_MAX, ELBOW_MIN, SHOULDER_MAX, SHOULDER_MIN};
pub use outputs::{ArmOutputs, HandPart, HandTouch};
pub use plant::{ArmPlant, DIVERGED_BEYOND_LIMIT, DIVERGED_SPEED};
pub use step::STEP;
