//! The offboard setpoint stream (SET_POSITION_TARGET_*, SET_ATTITUDE_TARGET): each setpoint
//! checked against what the vehicle flies, then stored; in Offboard a setpoint that asks to
//! climb starts the take-off, as PX4 does.

use crate::control::AttitudeCommand;
use crate::hal::TimeUs;
use crate::vehicle::command::{OffboardSetpoint, Response};
use crate::vehicle::mode::FlightMode;
use crate::vehicle::offboard::{invalid_attitude, invalid_field};
use crate::vehicle::power::Motors;
use crate::vehicle::state::Vehicle;

use super::MAX_REACH;

/// Fastest horizontal velocity an OFFBOARD setpoint may carry, m/s. Offboard setpoints are
/// refused beyond it rather than clamped (a setpoint stream is a trajectory: clamping one
/// sample would bend it). The automatic modes have their own, PX4's, limit (MPC_XY_VEL_MAX);
/// the formation leader keeps its velocity feed-forward inside this one.
pub const MAX_SPEED: f64 = 5.0;
/// Fastest vertical velocity an OFFBOARD setpoint may carry, m/s (PX4's default
/// MPC_Z_VEL_MAX_UP).
pub const MAX_CLIMB: f64 = 3.0;
/// Largest offboard acceleration, m/s²: about what the X-4 can pull at full tilt.
const MAX_ACCEL: f64 = 10.0;

/// Names the part of a finite offboard setpoint (local frame) beyond what the vehicle flies.
fn beyond_limits(sp: &OffboardSetpoint) -> Option<String> {
    if let Some(p) = sp.position
        && p.norm() > MAX_REACH
    {
        return Some(format!("position more than {MAX_REACH} m from the origin"));
    }
    if let Some(v) = sp.velocity
        && (v.xy().norm() > MAX_SPEED || v.z.abs() > MAX_CLIMB)
    {
        return Some(format!(
            "velocity beyond {MAX_SPEED} m/s horizontal or {MAX_CLIMB} m/s vertical"
        ));
    }
    if let Some(a) = sp.acceleration
        && a.norm() > MAX_ACCEL
    {
        return Some(format!("acceleration beyond {MAX_ACCEL} m/s²"));
    }
    if let Some(y) = sp.yaw.filter(|y| y.abs() > 2.0 * std::f64::consts::TAU) {
        return Some(format!("yaw {y} rad out of range"));
    }
    if let Some(r) = sp
        .yaw_rate
        .filter(|r| r.abs() > 2.0 * std::f64::consts::TAU)
    {
        return Some(format!("yaw_rate {r} rad/s beyond the limit"));
    }
    None
}

impl Vehicle {
    /// One offboard setpoint, local frame: refused naming the field if it is not a number or
    /// beyond what the vehicle flies, or outside the geofence.
    pub(super) fn offboard_setpoint(&mut self, mut sp: OffboardSetpoint, now: TimeUs) -> Response {
        if let Some(field) = invalid_field(&sp) {
            return Response::Denied(format!(
                "Offboard setpoint rejected: {field} is not a number"
            ));
        }
        if let Some(why) = beyond_limits(&sp) {
            return Response::Denied(format!("Offboard setpoint rejected: {why}"));
        }
        sp.position = sp.position.map(|p| p + self.origins.local());
        if let Some(why) = sp.position.and_then(|p| self.outside_fence(&p)) {
            return Response::Denied(format!("Offboard setpoint rejected: position {why}"));
        }
        self.offboard.receive(sp, now);
        if self.mode == FlightMode::Offboard
            && self.power.motors() == Motors::Idle
            && self.wants_air(&sp)
        {
            self.power.spin_up_if_armed(now);
        }
        Response::Accepted
    }

    /// One offboard attitude or body-rate setpoint: refused saying why if its thrust or
    /// rates cannot be flown; in Offboard, a thrust above hover on the ground takes off.
    pub(super) fn offboard_attitude(&mut self, cmd: AttitudeCommand, now: TimeUs) -> Response {
        if let Some(why) = invalid_attitude(&cmd) {
            return Response::Denied(format!("Offboard setpoint rejected: {why}"));
        }
        self.offboard.receive_attitude(cmd, now);
        if self.mode == FlightMode::Offboard
            && self.power.motors() == Motors::Idle
            && self.offboard_wants_air()
        {
            self.power.spin_up_if_armed(now);
        }
        Response::Accepted
    }

    /// Whether a setpoint asks the vehicle on the ground to climb (30 cm above it, or
    /// upwards faster than 0.1 m/s).
    pub(super) fn wants_air(&self, sp: &OffboardSetpoint) -> bool {
        sp.position
            .is_some_and(|p| p.z < self.frame.position.z - 0.3)
            || sp.velocity.is_some_and(|v| v.z < -0.1)
    }

    /// Whether the last offboard setpoint asks the vehicle on the ground to climb: a
    /// trajectory as [`Vehicle::wants_air`] judges it, an attitude by a thrust above
    /// MPC_THR_HOVER.
    pub(super) fn offboard_wants_air(&self) -> bool {
        if let Some(c) = self.offboard.last_attitude() {
            return c.thrust > self.settings.thr_hover;
        }
        self.offboard.last().is_some_and(|sp| self.wants_air(sp))
    }
}
