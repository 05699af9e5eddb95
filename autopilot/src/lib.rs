//! Flight code of an X-4 quadrotor: everything that would fly on the real vehicle.
//!
//! The crate never sees the simulator. Its only contact with the world is [`hal`]: a
//! [`hal::SensorFrame`] in, a [`hal::MotorCommand`] out, and the time as a count of
//! microseconds. Control code is pure and deterministic: no clock, no socket, no
//! unseeded randomness.

pub mod control;
pub mod formation;
pub mod hal;
#[cfg(feature = "link")]
pub mod link;
pub mod vehicle;
