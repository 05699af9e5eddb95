//! The geofence: targets beyond it refused by name, a breach acted on once by GF_ACTION;
//! and crash reports (the same hovering fixture as the failsafes).

use super::*;
use crate::vehicle::command::{Response, VehicleCommand};
use crate::vehicle::failsafe::tests::Flight;
use crate::vehicle::{Geodetic, Impact, OffboardSetpoint};

fn fenced() -> Flight {
    let mut f = Flight::hovering();
    f.set("GF_MAX_HOR_DIST", 20.0);
    f.set("GF_MAX_VER_DIST", 10.0);
    f
}

fn refused(f: &mut Flight, cmd: VehicleCommand, field: &str) {
    let mode = f.v.mode;
    let r = f.v.command(cmd.clone(), f.t);
    let why = r.reason().unwrap_or_else(|| panic!("{cmd:?} accepted"));
    assert!(why.contains(field), "{cmd:?}: {why}");
    f.run(0.01);
    assert!(f.said(field), "{:?}", f.texts);
    assert_eq!(f.v.mode, mode);
}

#[test]
fn targets_beyond_the_fence_are_refused_naming_the_limit() {
    let mut f = fenced();
    let sp = |x: f64, z: f64| {
        VehicleCommand::Setpoint(OffboardSetpoint {
            position: Some(Vector3::new(x, 0.0, z)),
            ..Default::default()
        })
    };
    refused(&mut f, sp(20.5, -2.5), "GF_MAX_HOR_DIST 20 m");
    refused(&mut f, sp(0.0, -10.5), "GF_MAX_VER_DIST 10 m");
    assert!(f.v.offboard.last().is_none());
    // inside: accepted
    assert_eq!(f.v.command(sp(19.5, -9.5), f.t), Response::Accepted);
    let o = f.v.cfg.plane.origin();
    let north = f.v.cfg.plane.to_geodetic(&Vector3::new(30.0, 0.0, -2.5));
    let reposition = VehicleCommand::Reposition {
        target: Geodetic {
            lat_deg: north.lat_deg,
            lon_deg: o.lon_deg,
            alt_m: f64::NAN,
        },
        speed: None,
        yaw: None,
    };
    refused(&mut f, reposition, "GF_MAX_HOR_DIST");
}

#[test]
fn a_take_off_above_the_fence_is_refused() {
    let mut f = Flight::grounded();
    f.set("GF_MAX_VER_DIST", 10.0);
    f.ok(VehicleCommand::Arm {
        arm: true,
        force: false,
    });
    let up = |h| VehicleCommand::Takeoff {
        altitude: Some(crate::vehicle::Altitude::AboveHome(h)),
    };
    refused(&mut f, up(12.0), "GF_MAX_VER_DIST");
    assert!(!f.v.flying());
}

#[test]
fn a_breach_flies_gf_action_once() {
    for (action, mode, armed) in [
        (1.0, FlightMode::Hold, true),
        (2.0, FlightMode::Hold, true),
        (3.0, FlightMode::Rtl, true),
        (4.0, FlightMode::Hold, false),
        (5.0, FlightMode::Land, true),
    ] {
        let mut f = fenced();
        f.set("GF_ACTION", action);
        f.ok(VehicleCommand::ReturnToLaunch);
        f.ok(VehicleCommand::Hold);
        // blown 20.5 m north by something the fence could not refuse (wind, velocity setpoints)
        f.at = Vector3::new(20.5, 0.0, -2.5);
        f.run(0.05);
        assert_eq!(
            (f.v.mode, f.v.power.armed()),
            (mode, armed),
            "GF_ACTION {action}"
        );
        assert!(
            f.said("Geofence breached: 20.5 m from home, beyond the geofence GF_MAX_HOR_DIST 20 m"),
            "{:?}",
            f.texts
        );
        let breaches = f.texts.iter().filter(|t| t.contains("Geofence")).count();
        f.run(1.0);
        assert_eq!(
            f.texts.iter().filter(|t| t.contains("Geofence")).count(),
            breaches,
            "acted more than once"
        );
    }
    // above the ceiling
    let mut f = fenced();
    f.at = Vector3::new(0.0, 0.0, -10.5);
    f.run(0.05);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(
        f.v.alarms.failsafe()
            && f.said("10.5 m above home, beyond the geofence GF_MAX_VER_DIST 10 m")
    );
}

#[test]
fn crashes_put_the_vehicle_in_emergency_until_it_is_armed_again() {
    let mut f = Flight::hovering();
    let hit = Impact::Vehicle {
        other: 2,
        distance: 0.9,
        closing: 1.5,
    };
    f.v.impact(hit, f.t);
    f.run(0.01);
    assert!(f.v.in_emergency() && f.v.mode == FlightMode::Land);
    assert!(f.said("Collision with vehicle 2: 0.90 m apart, closing at 1.5 m/s: landing"));
    f.v.impact(
        Impact::Ground {
            speed: 4.2,
            tilt: 0.1,
        },
        f.t,
    );
    f.run(0.01);
    assert!(!f.v.power.armed() && f.v.in_emergency());
    assert!(f.said("Crash: hit the ground at 4.2 m/s"));
    f.ok(VehicleCommand::Arm {
        arm: true,
        force: false,
    });
    assert!(!f.v.in_emergency());
}

use super::store::tests::at as fence_item;

/// An inclusion square 60 m across round home and an exclusion circle of 5 m, 15 m north.
fn square_and_circle() -> Vec<crate::vehicle::MissionItem> {
    let mut items: Vec<_> = [(-30.0, -30.0), (30.0, -30.0), (30.0, 30.0), (-30.0, 30.0)]
        .iter()
        .map(|&(n, e)| fence_item(FENCE_POLYGON_INCLUSION, 4.0, n, e))
        .collect();
    items.push(fence_item(FENCE_CIRCLE_EXCLUSION, 5.0, 15.0, 0.0));
    items
}

fn go(f: &Flight, north: f64, east: f64) -> VehicleCommand {
    let g = f.v.cfg.plane.to_geodetic(&Vector3::new(north, east, -2.5));
    VehicleCommand::Reposition {
        target: g,
        speed: None,
        yaw: None,
    }
}

#[test]
fn uploaded_zones_refuse_targets_by_name_and_a_breach_flies_gf_action() {
    let mut f = Flight::hovering();
    f.ok(VehicleCommand::UploadFence(square_and_circle()));
    f.run(0.01);
    assert!(
        f.said("Geofence of 5 items stored (2 areas)"),
        "{:?}",
        f.texts
    );
    assert_eq!(
        f.v.command(VehicleCommand::ReadFence, f.t),
        Response::Mission(square_and_circle())
    );
    let north = go(&f, 40.0, 0.0);
    refused(
        &mut f,
        north,
        "outside the geofence inclusion polygon (items 0-3)",
    );
    let into_circle = VehicleCommand::Setpoint(OffboardSetpoint {
        position: Some(Vector3::new(15.0, 1.0, -2.5)),
        ..Default::default()
    });
    refused(
        &mut f,
        into_circle,
        "inside the geofence exclusion circle (item 4)",
    );
    assert_eq!(f.v.command(go(&f, 25.0, 10.0), f.t), Response::Accepted);
    f.ok(VehicleCommand::Hold);
    for (action, mode) in [(2.0, FlightMode::Hold), (3.0, FlightMode::Rtl)] {
        let mut f = Flight::hovering();
        f.set("GF_ACTION", action);
        f.ok(VehicleCommand::UploadFence(square_and_circle()));
        // pushed into the circle by something the fence could not refuse
        f.at = Vector3::new(14.0, 0.0, -2.5);
        f.run(0.05);
        assert_eq!(f.v.mode, mode, "GF_ACTION {action}");
        assert!(
            f.said("Geofence breached: inside the geofence exclusion circle (item 4)"),
            "{:?}",
            f.texts
        );
        // and out of the square
        let mut f = Flight::hovering();
        f.set("GF_ACTION", action);
        f.ok(VehicleCommand::UploadFence(square_and_circle()));
        f.at = Vector3::new(0.0, -31.0, -2.5);
        f.run(0.05);
        assert_eq!(f.v.mode, mode, "GF_ACTION {action}");
        assert!(f.said("outside the geofence inclusion polygon (items 0-3)"));
    }
    // cleared: nothing is fenced
    f.ok(VehicleCommand::ClearFence);
    assert_eq!(f.v.command(go(&f, 40.0, 0.0), f.t), Response::Accepted);
    assert_eq!(
        f.v.command(VehicleCommand::ReadFence, f.t),
        Response::Mission(vec![])
    );
}

#[test]
fn a_zone_leaving_out_home_or_the_flying_vehicle_is_kept_but_not_enforced() {
    let mut f = Flight::hovering();
    // home (under the vehicle) inside an exclusion circle
    f.ok(VehicleCommand::UploadFence(vec![fence_item(
        FENCE_CIRCLE_EXCLUSION,
        5.0,
        1.0,
        0.0,
    )]));
    f.run(0.01);
    assert!(
        f.said("Geofence invalid, exclusion circle (item 0) doesn't contain Home position: not enforced"),
        "{:?}",
        f.texts
    );
    assert_eq!(f.v.command(go(&f, 2.0, 0.0), f.t), Response::Accepted);
    f.ok(VehicleCommand::Hold);
    // the vehicle, flown 20 m east, outside a new inclusion circle that holds home
    f.at = Vector3::new(0.0, 20.0, -2.5);
    f.run(0.01);
    f.ok(VehicleCommand::UploadFence(vec![fence_item(
        FENCE_CIRCLE_INCLUSION,
        10.0,
        0.0,
        0.0,
    )]));
    f.run(0.05);
    assert!(
        f.said("doesn't contain current vehicle position"),
        "{:?}",
        f.texts
    );
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(!f.said("Geofence breached"));
}

#[test]
fn a_mission_outside_an_inclusion_fence_is_stored_with_a_warning_and_refused_at_start() {
    let mut f = Flight::hovering();
    f.ok(VehicleCommand::UploadFence(vec![fence_item(
        FENCE_CIRCLE_INCLUSION,
        50.0,
        0.0,
        0.0,
    )]));
    let far = fence_item(16, 0.0, 80.0, 0.0);
    let wp = crate::vehicle::MissionItem {
        frame: 3,
        z: 2.5,
        ..far
    };
    f.ok(VehicleCommand::UploadMission(vec![wp]));
    f.run(0.01);
    assert!(
        f.said(
            "Mission item 0 lies outside the geofence inclusion circle (item 0): it will not start"
        ),
        "{:?}",
        f.texts
    );
    refused(
        &mut f,
        VehicleCommand::SetMode(FlightMode::Mission),
        "Mission denied: item 0 lies outside the geofence inclusion circle (item 0)",
    );
}

#[test]
fn a_hostile_fence_upload_is_refused_with_its_result_and_keeps_the_fence() {
    let mut f = Flight::hovering();
    f.ok(VehicleCommand::UploadFence(square_and_circle()));
    let one = vec![fence_item(FENCE_POLYGON_INCLUSION, 1.0, 0.0, 0.0)];
    let r = f.v.command(VehicleCommand::UploadFence(one), f.t);
    assert_eq!(
        r,
        Response::MissionRejected {
            result: 1,
            reason: "Geofence rejected: polygon (items 0-0): too few vertices (at least 3)".into()
        }
    );
    f.run(0.01);
    assert!(f.said("Geofence rejected: polygon (items 0-0)"));
    assert_eq!(f.v.fence.items().len(), 5);
}
