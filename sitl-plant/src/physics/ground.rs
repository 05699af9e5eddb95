//! The ground plane z = 0: resting contact, lift-off, touchdown and crashes.

use super::PlantState;
use autopilot::hal::TimeUs;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Touchdown speed above which a landing counts as a crash, m/s.
pub const CRASH_SPEED: f64 = 1.0;

/// Tilt at touchdown above which a landing counts as a crash, rad (60°).
pub const CRASH_TILT: f64 = std::f64::consts::FRAC_PI_3;

/// A touchdown that broke the vehicle: when, how fast, how tilted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrashRecord {
    /// End of the step in which the vehicle reached the ground.
    pub time: TimeUs,
    /// Ground speed at contact, m/s.
    pub speed: f64,
    /// Tilt at contact (body z from world z), rad.
    pub tilt: f64,
}

/// What the ground did to a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contact {
    /// Above the ground: the step stands as integrated.
    Airborne,
    /// Reached the ground this step; `crash` if too fast or too tilted.
    Touchdown {
        /// Ground speed at contact, m/s.
        speed: f64,
        /// Tilt at contact, rad.
        tilt: f64,
        /// Whether this exceeds [`CRASH_SPEED`] or [`CRASH_TILT`].
        crash: bool,
    },
    /// Still resting: held in place.
    Resting,
}

/// Applies the ground to a step from `prev` (resting if `was_on_ground`) to `next`.
///
/// A vehicle at or below z = 0 is put on the ground: z = 0, ground velocity 0 (under the
/// velocity offset the velocity state becomes −offset, the air streaming past a vehicle
/// at rest), body rate 0. A resting vehicle whose integrated step stays at or below the
/// ground (the net force presses it down) is also held where it was, so it neither
/// sinks, bounces, slides nor turns; once thrust exceeds weight the step rises above
/// z = 0 and stands.
pub fn resolve(prev: &PlantState, next: &mut PlantState, was_on_ground: bool) -> Contact {
    if next.position.z < 0.0 {
        return Contact::Airborne;
    }
    let contact = if was_on_ground {
        next.position.x = prev.position.x;
        next.position.y = prev.position.y;
        next.attitude = prev.attitude;
        Contact::Resting
    } else {
        let speed = next.ground_velocity().norm();
        let tilt = next.tilt();
        Contact::Touchdown {
            speed,
            tilt,
            crash: speed > CRASH_SPEED || tilt > CRASH_TILT,
        }
    };
    next.position.z = 0.0;
    next.velocity = -next.velocity_offset;
    next.body_rate = Vector3::zeros();
    contact
}
