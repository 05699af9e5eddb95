//! What flight code asks of the four motors.

use super::ROTOR_COUNT;
use serde::{Deserialize, Serialize};

/// Motor torque commands in N·m, one per rotor, in PX4 quad-X order.
///
/// The chapter's actuator input is the motor torque (its eq. 4 drives rotor speed with it),
/// so that is what crosses the boundary: the plant clips it to the motor's limits and
/// applies any fault, the controller learns of either only through the rotor speeds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MotorCommand {
    /// Commanded torque magnitude of each motor, N·m (never negative for a real ESC).
    pub torque: [f64; ROTOR_COUNT],
}

impl MotorCommand {
    /// All motors off.
    pub const OFF: MotorCommand = MotorCommand {
        torque: [0.0; ROTOR_COUNT],
    };
}
