//! Every limit a command is checked against: the refusal names the field (in the response
//! and in the STATUSTEXT that follows it) and the vehicle keeps doing what it was doing.

use super::*;
use crate::hal::TimeUs;
use crate::vehicle::command::{Altitude, OffboardSetpoint, VehicleEvent};
use crate::vehicle::geo::Geodetic;
use crate::vehicle::power::Motors;
use nalgebra::Vector3;

fn vehicle() -> Vehicle {
    let mut v = crate::vehicle::failsafe::tests::Flight::grounded().v;
    v.drain_events().for_each(drop);
    v
}

/// Applies `cmd`, expects a refusal whose reason and STATUSTEXT both contain `field`, and
/// that mode, arming, home, speed and the offboard state are unchanged.
fn refused(v: &mut Vehicle, cmd: VehicleCommand, field: &str) {
    let before = (
        v.mode,
        v.power.armed(),
        v.origins.home(),
        v.speed_override,
        v.offboard,
    );
    let r = v.command(cmd.clone(), TimeUs::ZERO);
    let reason = r.reason().unwrap_or_else(|| panic!("{cmd:?} accepted"));
    assert!(
        reason.contains(field),
        "{cmd:?}: {reason:?} does not name {field}"
    );
    let texts: Vec<String> = v
        .drain_events()
        .filter_map(|e| match e {
            VehicleEvent::StatusText(_, t) => Some(t),
            _ => None,
        })
        .collect();
    assert!(
        texts.iter().any(|t| t.contains(field)),
        "{cmd:?}: {texts:?}"
    );
    assert_eq!(
        before,
        (
            v.mode,
            v.power.armed(),
            v.origins.home(),
            v.speed_override,
            v.offboard
        )
    );
}

#[test]
fn speed_changes_above_mpc_xy_vel_max_are_clamped_with_a_warning_and_bad_ones_denied() {
    let mut v = vehicle();
    for s in [f64::INFINITY, f64::NAN, 0.0, -1.0] {
        refused(&mut v, VehicleCommand::ChangeSpeed(s), "speed");
    }
    // PX4 caps DO_CHANGE_SPEED at MPC_XY_VEL_MAX (12 m/s) instead of refusing it
    assert_eq!(
        v.command(VehicleCommand::ChangeSpeed(25.0), TimeUs::ZERO),
        Response::Accepted
    );
    assert_eq!(v.speed_override, Some(12.0));
    let texts: Vec<String> = v
        .drain_events()
        .filter_map(|e| match e {
            VehicleEvent::StatusText(Severity::Warning, t) => Some(t),
            _ => None,
        })
        .collect();
    assert!(
        texts.iter().any(|t| t.contains("MPC_XY_VEL_MAX")),
        "{texts:?}"
    );
    assert_eq!(
        v.command(VehicleCommand::ChangeSpeed(8.0), TimeUs::ZERO),
        Response::Accepted
    );
    assert_eq!(v.speed_override, Some(8.0));
    assert!(
        v.drain_events().next().is_none(),
        "no warning within the limit"
    );
}

#[test]
fn a_home_off_the_globe_or_far_away_is_denied() {
    let mut v = vehicle();
    let o = v.cfg.plane.origin();
    let at = |lat, lon, alt| {
        VehicleCommand::SetHome(Some(Geodetic {
            lat_deg: lat,
            lon_deg: lon,
            alt_m: alt,
        }))
    };
    refused(&mut v, at(1e9, o.lon_deg, o.alt_m), "latitude");
    refused(&mut v, at(o.lat_deg, 200.0, o.alt_m), "longitude");
    refused(&mut v, at(o.lat_deg, o.lon_deg, 1e9), "away");
    refused(&mut v, at(f64::NAN, o.lon_deg, o.alt_m), "position");
}

#[test]
fn offboard_setpoints_beyond_the_limits_are_rejected_by_field() {
    let mut v = vehicle();
    let sp = |f: fn(&mut OffboardSetpoint)| {
        let mut s = OffboardSetpoint {
            position: Some(Vector3::zeros()),
            ..OffboardSetpoint::default()
        };
        f(&mut s);
        VehicleCommand::Setpoint(s)
    };
    refused(
        &mut v,
        sp(|s| s.position = Some(Vector3::new(1e9, 0.0, 0.0))),
        "position",
    );
    refused(
        &mut v,
        sp(|s| s.position = Some(Vector3::new(f64::NAN, 0.0, 0.0))),
        "position",
    );
    refused(
        &mut v,
        sp(|s| s.velocity = Some(Vector3::new(6.0, 0.0, 0.0))),
        "velocity",
    );
    refused(
        &mut v,
        sp(|s| s.velocity = Some(Vector3::new(0.0, 0.0, -3.5))),
        "velocity",
    );
    refused(
        &mut v,
        sp(|s| s.acceleration = Some(Vector3::new(0.0, 0.0, 1e9))),
        "acceleration",
    );
    refused(&mut v, sp(|s| s.yaw = Some(1e9)), "yaw");
    refused(&mut v, sp(|s| s.yaw_rate = Some(-1e9)), "yaw_rate");
    refused(&mut v, sp(|s| s.position = None), "type_mask");
    assert_eq!(v.command(sp(|_| {}), TimeUs::ZERO), Response::Accepted);
}

#[test]
fn a_take_off_beyond_mis_takeoff_alt_range_is_denied_and_the_motors_stay_idle() {
    let mut v = vehicle();
    assert_eq!(
        v.command(
            VehicleCommand::Arm {
                arm: true,
                force: false
            },
            TimeUs::ZERO
        ),
        Response::Accepted
    );
    v.drain_events().for_each(drop);
    for h in [100.5, 1e9] {
        refused(
            &mut v,
            VehicleCommand::Takeoff {
                altitude: Some(Altitude::AboveHome(h)),
            },
            "altitude",
        );
    }
    refused(
        &mut v,
        VehicleCommand::Takeoff {
            altitude: Some(Altitude::Amsl(3e38)),
        },
        "altitude",
    );
    refused(
        &mut v,
        VehicleCommand::Takeoff {
            altitude: Some(Altitude::Amsl(f64::NAN)),
        },
        "altitude",
    );
    assert_eq!(v.power.motors(), Motors::Idle);
}

#[test]
fn repositions_beyond_reach_speed_or_heading_range_are_denied_in_flight() {
    let mut v = vehicle();
    v.command(
        VehicleCommand::Arm {
            arm: true,
            force: false,
        },
        TimeUs::ZERO,
    );
    // as after the spool-up: reposition is for the air
    v.power
        .take_over(v.cfg.controller, &v.cfg.model, v.params.tuning(), v.cfg.dt);
    v.drain_events().for_each(drop);
    let o = v.cfg.plane.origin();
    let to = |alt, speed, yaw| VehicleCommand::Reposition {
        target: Geodetic {
            lat_deg: f64::NAN,
            lon_deg: f64::NAN,
            alt_m: alt,
        },
        speed,
        yaw,
    };
    refused(&mut v, to(1e9, None, None), "away");
    refused(&mut v, to(f64::INFINITY, None, None), "altitude");
    let mut far = to(f64::NAN, None, None);
    if let VehicleCommand::Reposition { target, .. } = &mut far {
        target.lat_deg = f64::NEG_INFINITY;
    }
    refused(&mut v, far, "latitude");
    // all unset: hold where it is, a valid no-op
    assert_eq!(
        v.command(to(f64::NAN, None, None), TimeUs::ZERO),
        Response::Accepted
    );
    refused(
        &mut v,
        to(o.alt_m + 2.0, Some(f64::INFINITY), None),
        "speed",
    );
    refused(&mut v, to(o.alt_m + 2.0, None, Some(1e9)), "yaw");
    // the heading is in radians, as PX4 reads param4
    assert_eq!(
        v.command(to(o.alt_m + 2.0, Some(3.0), Some(1.5)), TimeUs::ZERO),
        Response::Accepted
    );
    // too fast is flown at MPC_XY_VEL_MAX, not refused
    assert_eq!(
        v.command(to(o.alt_m + 2.0, Some(1e9), None), TimeUs::ZERO),
        Response::Accepted
    );
}

#[test]
fn parameters_outside_their_declared_range_are_param_errors_naming_them() {
    let mut v = vehicle();
    for (name, raw) in [
        ("SMDO_XY_TS", 1e9_f32),
        ("SMDO_Z_TAU", f32::MAX),
        ("SMDO_ROT_K", -1.0),
        ("MPC_XY_CRUISE", 50.0),
        ("MIS_TAKEOFF_ALT", f32::NAN),
    ] {
        let before = v.params.value(name);
        let r = v.command(
            VehicleCommand::SetParam {
                name: name.into(),
                mav_type: 9,
                raw,
            },
            TimeUs::ZERO,
        );
        let Response::ParamError {
            name: n,
            missing: false,
            reason,
        } = &r
        else {
            panic!("{name} = {raw}: {r:?}")
        };
        assert_eq!(n, name);
        assert!(
            reason.contains(name) || reason.contains("value"),
            "{reason}"
        );
        assert_eq!(v.params.value(name), before);
        assert!(
            v.drain_events()
                .any(|e| matches!(e, VehicleEvent::StatusText(_, ref t) if t == reason))
        );
    }
}

#[test]
fn an_orbit_on_the_ground_sets_the_mode_as_px4_does_and_arming_in_it_is_refused() {
    let mut v = vehicle();
    let orbit = |lat: f64| VehicleCommand::Orbit {
        radius: Some(10.0),
        speed: Some(2.0),
        yaw_behaviour: None,
        center: Some((lat, 8.5)),
        altitude: None,
    };
    refused(&mut v, orbit(91.0), "latitude");
    refused(&mut v, orbit(48.0), "away");
    let here = v.cfg.plane.origin();
    assert_eq!(
        v.command(orbit(here.lat_deg), TimeUs::ZERO),
        Response::Accepted,
        "PX4 allows any mode change while disarmed"
    );
    assert_eq!(v.mode, FlightMode::Orbit);
    refused(
        &mut v,
        VehicleCommand::Arm {
            arm: true,
            force: false,
        },
        "ORBIT",
    );
}

#[test]
fn follow_target_on_the_ground_sets_the_mode_as_px4_does_and_bad_fixes_are_refused() {
    use crate::vehicle::command::TargetPosition;
    let mut v = vehicle();
    assert_eq!(
        v.command(
            VehicleCommand::SetMode(FlightMode::FollowTarget),
            TimeUs::ZERO
        ),
        Response::Accepted,
        "PX4 allows any mode change while disarmed"
    );
    assert_eq!(v.mode, FlightMode::FollowTarget);
    refused(
        &mut v,
        VehicleCommand::Arm {
            arm: true,
            force: false,
        },
        "FOLLOWME",
    );
    let o = v.cfg.plane.origin();
    let fix = |lat_deg: f64, alt_m: f64| {
        VehicleCommand::FollowTargetFix(TargetPosition {
            at: Geodetic {
                lat_deg,
                lon_deg: o.lon_deg,
                alt_m,
            },
            velocity: None,
        })
    };
    refused(&mut v, fix(f64::NAN, o.alt_m), "latitude");
    refused(&mut v, fix(o.lat_deg, f64::INFINITY), "altitude");
    refused(&mut v, fix(o.lat_deg + 1.0, o.alt_m), "away");
    // a good fix on the ground: nothing to follow yet, dropped without a word
    assert_eq!(
        v.command(fix(o.lat_deg, o.alt_m), TimeUs::ZERO),
        Response::Accepted
    );
    assert!(v.follow_status(TimeUs::ZERO).is_none());
}
