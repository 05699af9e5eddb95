//! What PX4's Stabilized, Manual and Acro modes make of the sticks: an attitude (or body
//! rates) and a collective thrust, below the translation loop; nothing holds the position or
//! the altitude.
//!
//! Stabilized (and Manual, which a multicopter flies as Stabilized), as PX4's
//! `generate_attitude_setpoint`: the roll and pitch sticks together are one tilt, in the
//! direction they point and of their deflection times MPC_MAN_TILT_MAX (half a roll stick
//! is half the tilt; no deadzone, no curve); the yaw stick turns the heading at up to
//! MPC_MAN_Y_MAX, only while the throttle is off the bottom; the throttle is PX4's throttle
//! curve. Acro: the sticks are body rates (see [`super::acro`]) and the throttle stick the
//! collective itself.

use super::Sticks;
use super::acro::AcroRates;
use super::throttle::ThrottleCurve;
use crate::control::geometry::wrap_pi as wrap;
use crate::control::{AttitudeCommand, Orientation};
use crate::vehicle::guidance::{TOUCHDOWN_SINK, TOUCHDOWN_TIME};
use nalgebra::{UnitQuaternion, Vector2, Vector3};

/// Within this of the ground, m, a slow vehicle on a low thrust has landed (as in the
/// other stick modes).
const GROUND_BAND: f64 = 0.15;
/// A throttle stick below this resets the heading setpoint to the heading (PX4: the stick at
/// the bottom is the arming gesture's, or the vehicle is on the ground).
const YAW_RESET_THROTTLE: f64 = -0.9;
/// The heading setpoint turns only with the throttle stick above this (PX4: in the air).
const YAW_TURN_THROTTLE: f64 = -0.85;
/// The heading setpoint runs at most this far ahead of the heading, rad: the X-4 turns at
/// about 34°/s (its yaw authority is 28 times weaker than roll's), well below a full stick's
/// MPC_MAN_Y_MAX, and a setpoint far ahead would keep it turning after the stick is
/// released.
const YAW_LEASH: f64 = 0.35;

/// The parameters of the attitude stick modes, read from the vehicle's settings each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeLimits {
    /// MPC_MAN_TILT_MAX, rad.
    pub tilt_max: f64,
    /// MPC_MAN_Y_MAX, rad/s.
    pub yaw_rate_max: f64,
    /// MPC_THR_CURVE, MPC_MANTHR_MIN, MPC_THR_HOVER, MPC_THR_MAX.
    pub throttle: ThrottleCurve,
    /// MC_ACRO_*.
    pub acro: AcroRates,
}

/// Which attitude stick mode flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttitudeMode {
    /// Stabilized (and Manual): sticks are a tilt and a heading rate.
    Stabilized,
    /// Acro: sticks are body rates.
    Acro,
}

impl AttitudeMode {
    /// The attitude stick mode a flight mode flies (Acro, or else Stabilized: Manual is
    /// flown as Stabilized).
    pub fn of(mode: crate::vehicle::FlightMode) -> Self {
        if mode == crate::vehicle::FlightMode::Acro {
            AttitudeMode::Acro
        } else {
            AttitudeMode::Stabilized
        }
    }
}

/// The attitude stick flight: its mode, the heading setpoint Stabilized turns, and how long
/// the vehicle has looked landed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeFlight {
    mode: AttitudeMode,
    /// The heading the yaw stick has turned to (Stabilized), rad.
    yaw: f64,
    /// How long the vehicle has rested on the ground with a low thrust, s.
    resting: f64,
}

impl AttitudeFlight {
    /// Starts at the vehicle's heading `heading` (rad).
    pub fn new(mode: AttitudeMode, heading: f64) -> Self {
        AttitudeFlight {
            mode,
            yaw: heading,
            resting: 0.0,
        }
    }

    /// The collective thrust sticks `s` ask for in this mode, normalised.
    pub fn thrust(&self, s: &Sticks, l: &AttitudeLimits) -> f64 {
        match self.mode {
            AttitudeMode::Stabilized => l.throttle.stabilized(s.throttle),
            AttitudeMode::Acro => ThrottleCurve::acro(s.throttle),
        }
    }

    /// One step of `dt` s with sticks `s`, the vehicle heading `heading` (rad).
    pub fn step(
        &mut self,
        s: &Sticks,
        l: &AttitudeLimits,
        heading: f64,
        dt: f64,
    ) -> AttitudeCommand {
        let orientation = match self.mode {
            AttitudeMode::Acro => Orientation::Rates(l.acro.rates(s)),
            AttitudeMode::Stabilized => {
                if s.throttle < YAW_RESET_THROTTLE {
                    self.yaw = heading;
                } else if s.throttle > YAW_TURN_THROTTLE {
                    self.yaw += s.yaw.clamp(-1.0, 1.0) * l.yaw_rate_max * dt;
                }
                let ahead = wrap(self.yaw - heading).clamp(-YAW_LEASH, YAW_LEASH);
                self.yaw = wrap(heading + ahead);
                Orientation::Attitude(tilted(s, l.tilt_max, self.yaw))
            }
        };
        AttitudeCommand {
            orientation,
            thrust: self.thrust(s, l),
        }
    }

    /// PX4's land detector in a manual-throttle mode: the vehicle within `GROUND_BAND` of
    /// the ground (`height` above it, m), slower than `TOUCHDOWN_SINK` (`speed`, m/s), on a
    /// low thrust `thrust`, for `TOUCHDOWN_TIME`; true once it has landed.
    pub fn landed(
        &mut self,
        height: f64,
        speed: f64,
        thrust: f64,
        l: &AttitudeLimits,
        dt: f64,
    ) -> bool {
        let resting = height < GROUND_BAND && speed < TOUCHDOWN_SINK && l.throttle.low(thrust);
        self.resting = if resting { self.resting + dt } else { 0.0 };
        self.resting >= TOUCHDOWN_TIME
    }
}

/// PX4's Stabilized attitude: the tilt the roll and pitch sticks ask for (an axis-angle
/// rotation, at most `tilt_max`) at heading `yaw`, the heading corrected by the yaw the
/// axis-angle rotation itself carries.
fn tilted(s: &Sticks, tilt_max: f64, yaw: f64) -> UnitQuaternion<f64> {
    let mut v = Vector2::new(s.roll * tilt_max, -s.pitch * tilt_max);
    if v.norm() > tilt_max {
        v *= tilt_max / v.norm();
    }
    let rp = UnitQuaternion::from_scaled_axis(Vector3::new(v.x, v.y, 0.0));
    let (roll, pitch, extra) = rp.euler_angles();
    UnitQuaternion::from_euler_angles(roll, pitch, yaw + extra)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> AttitudeLimits {
        AttitudeLimits {
            tilt_max: 20_f64.to_radians(),
            yaw_rate_max: 150_f64.to_radians(),
            throttle: ThrottleCurve {
                curve: 0,
                min: 0.08,
                hover: 0.441,
                max: 1.0,
            },
            acro: AcroRates {
                max: Vector3::new(100.0, 100.0, 30.0).map(f64::to_radians),
                expo: 0.69,
                expo_yaw: 0.69,
                superexpo: 0.7,
                superexpo_yaw: 0.7,
            },
        }
    }

    fn stick(roll: f64, pitch: f64, throttle: f64, yaw: f64) -> Sticks {
        Sticks {
            pitch,
            roll,
            throttle,
            yaw,
        }
    }

    fn attitude(c: &AttitudeCommand) -> (f64, f64, f64) {
        let Orientation::Attitude(q) = c.orientation else {
            panic!("{c:?}")
        };
        q.euler_angles()
    }

    #[test]
    fn half_a_roll_stick_is_half_mpc_man_tilt_max_and_forward_pitches_down() {
        let l = limits();
        let mut f = AttitudeFlight::new(AttitudeMode::Stabilized, 0.3);
        let c = f.step(&stick(0.5, 0.0, 0.0, 0.0), &l, 0.3, 0.004);
        let (r, p, y) = attitude(&c);
        assert!((r - 10_f64.to_radians()).abs() < 1e-9, "{r}");
        assert!(p.abs() < 1e-9 && (y - 0.3).abs() < 1e-9);
        assert!((c.thrust - 0.441).abs() < 1e-12, "centred throttle hovers");
        let c = f.step(&stick(0.0, 1.0, -1.0, 0.0), &l, 0.3, 0.004);
        let (_, p, _) = attitude(&c);
        assert!((p + 20_f64.to_radians()).abs() < 1e-9, "{p}");
        assert!((c.thrust - 0.08).abs() < 1e-12, "bottom is MPC_MANTHR_MIN");
        // both sticks full: one tilt of MPC_MAN_TILT_MAX, not more
        let Orientation::Attitude(q) = f
            .step(&stick(1.0, 1.0, 1.0, 0.0), &l, 0.3, 0.004)
            .orientation
        else {
            panic!()
        };
        let up = q * Vector3::z();
        assert!((up.z.acos() - 20_f64.to_radians()).abs() < 1e-9);
    }

    #[test]
    fn the_yaw_stick_turns_the_heading_in_the_air_only_and_within_the_leash() {
        let l = limits();
        let mut f = AttitudeFlight::new(AttitudeMode::Stabilized, 0.0);
        f.step(&stick(0.0, 0.0, 0.0, 0.5), &l, 0.0, 0.1);
        assert!((f.yaw - 0.5 * 15_f64.to_radians()).abs() < 1e-12);
        for _ in 0..100 {
            f.step(&stick(0.0, 0.0, 0.0, 1.0), &l, 0.0, 0.1);
        }
        assert!((f.yaw - YAW_LEASH).abs() < 1e-12);
        // throttle at the bottom: the setpoint is the heading
        f.step(&stick(0.0, 0.0, -1.0, 1.0), &l, -0.2, 0.1);
        assert!((f.yaw + 0.2).abs() < 1e-12);
    }

    #[test]
    fn acro_sticks_are_body_rates_and_the_throttle_the_collective() {
        let l = limits();
        let mut f = AttitudeFlight::new(AttitudeMode::Acro, 0.0);
        let c = f.step(&stick(1.0, -1.0, 0.0, 0.0), &l, 0.0, 0.004);
        let Orientation::Rates(w) = c.orientation else {
            panic!()
        };
        assert!((w - Vector3::new(100.0, 100.0, 0.0).map(f64::to_radians)).norm() < 1e-12);
        assert_eq!(c.thrust, 0.5);
        let c = f.step(&Sticks::CENTRED, &l, 0.0, 0.004);
        assert_eq!(c.orientation, Orientation::Rates(Vector3::zeros()));
    }

    #[test]
    fn resting_on_the_ground_on_a_low_thrust_for_half_a_second_is_landed() {
        let l = limits();
        let mut f = AttitudeFlight::new(AttitudeMode::Stabilized, 0.0);
        for _ in 0..120 {
            assert!(!f.landed(0.0, 0.0, 0.08, &l, 0.004), "0.48 s is not yet");
        }
        assert!(f.landed(0.0, 0.0, 0.08, &l, 0.02));
        let mut g = AttitudeFlight::new(AttitudeMode::Acro, 0.0);
        for _ in 0..500 {
            assert!(!g.landed(0.0, 0.0, 0.441, &l, 0.004), "hover thrust");
            assert!(!g.landed(1.0, 0.0, 0.08, &l, 0.004), "in the air");
        }
    }
}
