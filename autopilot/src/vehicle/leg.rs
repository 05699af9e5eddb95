//! A leg: a smooth straight move from one point to another, sampled as a consistent
//! position, velocity and acceleration so the controller's shaper passes it through unchanged.
//!
//! The profile is the quintic smoothstep (zero velocity and acceleration at both ends), its
//! duration chosen so that neither the horizontal nor the vertical peak speed exceeds its
//! limit: peak speed of a quintic over distance D and time T is 1.875·D/T.

use crate::control::Setpoint;
use crate::formation::Quintic;
use crate::hal::TimeUs;
use nalgebra::Vector3;

/// Peak speed of the quintic per unit distance and unit time.
const QUINTIC_PEAK: f64 = 1.875;

/// One straight move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    from: Vector3<f64>,
    to: Vector3<f64>,
    start: TimeUs,
    duration: f64,
    /// Heading held along the leg, rad.
    pub yaw: f64,
}

impl Leg {
    /// From `from` to `to` starting at `start`, no faster than `speed_xy` horizontally and
    /// `speed_z` vertically (m/s).
    pub fn new(
        from: Vector3<f64>,
        to: Vector3<f64>,
        start: TimeUs,
        speed_xy: f64,
        speed_z: f64,
        yaw: f64,
    ) -> Self {
        let d = to - from;
        let t_xy = QUINTIC_PEAK * d.xy().norm() / speed_xy.max(0.1);
        let t_z = QUINTIC_PEAK * d.z.abs() / speed_z.max(0.1);
        Leg {
            from,
            to,
            start,
            duration: t_xy.max(t_z),
            yaw,
        }
    }

    /// Standing still at `at`.
    pub fn hold(at: Vector3<f64>, yaw: f64) -> Self {
        Leg::new(at, at, TimeUs::ZERO, 1.0, 1.0, yaw)
    }

    /// Where the leg ends.
    pub fn end(&self) -> Vector3<f64> {
        self.to
    }

    /// Whether the leg's profile has finished by `now`.
    pub fn done(&self, now: TimeUs) -> bool {
        (now - self.start).as_secs_f64() >= self.duration
    }

    /// The command at `now`.
    pub fn sample(&self, now: TimeUs) -> Setpoint {
        let t = if now < self.start {
            0.0
        } else {
            (now - self.start).as_secs_f64()
        };
        let q = Quintic::at(t, self.duration);
        let d = self.to - self.from;
        Setpoint {
            position: self.from + q.value * d,
            velocity: q.rate * d,
            acceleration: q.accel * d,
            yaw: self.yaw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_leg_respects_its_speed_limits_and_ends_at_rest() {
        let leg = Leg::new(
            Vector3::zeros(),
            Vector3::new(6.0, 8.0, -3.0),
            TimeUs(1_000_000),
            2.0,
            1.0,
            0.0,
        );
        let mut peak = (0.0_f64, 0.0_f64);
        for k in 0..30_000u64 {
            let sp = leg.sample(TimeUs(1_000_000 + k * 1000));
            peak.0 = peak.0.max(sp.velocity.xy().norm());
            peak.1 = peak.1.max(sp.velocity.z.abs());
        }
        assert!(peak.0 <= 2.0 + 1e-9 && peak.1 <= 1.0 + 1e-9, "{peak:?}");
        let end = leg.sample(TimeUs(40_000_000));
        assert_eq!(end.position, leg.end());
        assert_eq!(end.velocity, Vector3::zeros());
        assert!(leg.done(TimeUs(40_000_000)) && !leg.done(TimeUs(2_000_000)));
    }
}
