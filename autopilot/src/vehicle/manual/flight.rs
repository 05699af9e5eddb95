//! What PX4's Position and Altitude modes make of the sticks, as a trajectory the cascade
//! tracks: position, velocity and acceleration fed forward, each step's from the last, so
//! the controller never sees a jump.
//!
//! Position (PX4's default MPC_POS_MODE 4, "acceleration based"): the pitch/roll sticks, in
//! the heading frame, ask for an acceleration of up to 2·MPC_ACC_HOR, rising at MPC_JERK_MAX,
//! against a virtual drag that settles the speed at stick × MPC_VEL_MANUAL and, with the
//! sticks centred, brakes harder (PX4's brake boost) down to a stop, where the position is
//! held. Altitude: the sticks tilt the vehicle by up to MPC_MAN_TILT_MAX, an acceleration of
//! g·tan(tilt), the same virtual drag settling a full tilt at MPC_VEL_MANUAL, without the
//! brake: released sticks coast down slowly and no position is locked.
//!
//! In both, the throttle stick is the climb rate (MPC_Z_VEL_MAX_UP above the centre,
//! MPC_Z_VEL_MAX_DN below, slowed near the ground to the landing speeds as PX4's ground
//! slowdown does), ramped at MPC_ACC_UP_MAX / MPC_ACC_DOWN_MAX, and the yaw stick
//! the heading rate (MPC_MAN_Y_MAX); centred, altitude and heading are held. Each stick
//! passes through MPC_HOLD_DZ's deadzone and its MPC_*_EXPO curve first.

use super::Sticks;
use super::shaping::expo_deadzone;
use crate::control::Setpoint;
use crate::vehicle::guidance::{LAND_LEAD_MAX, TOUCHDOWN_LEAD, TOUCHDOWN_SINK, TOUCHDOWN_TIME};
use nalgebra::{Vector2, Vector3};

/// The setpoint runs at most this far ahead of the vehicle horizontally, m: a vehicle held
/// back (by wind, or at its tilt limit) does not fly back to a point far ahead when the
/// sticks are released.
const LEASH_XY: f64 = 1.5;
/// ... and at most this far above it, m.
const LEASH_UP: f64 = 1.0;
/// ... and at most as far below it as a landing's setpoint, m: on the ground a full-down
/// stick digs no deeper, and touchdown is detected as a landing's is.
const LEASH_DOWN: f64 = LAND_LEAD_MAX;
/// Within this of the ground, m, a vehicle not asked to climb and not moving vertically has
/// landed (PX4's land detector: sitting in a stick mode with the throttle at or below the
/// centre).
const GROUND_BAND: f64 = 0.15;
/// Time constant of PX4's brake boost filter, s.
const BRAKE_TAU: f64 = 0.8;
/// Smallest velocity counted as moving, m/s.
const STILL: f64 = 1e-3;

/// The manual-flight parameters, read from the vehicle's settings each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManualLimits {
    /// MPC_VEL_MANUAL, m/s.
    pub vel_manual: f64,
    /// MPC_ACC_HOR, m/s².
    pub acc_hor: f64,
    /// MPC_JERK_MAX, m/s³.
    pub jerk_max: f64,
    /// MPC_MAN_TILT_MAX, rad.
    pub tilt_max: f64,
    /// MPC_Z_VEL_MAX_UP and MPC_Z_VEL_MAX_DN, m/s.
    pub climb: f64,
    /// See `climb`.
    pub descent: f64,
    /// MPC_ACC_UP_MAX and MPC_ACC_DOWN_MAX, m/s².
    pub acc_up: f64,
    /// See `acc_up`.
    pub acc_down: f64,
    /// MPC_MAN_Y_MAX, rad/s.
    pub yaw_rate_max: f64,
    /// MPC_HOLD_DZ.
    pub deadzone: f64,
    /// MPC_XY_MAN_EXPO, MPC_Z_MAN_EXPO, MPC_YAW_EXPO.
    pub expo_xy: f64,
    /// See `expo_xy`.
    pub expo_z: f64,
    /// See `expo_xy`.
    pub expo_yaw: f64,
    /// Gravity, m/s².
    pub gravity: f64,
    /// World z (NED, m) of the ground under the vehicle: home's height, the ground being flat
    /// (as the landing's speeds take it).
    pub ground: f64,
}

impl ManualLimits {
    /// The climb rate (NED, negative up) the throttle stick asks for, m/s.
    pub fn climb_rate(&self, s: &Sticks) -> f64 {
        let t = expo_deadzone(s.throttle, self.expo_z, self.deadzone);
        if t >= 0.0 {
            -t * self.climb
        } else {
            -t * self.descent
        }
    }

    /// The horizontal sticks after deadzone and curve, at most unit length, rotated from
    /// the heading `yaw` into north/east.
    fn sticks_ne(&self, s: &Sticks, yaw: f64) -> Vector2<f64> {
        let f = |x| expo_deadzone(x, self.expo_xy, self.deadzone);
        let mut v = Vector2::new(f(s.pitch), f(s.roll));
        if v.norm() > 1.0 {
            v /= v.norm();
        }
        let (sn, cs) = yaw.sin_cos();
        Vector2::new(cs * v.x - sn * v.y, sn * v.x + cs * v.y)
    }
}

/// Which of PX4's stick modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StickMode {
    /// Position: sticks are velocities, released they hold position.
    Position,
    /// Altitude: sticks are tilts, released they only level the vehicle.
    Altitude,
}

/// The trajectory the sticks fly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManualFlight {
    mode: StickMode,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    /// The stick's acceleration after the jerk limit (before the drag), m/s².
    stick_accel: Vector2<f64>,
    accel: Vector3<f64>,
    yaw: f64,
    brake: f64,
    slow_for: f64,
}

impl ManualFlight {
    /// Starts at the setpoint the vehicle flew last (position, velocity, heading).
    pub fn new(mode: StickMode, position: Vector3<f64>, velocity: Vector3<f64>, yaw: f64) -> Self {
        ManualFlight {
            mode,
            position,
            velocity,
            stick_accel: Vector2::zeros(),
            accel: Vector3::zeros(),
            yaw,
            brake: 1.0,
            slow_for: 0.0,
        }
    }

    /// Whether the vehicle has been sitting on the ground under a descent command for
    /// PX4's touchdown time.
    pub fn landed(&self) -> bool {
        self.slow_for >= TOUCHDOWN_TIME
    }

    /// One step of `dt` s with sticks `s`, the vehicle at `here` moving at `vel`.
    pub fn step(
        &mut self,
        s: &Sticks,
        l: &ManualLimits,
        here: Vector3<f64>,
        vel: Vector3<f64>,
        dt: f64,
    ) -> Setpoint {
        self.horizontal(s, l, dt);
        self.vertical(s, l, dt);
        let rate = expo_deadzone(s.yaw, l.expo_yaw, l.deadzone) * l.yaw_rate_max;
        self.yaw = wrap(self.yaw + rate * dt);
        // the leash: the setpoint never runs far from the vehicle
        let ahead = self.position.xy() - here.xy();
        if ahead.norm() > LEASH_XY {
            let p = here.xy() + ahead * (LEASH_XY / ahead.norm());
            self.position.x = p.x;
            self.position.y = p.y;
        }
        self.position.z = self
            .position
            .z
            .clamp(here.z - LEASH_UP, here.z + LEASH_DOWN);
        let sinking = self.velocity.z > 0.0 && self.position.z > here.z + TOUCHDOWN_LEAD;
        let resting = here.z > l.ground - GROUND_BAND
            && self.velocity.z >= 0.0
            && vel.z.abs() < TOUCHDOWN_SINK;
        self.slow_for = if (sinking && vel.z < TOUCHDOWN_SINK) || resting {
            self.slow_for + dt
        } else {
            0.0
        };
        Setpoint {
            position: self.position,
            velocity: self.velocity,
            acceleration: self.accel,
            yaw: self.yaw,
        }
    }

    fn horizontal(&mut self, s: &Sticks, l: &ManualLimits, dt: f64) {
        let stick = l.sticks_ne(s, self.yaw);
        let centred = stick.norm_squared() < f64::EPSILON;
        let tilt_acc = l.gravity * l.tilt_max.tan();
        let vel_max = l.vel_manual.max(0.1);
        let (target, full) = match self.mode {
            StickMode::Position => (stick * 2.0 * l.acc_hor, 2.0 * l.acc_hor),
            StickMode::Altitude => {
                // the tilt the stick asks for, as an acceleration
                let n = stick.norm();
                let a = if n > 0.0 {
                    stick * (l.gravity * (n * l.tilt_max).tan() / n)
                } else {
                    Vector2::zeros()
                };
                (a, tilt_acc)
            }
        };
        let step = l.jerk_max * dt;
        for i in 0..2 {
            let d = (target[i] - self.stick_accel[i]).clamp(-step, step);
            self.stick_accel[i] += d;
        }
        // PX4's brake boost: released sticks (Position) brake up to sqrt(MPC_VEL_MANUAL) harder
        let boost = if centred && self.mode == StickMode::Position {
            vel_max.sqrt().max(2.0)
        } else {
            1.0
        };
        self.brake += (boost - self.brake) * dt / (BRAKE_TAU + dt);
        let v = self.velocity.xy();
        let speed = v.norm();
        let boosted = if speed < 1.0 { speed.sqrt() } else { speed };
        let mut drag = if speed > 0.0 {
            v * (full / vel_max * self.brake * boosted / speed)
        } else {
            Vector2::zeros()
        };
        let mut v = v;
        if self.stick_accel.norm_squared() < f64::EPSILON
            && v.norm_squared() < drag.norm_squared() * dt * dt
        {
            drag = Vector2::zeros();
            v = Vector2::zeros();
        }
        let mut a = self.stick_accel - drag;
        if a.norm() > tilt_acc {
            a *= tilt_acc / a.norm();
        }
        v += a * dt;
        if v.norm() < STILL && centred {
            v = Vector2::zeros();
        }
        self.velocity.x = v.x;
        self.velocity.y = v.y;
        self.accel.x = a.x;
        self.accel.y = a.y;
        self.position.x += v.x * dt;
        self.position.y += v.y * dt;
    }

    fn vertical(&mut self, s: &Sticks, l: &ManualLimits, dt: f64) {
        let target = l.climb_rate(s);
        let vz = self.velocity.z;
        // accelerating upwards (vz falling) is limited by MPC_ACC_UP_MAX, downwards by _DOWN
        let up = target < vz;
        let lim = if up { l.acc_up } else { l.acc_down } * dt;
        let new = vz + (target - vz).clamp(-lim, lim);
        self.accel.z = (new - vz) / dt;
        self.velocity.z = new;
        self.position.z += new * dt;
    }
}

/// An angle in -π..π.
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn limits() -> ManualLimits {
        ManualLimits {
            vel_manual: 10.0,
            acc_hor: 3.0,
            jerk_max: 8.0,
            tilt_max: 20_f64.to_radians(),
            climb: 3.0,
            descent: 1.5,
            acc_up: 4.0,
            acc_down: 3.0,
            yaw_rate_max: 150_f64.to_radians(),
            deadzone: 0.1,
            expo_xy: 0.6,
            expo_z: 0.6,
            expo_yaw: 0.6,
            gravity: 9.81,
            ground: f64::INFINITY,
        }
    }

    /// Flies `secs` s of sticks `s` with a vehicle that is where its setpoint is.
    fn fly(m: &mut ManualFlight, s: Sticks, l: &ManualLimits, secs: f64) -> Setpoint {
        let dt = 0.004;
        let mut sp = Setpoint::default();
        for _ in 0..(secs / dt).round() as usize {
            let (p, v) = (m.position, m.velocity);
            sp = m.step(&s, l, p, v, dt);
        }
        sp
    }

    #[test]
    fn position_sticks_settle_at_their_share_of_mpc_vel_manual_then_stop_and_hold() {
        let l = ManualLimits {
            expo_xy: 0.0,
            deadzone: 0.0,
            ..limits()
        };
        let half = Sticks {
            pitch: 0.5,
            ..Sticks::CENTRED
        };
        let mut m = ManualFlight::new(StickMode::Position, Vector3::zeros(), Vector3::zeros(), 0.0);
        let sp = fly(&mut m, half, &l, 15.0);
        assert!((sp.velocity.x - 5.0).abs() < 0.05, "{:?}", sp.velocity);
        assert!(sp.velocity.y.abs() < 1e-9 && sp.acceleration.x.abs() < 0.05);
        // heading east: forward is east
        let mut e = ManualFlight::new(
            StickMode::Position,
            Vector3::zeros(),
            Vector3::zeros(),
            std::f64::consts::FRAC_PI_2,
        );
        let sp = fly(&mut e, half, &l, 15.0);
        assert!((sp.velocity.y - 5.0).abs() < 0.05 && sp.velocity.x.abs() < 1e-6);
        // released: a stop within a few seconds, then the position stays
        let stop = fly(&mut m, Sticks::CENTRED, &l, 8.0);
        assert_eq!(stop.velocity.xy(), Vector2::zeros());
        let later = fly(&mut m, Sticks::CENTRED, &l, 5.0);
        assert_eq!(later.position, stop.position);
        // the acceleration stays within the tilt limit and the jerk within MPC_JERK_MAX
        let mut j = ManualFlight::new(StickMode::Position, Vector3::zeros(), Vector3::zeros(), 0.0);
        let full = Sticks {
            pitch: 1.0,
            ..Sticks::CENTRED
        };
        // 0.25 s at 8 m/s³ is 2 m/s² of stick, less the drag of the speed gained
        let a = fly(&mut j, full, &l, 0.25).acceleration.x;
        assert!(a <= 2.0 + 1e-9 && a > 1.5, "jerk-limited: {a}");
        let a = fly(&mut j, full, &l, 1.0).acceleration.x;
        assert!(a <= 9.81 * 20_f64.to_radians().tan() + 1e-9, "{a}");
    }

    #[test]
    fn px4_default_curve_makes_half_a_stick_23_percent() {
        let mut m = ManualFlight::new(StickMode::Position, Vector3::zeros(), Vector3::zeros(), 0.0);
        let half = Sticks {
            pitch: 0.5,
            ..Sticks::CENTRED
        };
        let sp = fly(&mut m, half, &limits(), 20.0);
        assert!((sp.velocity.x - 2.304).abs() < 0.05, "{:?}", sp.velocity);
    }

    #[test]
    fn throttle_is_the_climb_rate_and_centred_holds_the_altitude() {
        let l = limits();
        let up = Sticks {
            throttle: 1.0,
            ..Sticks::CENTRED
        };
        let down = Sticks {
            throttle: -1.0,
            ..Sticks::CENTRED
        };
        assert_eq!(l.climb_rate(&up), -3.0);
        assert_eq!(l.climb_rate(&down), 1.5);
        assert_eq!(
            l.climb_rate(&Sticks {
                throttle: 0.05,
                ..Sticks::CENTRED
            }),
            0.0
        );
        let mut m = ManualFlight::new(StickMode::Altitude, Vector3::zeros(), Vector3::zeros(), 0.0);
        let sp = fly(&mut m, up, &l, 3.0);
        assert!((sp.velocity.z + 3.0).abs() < 1e-9);
        let held = fly(&mut m, Sticks::CENTRED, &l, 2.0);
        assert_eq!(held.velocity.z, 0.0);
        assert_eq!(
            fly(&mut m, Sticks::CENTRED, &l, 2.0).position.z,
            held.position.z
        );
    }

    #[test]
    fn altitude_sticks_tilt_and_released_coast_without_holding_position() {
        let l = limits();
        let full = Sticks {
            roll: 1.0,
            ..Sticks::CENTRED
        };
        let mut m = ManualFlight::new(StickMode::Altitude, Vector3::zeros(), Vector3::zeros(), 0.0);
        let a = fly(&mut m, full, &l, 1.2).acceleration.y;
        assert!(
            a <= 9.81 * 20_f64.to_radians().tan() + 1e-9 && a > 2.0,
            "{a}"
        );
        let sp = fly(&mut m, full, &l, 30.0);
        assert!((sp.velocity.y - 10.0).abs() < 0.1, "{:?}", sp.velocity);
        let coast = fly(&mut m, Sticks::CENTRED, &l, 1.0);
        assert!(coast.velocity.y > 5.0, "no brake: {:?}", coast.velocity);
    }

    #[test]
    fn yaw_stick_turns_at_mpc_man_y_max_and_the_leash_holds() {
        let l = limits();
        let mut m = ManualFlight::new(StickMode::Position, Vector3::zeros(), Vector3::zeros(), 0.0);
        let turn = Sticks {
            yaw: 1.0,
            ..Sticks::CENTRED
        };
        let sp = m.step(&turn, &l, Vector3::zeros(), Vector3::zeros(), 0.1);
        assert!((sp.yaw - 15_f64.to_radians()).abs() < 1e-9);
        let full = Sticks {
            pitch: 1.0,
            throttle: -1.0,
            ..Sticks::CENTRED
        };
        for _ in 0..2000 {
            m.step(&full, &l, Vector3::zeros(), Vector3::zeros(), 0.004);
        }
        assert!(m.position.xy().norm() <= LEASH_XY + 1e-9);
        assert!(m.position.z <= LEASH_DOWN + 1e-9);
        assert!(m.landed(), "a descent against the ground is a touchdown");
    }

    #[test]
    fn resting_on_the_ground_without_a_climb_is_landed_and_a_climb_is_not() {
        let l = ManualLimits {
            ground: 0.0,
            ..limits()
        };
        let mut m = ManualFlight::new(StickMode::Position, Vector3::zeros(), Vector3::zeros(), 0.0);
        fly(&mut m, Sticks::CENTRED, &l, 0.4);
        assert!(!m.landed(), "0.4 s is not yet PX4's touchdown time");
        fly(&mut m, Sticks::CENTRED, &l, 0.12);
        assert!(m.landed());
        let up = Sticks {
            throttle: 0.8,
            ..Sticks::CENTRED
        };
        let mut c = ManualFlight::new(StickMode::Position, Vector3::zeros(), Vector3::zeros(), 0.0);
        fly(&mut c, up, &l, 2.0);
        assert!(!c.landed(), "asked to climb");
    }
}
