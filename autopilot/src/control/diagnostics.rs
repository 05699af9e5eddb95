//! What a controller reports each tick for CSV columns and figures.

use super::position_reference::PositionReference;
use crate::hal::ROTOR_COUNT;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// s and v̂ of a three-axis observer (zero for a loop that has none, e.g. the PID's).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverVector {
    /// Auxiliary sliding variable s per axis.
    pub s: Vector3<f64>,
    /// Disturbance estimate v̂ per axis (the sign of Δψ: the correction the loop adds).
    pub v_hat: Vector3<f64>,
}

/// s and v̂ of the four rotor observers.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverRotors {
    /// Auxiliary sliding variable s per rotor, rad/s.
    pub s: [f64; ROTOR_COUNT],
    /// Lost rotor acceleration v̂ per rotor, rad/s².
    pub v_hat: [f64; ROTOR_COUNT],
}

/// Everything the harness logs about the controller's inside at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerDiagnostics {
    /// Motor torques commanded (after the rotor loop's limits, before any plant fault), N·m.
    pub torque_command: [f64; ROTOR_COUNT],
    /// Rotor speeds the allocator asked for, rad/s.
    pub rotor_speed_command: [f64; ROTOR_COUNT],
    /// Translation observer, world NED, m/s² (v̂ ≈ −(unmodelled acceleration)).
    pub translation: ObserverVector,
    /// Attitude observer, body FRD, rad/s².
    pub attitude: ObserverVector,
    /// Rotor observers.
    pub rotor: ObserverRotors,
    /// Desired specific thrust γ after the limits, world NED, m/s².
    pub specific_thrust: Vector3<f64>,
    /// Collective thrust asked of the allocator, N.
    pub thrust: f64,
    /// Body torque asked of the allocator, N·m.
    pub torque_demand: Vector3<f64>,
    /// Reference thrust direction tracked by the attitude loop, world NED (unit).
    pub thrust_direction_reference: Vector3<f64>,
    /// Attitude error (tilt x, y; yaw z), body, rad.
    pub attitude_error: Vector3<f64>,
    /// Learned rotor effectiveness η per rotor (1 healthy).
    pub rotor_effectiveness: [f64; ROTOR_COUNT],
    /// The shaped position reference actually tracked, world NED.
    pub reference: PositionReference,
    /// Yaw reference actually tracked, rad.
    pub yaw_reference: f64,
    /// Fraction of the roll/pitch and of the yaw demand the allocator kept.
    pub allocation_scale: [f64; 2],
    /// The rotor loop's slew priority changed the command this tick.
    pub slew_limited: bool,
}
