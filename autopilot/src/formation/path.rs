//! The leader's "Tracking" commands: a path as an analytic function of time.

use super::{Quintic, Reference};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The chapter's path: a sinusoid at constant altitude and constant longitudinal speed,
/// entered from the ground with a quintic climb and a quintic speed ramp.
///
/// x = V·∫ramp, y = A·sin(2πx/λ), altitude = h·quintic(t/T_climb), all offset by `origin`.
/// Position, velocity and acceleration are analytic, so the feed-forward is exact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidPath {
    /// Where the path starts (on the ground under the leader), NED, m.
    pub origin: [f64; 3],
    /// Cruise speed along north, m/s (the chapter: 2).
    pub speed: f64,
    /// Lateral amplitude, m (1).
    pub amplitude: f64,
    /// Wavelength along the track, m (10).
    pub wavelength: f64,
    /// Cruise altitude above the origin, m (2).
    pub altitude: f64,
    /// Duration of the quintic climb, s (3: a peak climb rate of 1.25 m/s, under PX4's
    /// take-off speed MPC_TKO_SPEED of 1.5 m/s, through the 1 m surface layer where the wind
    /// ramps in; the 2 s climb crossed it at 1.9 m/s and doubled the Dryden tumbles).
    pub climb_time: f64,
    /// Duration of the quintic speed ramp, s (2).
    pub speed_ramp_time: f64,
}

impl Default for SinusoidPath {
    /// The chapter's section 7 path: x = 2t (after the ramp), y = sin(2πx/10), 2 m altitude.
    fn default() -> Self {
        SinusoidPath {
            origin: [0.0; 3],
            speed: 2.0,
            amplitude: 1.0,
            wavelength: 10.0,
            altitude: 2.0,
            climb_time: 3.0,
            speed_ramp_time: 2.0,
        }
    }
}

impl SinusoidPath {
    /// The commanded position, velocity and acceleration at time `t` (s).
    pub fn sample(&self, t: f64) -> Reference {
        let ramp = Quintic::at(t, self.speed_ramp_time);
        let x = self.speed * Quintic::integral(t, self.speed_ramp_time);
        let (vx, ax) = (self.speed * ramp.value, self.speed * ramp.rate);
        let kw = std::f64::consts::TAU / self.wavelength;
        let (s, c) = (kw * x).sin_cos();
        let y = self.amplitude * s;
        let vy = self.amplitude * kw * c * vx;
        let ay = self.amplitude * kw * (c * ax - kw * s * vx * vx);
        let climb = Quintic::at(t, self.climb_time);
        let o = Vector3::from(self.origin);
        Reference {
            position: o + Vector3::new(x, y, -self.altitude * climb.value),
            velocity: Vector3::new(vx, vy, -self.altitude * climb.rate),
            acceleration: Vector3::new(ax, ay, -self.altitude * climb.accel),
        }
    }
}

/// What the formation's leader is told to fly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LeaderPath {
    /// The chapter's sinusoid.
    Sinusoid(SinusoidPath),
    /// Climb from `origin` to `altitude` with a quintic over `climb_time`, then hold.
    Hover {
        /// Ground position under the hover point, NED, m.
        origin: [f64; 3],
        /// Hover altitude above the origin, m.
        altitude: f64,
        /// Duration of the quintic climb, s.
        climb_time: f64,
    },
}

impl LeaderPath {
    /// The altitude the leader climbs to, m.
    pub fn cruise_altitude(&self) -> f64 {
        match self {
            LeaderPath::Sinusoid(p) => p.altitude,
            LeaderPath::Hover { altitude, .. } => *altitude,
        }
    }

    /// The leader's command at time `t` (s) since the start of the scenario.
    pub fn sample(&self, t: f64) -> Reference {
        match self {
            LeaderPath::Sinusoid(p) => p.sample(t),
            LeaderPath::Hover {
                origin,
                altitude,
                climb_time,
            } => {
                let q = Quintic::at(t, *climb_time);
                Reference {
                    position: Vector3::from(*origin) + Vector3::new(0.0, 0.0, -altitude * q.value),
                    velocity: Vector3::new(0.0, 0.0, -altitude * q.rate),
                    acceleration: Vector3::new(0.0, 0.0, -altitude * q.accel),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cruise_matches_the_chapter_sinusoid() {
        let p = SinusoidPath::default();
        let r = p.sample(5.0);
        assert!((r.position.x - 8.0).abs() < 1e-12); // x = 2t − 2 after the ramp
        assert!((r.position.y - (std::f64::consts::TAU * 0.8).sin()).abs() < 1e-12);
        assert!((r.position.z + 2.0).abs() < 1e-12);
        assert!((r.velocity.x - 2.0).abs() < 1e-12 && r.velocity.z == 0.0);
    }

    #[test]
    fn velocity_and_acceleration_are_the_derivatives_of_position() {
        let p = SinusoidPath::default();
        let h = 1e-5;
        for t in [0.3, 1.1, 1.9, 2.5, 4.2, 7.7] {
            let (a, b, c) = (p.sample(t - h), p.sample(t), p.sample(t + h));
            let v = (c.position - a.position) / (2.0 * h);
            let acc = (c.velocity - a.velocity) / (2.0 * h);
            assert!((v - b.velocity).norm() < 1e-6, "t {t}");
            assert!((acc - b.acceleration).norm() < 1e-5, "t {t}");
        }
    }

    #[test]
    fn the_path_starts_at_rest_on_the_ground() {
        let r = LeaderPath::Sinusoid(SinusoidPath::default()).sample(0.0);
        assert_eq!(r.position, Vector3::zeros());
        assert_eq!(r.velocity, Vector3::zeros());
        assert_eq!(r.acceleration, Vector3::zeros());
    }
}
