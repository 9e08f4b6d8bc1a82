//! The error type of both plants.

/// Errors of the plant. Every message names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A configuration field is out of its domain.
    #[error("invalid ArmPlant parameter `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// The field name (as in [`ArmConfig`](crate::config::ArmConfig) and the FMU variable table).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// A step input (EP) is NaN or infinite; the plant state is unchanged.
    #[error("non-finite input `{name}` = {value}: equilibrium points must be finite")]
    NonFiniteInput {
        /// The input name (`ep_shoulder` or `ep_elbow`).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The step size is not a finite positive number; the plant state is unchanged.
    #[error("invalid step size h = {0}: it must be finite and > 0")]
    InvalidStepSize(f64),
    /// The physics diverged during a step: a joint left its range by more than
    /// [`crate::DIVERGED_BEYOND_LIMIT`] or moved faster than
    /// [`crate::DIVERGED_SPEED`] (or became non-finite). The state is not usable;
    /// `reset` (fmi2Reset) starts over.
    #[error(
        "the physics diverged: shoulder {shoulder} rad, elbow {elbow} rad, velocities {shoulder_velocity} / {elbow_velocity} rad/s \
         (a large EP jump or a hard impact; more `substeps` integrate it more stably)"
    )]
    Diverged {
        /// Shoulder angle after the step, rad.
        shoulder: f64,
        /// Elbow angle after the step, rad.
        elbow: f64,
        /// Shoulder velocity after the step, rad/s.
        shoulder_velocity: f64,
        /// Elbow velocity after the step, rad/s.
        elbow_velocity: f64,
    },
    /// The bytes given to [`crate::ArmPlant::from_bytes`] are not a state of this plant.
    #[error("cannot restore ArmPlant state: {0}")]
    BadState(String),
}
