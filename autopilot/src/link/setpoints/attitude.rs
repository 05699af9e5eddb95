//! SET_ATTITUDE_TARGET as an offboard attitude command, by PX4's reading of its type mask:
//! with the attitude used (bit 7 clear) the quaternion is tracked and the body rates are
//! left out; with the attitude ignored the body rates are tracked (an ignored axis held at
//! zero rate); the thrust is PX4's normalised collective, 0..1.
//!
//! What cannot be flown is refused with the reason: a message that ignores both attitude
//! and rates (thrust alone steers nothing), one that ignores the thrust (bit 6: the
//! vehicle would be left with none), a 3-D thrust_body (bit 5, which PX4's multicopter
//! does not take either), and a quaternion that is not a number or not of unit length.

use crate::control::{AttitudeCommand, Orientation};
use mavlink::dialects::common as mav;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Type-mask bits of SET_ATTITUDE_TARGET (ATTITUDE_TARGET_TYPEMASK).
const IGNORE_ROLL_RATE: u8 = 1;
const IGNORE_PITCH_RATE: u8 = 1 << 1;
const IGNORE_YAW_RATE: u8 = 1 << 2;
const THRUST_BODY_SET: u8 = 1 << 5;
const IGNORE_THRUST: u8 = 1 << 6;
const IGNORE_ATTITUDE: u8 = 1 << 7;
const IGNORE_RATES: u8 = IGNORE_ROLL_RATE | IGNORE_PITCH_RATE | IGNORE_YAW_RATE;

/// How far a quaternion's norm may be from 1 and still be read as a rotation: well above
/// single-precision rounding of a quaternion built from angles (about 1e-7), well below
/// any real mistake.
const UNIT_TOLERANCE: f64 = 1e-3;

fn rejected(why: impl std::fmt::Display) -> String {
    format!("Offboard setpoint rejected: {why}")
}

/// The attitude command a SET_ATTITUDE_TARGET asks for, or why it cannot be flown. The
/// thrust's range and the rates' size are the vehicle's to judge (as for any entry point).
pub fn attitude_setpoint(s: &mav::SET_ATTITUDE_TARGET_DATA) -> Result<AttitudeCommand, String> {
    let m = s.type_mask.bits();
    if m & IGNORE_THRUST != 0 {
        return Err(rejected("type_mask ignores the thrust"));
    }
    if m & THRUST_BODY_SET != 0 {
        return Err(rejected("thrust_body (type_mask bit 5) is not supported"));
    }
    let orientation = if m & IGNORE_ATTITUDE == 0 {
        Orientation::Attitude(unit_quaternion(s.q)?)
    } else if m & IGNORE_RATES != IGNORE_RATES {
        let rate = |bit: u8, v: f32| if m & bit == 0 { f64::from(v) } else { 0.0 };
        Orientation::Rates(Vector3::new(
            rate(IGNORE_ROLL_RATE, s.body_roll_rate),
            rate(IGNORE_PITCH_RATE, s.body_pitch_rate),
            rate(IGNORE_YAW_RATE, s.body_yaw_rate),
        ))
    } else {
        return Err(rejected("type_mask ignores attitude and body rates"));
    };
    Ok(AttitudeCommand {
        orientation,
        thrust: f64::from(s.thrust),
    })
}

/// MAVLink's (w, x, y, z) as a rotation, if it is one.
fn unit_quaternion(q: [f32; 4]) -> Result<UnitQuaternion<f64>, String> {
    let [w, x, y, z] = q.map(f64::from);
    let q = Quaternion::new(w, x, y, z);
    if !q.coords.iter().all(|c| c.is_finite()) {
        return Err(rejected("attitude quaternion is not a number"));
    }
    let norm = q.norm();
    if (norm - 1.0).abs() > UNIT_TOLERANCE {
        return Err(rejected(format!(
            "attitude quaternion is not of unit length (norm {norm:.4})"
        )));
    }
    Ok(UnitQuaternion::from_quaternion(q))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(mask: u8, q: [f32; 4], rates: [f32; 3], thrust: f32) -> mav::SET_ATTITUDE_TARGET_DATA {
        mav::SET_ATTITUDE_TARGET_DATA {
            time_boot_ms: 0,
            q,
            body_roll_rate: rates[0],
            body_pitch_rate: rates[1],
            body_yaw_rate: rates[2],
            thrust,
            target_system: 1,
            target_component: 1,
            type_mask: mav::AttitudeTargetTypemask::from_bits_retain(mask),
            thrust_body: [0.0; 3],
        }
    }

    /// A 10° roll as MAVSDK's set_attitude sends it (rates ignored, mask 7).
    #[test]
    fn an_attitude_with_its_thrust_is_tracked_and_its_rates_left_out() {
        let half = 5f32.to_radians();
        let q = [half.cos(), half.sin(), 0.0, 0.0];
        let c = attitude_setpoint(&msg(7, q, [9.0, 9.0, 9.0], 0.45)).unwrap();
        let Orientation::Attitude(att) = c.orientation else {
            panic!("{c:?}")
        };
        let (roll, pitch, yaw) = att.euler_angles();
        assert!((roll - 10f64.to_radians()).abs() < 1e-6 && pitch.abs() < 1e-9 && yaw == 0.0);
        assert!((c.thrust - 0.45).abs() < 1e-7);
        // rates given as well (mask 0): PX4 flies the attitude
        let c = attitude_setpoint(&msg(0, q, [1.0, 0.0, 0.0], 0.5)).unwrap();
        assert!(matches!(c.orientation, Orientation::Attitude(_)));
    }

    /// MAVSDK's set_attitude_rate (attitude ignored, mask 128); an ignored axis is zero.
    #[test]
    fn body_rates_are_tracked_when_the_attitude_is_ignored() {
        let c = attitude_setpoint(&msg(128, [0.0; 4], [0.1, -0.2, 0.5], 0.44)).unwrap();
        assert_eq!(
            c.orientation,
            Orientation::Rates(Vector3::new(
                f64::from(0.1f32),
                f64::from(-0.2f32),
                f64::from(0.5f32)
            ))
        );
        let c = attitude_setpoint(&msg(128 | 1 | 2, [0.0; 4], [0.1, -0.2, 0.5], 0.44)).unwrap();
        assert_eq!(
            c.orientation,
            Orientation::Rates(Vector3::new(0.0, 0.0, f64::from(0.5f32)))
        );
    }

    #[test]
    fn what_cannot_be_flown_is_refused_with_the_reason() {
        let level = [1.0, 0.0, 0.0, 0.0];
        let why = |m: mav::SET_ATTITUDE_TARGET_DATA| attitude_setpoint(&m).unwrap_err();
        assert!(
            why(msg(128 | 7, level, [0.0; 3], 0.5)).contains("ignores attitude and body rates")
        );
        assert!(why(msg(7 | 64, level, [0.0; 3], 0.5)).contains("ignores the thrust"));
        assert!(why(msg(7 | 32, level, [0.0; 3], 0.5)).contains("thrust_body"));
        assert!(why(msg(7, [f32::NAN, 0.0, 0.0, 0.0], [0.0; 3], 0.5)).contains("not a number"));
        let long = why(msg(7, [1.0, 0.1, 0.0, 0.0], [0.0; 3], 0.5));
        assert!(long.contains("not of unit length (norm 1.0050)"), "{long}");
        assert!(why(msg(7, [0.0; 4], [0.0; 3], 0.5)).contains("norm 0.0000"));
        // an ignored quaternion is not looked at
        assert!(attitude_setpoint(&msg(128, [f32::NAN; 4], [0.1, 0.0, 0.0], 0.5)).is_ok());
    }
}
