//! PX4's flight logs (ULog): one per flight per vehicle, with PX4's topic and field names,
//! so pyulog, PlotJuggler, Flight Review and QGroundControl read them as PX4's.
//!
//! - [`encoder`]: ULog's messages as bytes;
//! - [`topics`]: the PX4 topics this vehicle fills, their fields and intervals;
//! - [`recorder`]: when a log opens and closes (SDLOG_MODE) and what goes in it at each
//!   step, from the telemetry and its simulated time alone (the same flight gives the
//!   same bytes);
//! - [`mod@parse`]: a log read back into its messages.
//!
//! The files themselves are the host's: it writes what the recorder gives, and the link
//! serves them over MAVLink's log protocol (`crate::link::log_transfer`).

pub mod encoder;
pub mod parse;
pub mod recorder;
pub mod topics;

pub use parse::{ParseError, Parsed, parse};
pub use recorder::{FlightRecorder, LogEvent, LogMode};
pub use topics::{TOPICS, Topic};

/// A vehicle 3 m above its origin, moving and spinning its rotors, for the tests.
#[cfg(test)]
pub(crate) fn sample_telemetry(armed: bool) -> crate::vehicle::Telemetry {
    let mut t = crate::link::outbound::tests::tel(armed);
    t.velocity = nalgebra::Vector3::new(0.5, 0.0, -0.25);
    t.gyro = nalgebra::Vector3::new(0.01, 0.02, 0.03);
    t.rotor_speed = [400.0, 401.0, 402.0, 403.0];
    t
}
