//! The hardware abstraction layer: the only types flight code and the plant share.
//!
//! Conventions: world frame NED, body frame FRD, SI units, `f64`; quaternions Hamilton,
//! stored w-first. Rotors are numbered as PX4's quad X (index 0 is PX4 rotor 1).

mod motor_command;
mod rotor_layout;
mod sensor_frame;
mod sensor_times;
mod time;

pub use motor_command::MotorCommand;
pub use rotor_layout::{ROTOR_COUNT, RotorGeometry, px4_quad_x};
pub use sensor_frame::{PowerReading, SensorFrame};
pub use sensor_times::SensorTimes;
pub use time::TimeUs;
