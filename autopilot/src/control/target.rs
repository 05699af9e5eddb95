//! What the controller tracks this tick: a trajectory through the whole cascade, or an
//! attitude (or body rates) and a collective thrust that enter below the translation loop.
//!
//! PX4 offboard has both kinds (SET_POSITION_TARGET_* and SET_ATTITUDE_TARGET), and its
//! Stabilized mode flies the second from the sticks; one enum keeps "which loop is the
//! outermost" a single choice instead of flags on a setpoint.

use super::Setpoint;
use super::model::AirframeModel;
use super::tuning::Tuning;
use crate::hal::ROTOR_COUNT;
use nalgebra::{UnitQuaternion, Vector3};

/// The outermost thing the controller closes its loops on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlTarget {
    /// Position, velocity, acceleration and heading, world NED: the full cascade.
    Trajectory(Setpoint),
    /// An attitude or body rates with a collective thrust: the translation loop is
    /// bypassed (the vehicle goes where that thrust vector takes it).
    Attitude(AttitudeCommand),
}

/// An attitude (or body-rate) command with PX4's normalised collective thrust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeCommand {
    /// What the attitude loop tracks.
    pub orientation: Orientation,
    /// Collective thrust as a share of the rotors' full thrust, 0..1 (PX4's normalised
    /// thrust: `thrust_body[2] = -thrust`); [`hover_thrust`] holds the weight level.
    pub thrust: f64,
}

/// The rotational part of an [`AttitudeCommand`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    /// Body attitude in the world (FRD in NED), tracked with its heading.
    Attitude(UnitQuaternion<f64>),
    /// Body rates (roll, pitch, yaw about body FRD axes), rad/s: the attitude they
    /// integrate to is tracked, so a held rate does not drift with the loop's error.
    Rates(Vector3<f64>),
}

/// Full collective thrust: all rotors at the allocator's top speed, N. PX4's normalised
/// thrust 1 maps here (its mixer's full output), 0 to no thrust at all.
pub fn collective_max(model: &AirframeModel, tuning: &Tuning) -> f64 {
    ROTOR_COUNT as f64 * model.thrust_coefficient * tuning.allocation.speed_max.powi(2)
}

/// The normalised thrust that carries the weight level (MPC_THR_HOVER's meaning in PX4):
/// (Ω_hover / Ω_max)², 0.441 for the X-4 with its rotors capped at 1350 rad/s.
pub fn hover_thrust(model: &AirframeModel, tuning: &Tuning) -> f64 {
    model.mass * model.gravity / collective_max(model, tuning)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_x4_hovers_at_0_44_of_full_thrust() {
        let (m, t) = (AirframeModel::x4(), Tuning::default());
        let h = hover_thrust(&m, &t);
        assert!((h - (m.hover_speed() / 1350.0).powi(2)).abs() < 1e-12);
        assert!((h - 0.4413).abs() < 1e-3, "{h}");
        assert!((h * collective_max(&m, &t) - m.mass * m.gravity).abs() < 1e-9);
    }
}
