//! Offboard setpoints as they arrive over MAVLink, translated for the vehicle:
//! SET_POSITION_TARGET_* into trajectory setpoints in its local frame ([`position`]),
//! SET_ATTITUDE_TARGET into an attitude or body-rate command with its thrust ([`attitude`]).
//! Each refuses what it cannot fly with a reason for STATUSTEXT.

pub mod attitude;
pub mod position;

pub use attitude::attitude_setpoint;
pub use position::{SenderClock, global_setpoint, local_setpoint};
