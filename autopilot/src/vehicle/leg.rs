//! A leg: a straight move from one point to another, sampled as a consistent position,
//! velocity and acceleration so the controller's shaper passes it through unchanged.
//!
//! The profile along the line is PX4's for automatic flight: from rest, the speed rises with
//! the jerk limited (MPC_JERK_AUTO) and the acceleration limited (MPC_ACC_HOR,
//! MPC_ACC_UP_MAX, MPC_ACC_DOWN_MAX) to the cruise speed (MPC_XY_CRUISE horizontally,
//! MPC_Z_VEL_MAX_UP / _DN vertically), holds it, and comes down the same way to rest at the
//! end: the seven-segment jerk-limited S-curve. A leg too short to reach the cruise speed
//! peaks lower. Each limit applies to its own axis: a line that is both horizontal and
//! vertical is flown as fast as the tighter of the two allows.

use crate::control::Setpoint;
use crate::hal::TimeUs;
use nalgebra::Vector3;

/// What a leg may ask of the vehicle, each bound positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLimits {
    /// Horizontal speed, m/s.
    pub speed_xy: f64,
    /// Climb speed, m/s.
    pub speed_up: f64,
    /// Descent speed, m/s.
    pub speed_down: f64,
    /// Horizontal acceleration, m/s².
    pub accel_xy: f64,
    /// Upward acceleration, m/s².
    pub accel_up: f64,
    /// Downward acceleration, m/s².
    pub accel_down: f64,
    /// Jerk along the line, m/s³.
    pub jerk: f64,
}

/// Smallest bound a limit is taken at, so a zero never stalls a leg.
const LIMIT_FLOOR: f64 = 0.05;

/// One straight move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    from: Vector3<f64>,
    to: Vector3<f64>,
    start: TimeUs,
    /// Length of the line, m.
    length: f64,
    /// Peak speed along the line, m/s.
    speed: f64,
    /// Peak acceleration along the line, m/s².
    accel: f64,
    /// Jerk along the line, m/s³.
    jerk: f64,
    /// Duration of the speed-up (and of the slow-down), s.
    ramp: f64,
    /// Whole duration, s.
    duration: f64,
    /// Heading held along the leg, rad.
    pub yaw: f64,
}

/// The speed-up from rest to `speed` with jerk `jerk` and peak acceleration `accel` at
/// time `t` into it: (distance, speed, acceleration) along the line.
fn ramp_at(t: f64, speed: f64, accel: f64, jerk: f64) -> (f64, f64, f64) {
    let tj = accel / jerk;
    let ramp = speed / accel + tj;
    let tc = (ramp - 2.0 * tj).max(0.0);
    let t = t.clamp(0.0, ramp);
    let (v1, s1) = (jerk * tj * tj / 2.0, jerk * tj.powi(3) / 6.0);
    if t <= tj {
        return (jerk * t.powi(3) / 6.0, jerk * t * t / 2.0, jerk * t);
    }
    if t <= tj + tc {
        let u = t - tj;
        return (s1 + v1 * u + accel * u * u / 2.0, v1 + accel * u, accel);
    }
    let (v2, s2) = (v1 + accel * tc, s1 + v1 * tc + accel * tc * tc / 2.0);
    let u = t - tj - tc;
    (
        s2 + v2 * u + accel * u * u / 2.0 - jerk * u.powi(3) / 6.0,
        v2 + accel * u - jerk * u * u / 2.0,
        accel - jerk * u,
    )
}

impl Leg {
    /// From `from` to `to` starting at `start`, within `limits`.
    pub fn new(
        from: Vector3<f64>,
        to: Vector3<f64>,
        start: TimeUs,
        limits: &LegLimits,
        yaw: f64,
    ) -> Self {
        let d = to - from;
        let length = d.norm();
        let mut leg = Leg {
            from,
            to,
            start,
            length,
            speed: 0.0,
            accel: 0.0,
            jerk: limits.jerk.max(LIMIT_FLOOR),
            ramp: 0.0,
            duration: 0.0,
            yaw,
        };
        if length < 1e-9 {
            return leg;
        }
        // the share of the line along each axis bounds the speed and acceleration along it
        let (h, v) = (d.xy().norm() / length, d.z.abs() / length);
        // the slow-down of a climb accelerates downwards and that of a descent upwards: the
        // symmetric profile keeps to the tighter vertical bound both ways
        let speed_z = if d.z < 0.0 {
            limits.speed_up
        } else {
            limits.speed_down
        };
        let accel_z = limits.accel_up.min(limits.accel_down);
        let bound = |xy: f64, z: f64| {
            let a = if h > 1e-9 {
                xy.max(LIMIT_FLOOR) / h
            } else {
                f64::INFINITY
            };
            let b = if v > 1e-9 {
                z.max(LIMIT_FLOOR) / v
            } else {
                f64::INFINITY
            };
            a.min(b)
        };
        let (mut speed, mut accel) = (
            bound(limits.speed_xy, speed_z),
            bound(limits.accel_xy, accel_z),
        );
        let j = leg.jerk;
        // the peak acceleration is only reached if the speed-up lasts long enough
        if speed < accel * accel / j {
            accel = (speed * j).sqrt();
        }
        // speeding up and slowing down each cover speed · ramp / 2: too long a line for
        // them, and the peak speed is what fits
        let ramp_len = |s: f64, a: f64| s * (s / a + a / j);
        if ramp_len(speed, accel) > length {
            let full = accel / 2.0
                * (-accel / j + (accel * accel / (j * j) + 4.0 * length / accel).sqrt());
            if full >= accel * accel / j {
                speed = full;
            } else {
                speed = (length * length * j / 4.0).cbrt();
                accel = (speed * j).sqrt();
            }
        }
        leg.speed = speed;
        leg.accel = accel;
        leg.ramp = speed / accel + accel / j;
        leg.duration = 2.0 * leg.ramp + (length - ramp_len(speed, accel)).max(0.0) / speed;
        leg
    }

    /// Standing still at `at`.
    pub fn hold(at: Vector3<f64>, yaw: f64) -> Self {
        Leg {
            from: at,
            to: at,
            start: TimeUs::ZERO,
            length: 0.0,
            speed: 0.0,
            accel: 0.0,
            jerk: 1.0,
            ramp: 0.0,
            duration: 0.0,
            yaw,
        }
    }

    /// Where the leg ends.
    pub fn end(&self) -> Vector3<f64> {
        self.to
    }

    /// The peak speed along the line, m/s.
    pub fn peak_speed(&self) -> f64 {
        self.speed
    }

    /// The leg's whole duration, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// When the leg's profile finishes.
    pub fn end_time(&self) -> TimeUs {
        self.start + TimeUs::from_secs_f64(self.duration)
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
        let (s, v, a) = if self.length < 1e-9 || t >= self.duration {
            (self.length, 0.0, 0.0)
        } else if t < self.ramp {
            ramp_at(t, self.speed, self.accel, self.jerk)
        } else if t <= self.duration - self.ramp {
            let s0 = self.speed * self.ramp / 2.0;
            (s0 + self.speed * (t - self.ramp), self.speed, 0.0)
        } else {
            let (s, v, a) = ramp_at(self.duration - t, self.speed, self.accel, self.jerk);
            (self.length - s, v, -a)
        };
        let u = if self.length < 1e-9 {
            Vector3::zeros()
        } else {
            (self.to - self.from) / self.length
        };
        Setpoint {
            position: if t >= self.duration {
                self.to
            } else {
                self.from + s * u
            },
            velocity: v * u,
            acceleration: a * u,
            yaw: self.yaw,
        }
    }
}

/// PX4's defaults (MPC_XY_CRUISE, MPC_Z_VEL_MAX_UP/DN, MPC_ACC_HOR, MPC_ACC_UP_MAX,
/// MPC_ACC_DOWN_MAX, MPC_JERK_AUTO), for the tests of every guidance that flies legs.
#[cfg(test)]
pub(crate) const PX4_LIMITS: LegLimits = LegLimits {
    speed_xy: 5.0,
    speed_up: 3.0,
    speed_down: 1.5,
    accel_xy: 3.0,
    accel_up: 4.0,
    accel_down: 3.0,
    jerk: 4.0,
};

#[cfg(test)]
mod tests {
    use super::*;

    const PX4: LegLimits = PX4_LIMITS;

    /// Peak horizontal and vertical speed, acceleration and jerk of `leg` sampled each ms,
    /// with the longest time spent at (within 1 % of) the peak horizontal speed.
    fn peaks(leg: &Leg) -> ([f64; 5], f64) {
        let mut p = [0.0_f64; 5];
        let mut last_a: Option<Vector3<f64>> = None;
        let mut cruise = 0.0;
        let n = (leg.duration() * 1000.0) as u64 + 2000;
        for k in 0..n {
            let sp = leg.sample(TimeUs(k * 1000));
            p[0] = p[0].max(sp.velocity.xy().norm());
            p[1] = p[1].max(sp.velocity.z.abs());
            p[2] = p[2].max(sp.acceleration.xy().norm());
            p[3] = p[3].max(sp.acceleration.z.abs());
            if let Some(a) = last_a {
                p[4] = p[4].max((sp.acceleration - a).norm() / 1e-3);
            }
            last_a = Some(sp.acceleration);
            if sp.velocity.xy().norm() > 0.99 * leg.peak_speed() * (1.0 - 1e-12) {
                cruise += 1e-3;
            }
        }
        (p, cruise)
    }

    #[test]
    fn a_long_leg_cruises_at_the_cruise_speed_within_the_acceleration_and_jerk_limits() {
        // 200 m north, 20 m up: the horizontal limit binds (0.5 m/s of climb at 5 m/s)
        let leg = Leg::new(
            Vector3::zeros(),
            Vector3::new(200.0, 0.0, -20.0),
            TimeUs::ZERO,
            &PX4,
            0.0,
        );
        let (p, cruise) = peaks(&leg);
        assert!((p[0] - 5.0).abs() < 1e-6, "{p:?}");
        assert!(p[1] <= 0.5 + 1e-6 && p[2] <= 3.0 + 1e-6, "{p:?}");
        assert!(p[4] <= 4.0 * 1.01 + 1e-6, "jerk {p:?}");
        // along the 200.998 m line the limits are 5.025 m/s and 3.015 m/s² (5 and 3 across
        // the ground); speeding up and slowing down add speed/a + a/j to length/speed
        let (l, k) = (200.998_f64, 200.998 / 200.0);
        let expected = l / (5.0 * k) + 5.0 / 3.0 + 3.0 * k / 4.0;
        assert!(
            (leg.duration() - expected).abs() < 1e-3,
            "{} {expected}",
            leg.duration()
        );
        assert!(cruise > 35.0, "{cruise} s at cruise");
        let end = leg.sample(TimeUs::from_secs_f64(leg.duration() + 1.0));
        assert_eq!(end.position, leg.end());
        assert_eq!(end.velocity, Vector3::zeros());
    }

    #[test]
    fn vertical_legs_use_the_climb_and_descent_limits_and_short_legs_peak_lower() {
        let up = Leg::new(
            Vector3::zeros(),
            Vector3::new(0.0, 0.0, -30.0),
            TimeUs::ZERO,
            &PX4,
            0.0,
        );
        let (p, _) = peaks(&up);
        assert!(
            (p[1] - 3.0).abs() < 1e-6 && p[3] <= 4.0 + 1e-6 && p[0] < 1e-9,
            "{p:?}"
        );
        let down = Leg::new(
            Vector3::zeros(),
            Vector3::new(0.0, 0.0, 30.0),
            TimeUs::ZERO,
            &PX4,
            0.0,
        );
        let (p, _) = peaks(&down);
        assert!((p[1] - 1.5).abs() < 1e-6 && p[3] <= 3.0 + 1e-6, "{p:?}");
        // 1 m cannot reach 5 m/s: the peak is (L²j/4)^⅓ = 1 m/s, and the leg still ends at rest
        let short = Leg::new(
            Vector3::zeros(),
            Vector3::new(1.0, 0.0, 0.0),
            TimeUs(5_000_000),
            &PX4,
            0.0,
        );
        assert!(
            (short.peak_speed() - 1.0).abs() < 1e-9,
            "{}",
            short.peak_speed()
        );
        let mid = short.sample(TimeUs::from_secs_f64(5.0 + short.duration() / 2.0));
        assert!((mid.position.x - 0.5).abs() < 1e-9 && (mid.velocity.x - 1.0).abs() < 1e-9);
        assert!(
            short.done(TimeUs::from_secs_f64(5.0 + short.duration()))
                && !short.done(TimeUs(5_500_000))
        );
        let hold = Leg::hold(Vector3::new(1.0, 2.0, -3.0), 0.5);
        assert_eq!(
            hold.sample(TimeUs(7)).position,
            Vector3::new(1.0, 2.0, -3.0)
        );
        assert!(hold.done(TimeUs::ZERO));
    }

    #[test]
    fn the_profile_is_continuous_in_position_speed_and_acceleration() {
        let leg = Leg::new(
            Vector3::zeros(),
            Vector3::new(30.0, 40.0, -5.0),
            TimeUs::ZERO,
            &PX4,
            0.0,
        );
        let mut prev = leg.sample(TimeUs::ZERO);
        for k in 1..(leg.duration() * 1000.0) as u64 + 100 {
            let sp = leg.sample(TimeUs(k * 1000));
            // along the line: 5.03 m/s, 3.02 m/s² and 4 m/s³ (5 and 3 horizontally)
            assert!((sp.position - prev.position).norm() <= 5.03e-3, "{k}");
            assert!((sp.velocity - prev.velocity).norm() <= 3.02e-3, "{k}");
            assert!(
                (sp.acceleration - prev.acceleration).norm() <= 4.0e-3 + 1e-9,
                "{k}"
            );
            // the velocity is the position's rate
            let fd = (sp.position - prev.position) / 1e-3;
            assert!(
                (fd - (sp.velocity + prev.velocity) / 2.0).norm() < 1e-3,
                "{k}"
            );
            prev = sp;
        }
    }
}
