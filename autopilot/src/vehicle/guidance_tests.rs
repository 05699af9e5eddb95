//! Automatic flight at PX4's speeds: the vehicle's sensors follow its own setpoint exactly
//! (standing for a controller that tracks), over flat ground at home's height, so what is
//! checked is what the guidance asks for: take-off at MPC_TKO_SPEED, legs at MPC_XY_CRUISE
//! within MPC_ACC_HOR and MPC_JERK_AUTO, PX4's landing speeds, RTL's stages, repositions in
//! the take-off, and speeds above MPC_XY_VEL_MAX clamped with a warning.

use super::*;
use crate::control::{AirframeModel, ControllerKind, Tuning};
use crate::hal::SensorFrame;
use crate::vehicle::command::{Altitude, Response, VehicleCommand};
use crate::vehicle::geo::Geodetic;
use crate::vehicle::mission::{MissionItem, NAV_WAYPOINT};
use crate::vehicle::params::MAV_PARAM_TYPE_REAL32;
use crate::vehicle::power::Motors;
use crate::vehicle::{TangentPlane, VehicleConfig};

/// Control period, s.
const DT: f64 = 0.001;

/// A vehicle whose position and velocity are its last setpoint's, never below the ground,
/// and whose rotors spin up to hover speed in 0.5 s once spooling.
struct Sim {
    v: Vehicle,
    rotor: f64,
    t: TimeUs,
    pos: Vector3<f64>,
    vel: Vector3<f64>,
    texts: Vec<String>,
}

impl Sim {
    fn new() -> Sim {
        let v = Vehicle::new(VehicleConfig {
            system_id: 1,
            controller: ControllerKind::Smdo,
            model: AirframeModel::x4(),
            tuning: Tuning::default(),
            dt: DT,
            plane: TangentPlane::default(),
            host_params: Vec::new(),
        });
        let mut s = Sim {
            v,
            rotor: 0.0,
            t: TimeUs::ZERO,
            pos: Vector3::zeros(),
            vel: Vector3::zeros(),
            texts: Vec::new(),
        };
        s.step();
        s
    }

    fn cmd(&mut self, c: VehicleCommand) -> Response {
        let r = self.v.command(c, self.t);
        self.collect();
        r
    }

    fn ok(&mut self, c: VehicleCommand) {
        let r = self.cmd(c.clone());
        assert_eq!(r, Response::Accepted, "{c:?}");
    }

    fn set(&mut self, name: &str, value: f32) {
        self.ok(VehicleCommand::SetParam {
            name: name.into(),
            mav_type: MAV_PARAM_TYPE_REAL32,
            raw: value,
        });
    }

    fn collect(&mut self) {
        for e in self.v.drain_events() {
            if let VehicleEvent::StatusText(_, s) = e {
                self.texts.push(s);
            }
        }
    }

    fn step(&mut self) {
        let g = self.v.cfg.model.gravity;
        let mut f = SensorFrame::at_rest(self.t, self.pos, g);
        f.velocity = self.vel;
        let hover = self.v.cfg.model.hover_speed();
        self.rotor = match self.v.power.motors() {
            Motors::Off => 0.0,
            Motors::Idle => 150.0,
            Motors::Spool(_) | Motors::Flying => (self.rotor + hover / 0.5 * DT).min(hover),
        };
        f.rotor_speed = [self.rotor; 4];
        self.v.tick(&f, self.t);
        self.collect();
        match (self.v.flying(), self.v.last_setpoint) {
            (true, Some(sp)) => {
                self.pos = sp.position;
                self.vel = sp.velocity;
                if self.pos.z > 0.0 {
                    self.pos.z = 0.0;
                    self.vel = Vector3::zeros();
                }
            }
            _ => self.vel = Vector3::zeros(),
        }
        self.t = self.t + TimeUs::from_secs_f64(DT);
    }

    /// Steps for `secs` s, calling `each` after every step.
    fn run(&mut self, secs: f64, mut each: impl FnMut(&Sim)) {
        for _ in 0..(secs / DT).round() as u64 {
            self.step();
            each(self);
        }
    }

    /// Steps until `done` or `secs` s have passed; the time it took, s.
    fn until(&mut self, secs: f64, done: impl Fn(&Sim) -> bool) -> Option<f64> {
        let t0 = self.t;
        while (self.t - t0).as_secs_f64() < secs {
            self.step();
            if done(self) {
                return Some((self.t - t0).as_secs_f64());
            }
        }
        None
    }

    fn arm(&mut self) {
        self.ok(VehicleCommand::Arm {
            arm: true,
            force: false,
        });
    }

    fn said(&self, part: &str) -> bool {
        self.texts.iter().any(|t| t.contains(part))
    }

    fn height(&self) -> f64 {
        -self.pos.z
    }

    /// The geodetic point `north`, `east` m from home and `up` m above it.
    fn at(&self, north: f64, east: f64, up: f64) -> Geodetic {
        self.v
            .cfg
            .plane
            .to_geodetic(&Vector3::new(north, east, -up))
    }
}

/// Peak (horizontal speed, climb speed, horizontal acceleration) of the setpoints in `secs`.
fn peaks(s: &mut Sim, secs: f64) -> (f64, f64, f64) {
    let mut p = (0.0_f64, 0.0_f64, 0.0_f64);
    s.run(secs, |s| {
        if let Some(sp) = s.v.last_setpoint {
            p.0 = p.0.max(sp.velocity.xy().norm());
            p.1 = p.1.max(-sp.velocity.z);
            p.2 = p.2.max(sp.acceleration.xy().norm());
        }
    });
    p
}

#[test]
fn the_parameters_carry_px4s_names_and_defaults() {
    let s = Sim::new();
    for (name, px4) in [
        ("MPC_TKO_SPEED", 1.5),
        ("MPC_Z_VEL_MAX_UP", 3.0),
        ("MPC_Z_VEL_MAX_DN", 1.5),
        ("MPC_XY_CRUISE", 5.0),
        ("MPC_XY_VEL_MAX", 12.0),
        ("MPC_LAND_SPEED", 0.7),
        ("MPC_ACC_HOR", 3.0),
        ("MPC_ACC_UP_MAX", 4.0),
        ("MPC_ACC_DOWN_MAX", 3.0),
        ("MPC_JERK_AUTO", 4.0),
        ("RTL_RETURN_ALT", 60.0),
        ("RTL_DESCEND_ALT", 30.0),
        ("MIS_TAKEOFF_ALT", 2.5),
    ] {
        assert_eq!(s.v.params.value(name), px4, "{name}");
    }
}

#[test]
fn a_takeoff_to_10_m_climbs_at_mpc_tko_speed_and_arrives_within_10_s() {
    let mut s = Sim::new();
    s.set("MIS_TAKEOFF_ALT", 10.0);
    s.arm();
    s.ok(VehicleCommand::Takeoff { altitude: None });
    let t = s
        .until(15.0, |s| s.height() > 9.9)
        .expect("never reached 9.9 m");
    // 1.5 m/s over the 10 m: about 6.7 s, plus the spool-up and the jerk-limited ramps
    assert!(t < 9.0, "{t} s to 9.9 m");
    let mut again = Sim::new();
    again.set("MIS_TAKEOFF_ALT", 10.0);
    again.arm();
    again.ok(VehicleCommand::Takeoff { altitude: None });
    let (_, up, _) = peaks(&mut again, 10.0);
    assert!((up - 1.5).abs() < 1e-6, "peak climb {up} m/s");
    again.run(1.0, |_| ());
    assert_eq!(again.v.mode, FlightMode::Hold);
    assert!(again.said("Takeoff complete"));
    assert!((again.height() - 10.0).abs() < 1e-6);
}

#[test]
fn a_takeoff_altitude_amsl_is_flown_and_nan_means_mis_takeoff_alt() {
    let mut s = Sim::new();
    s.arm();
    let o = s.v.cfg.plane.origin();
    s.ok(VehicleCommand::Takeoff {
        altitude: Some(Altitude::Amsl(o.alt_m + 7.0)),
    });
    s.run(10.0, |_| ());
    assert!((s.height() - 7.0).abs() < 1e-6, "{}", s.height());
    let mut d = Sim::new();
    d.arm();
    d.ok(VehicleCommand::Takeoff { altitude: None });
    d.run(6.0, |_| ());
    assert!((d.height() - 2.5).abs() < 1e-6, "{}", d.height());
}

#[test]
fn a_reposition_one_second_into_the_takeoff_is_flown_in_hold_at_the_cruise_speed() {
    let mut s = Sim::new();
    s.set("MIS_TAKEOFF_ALT", 10.0);
    s.arm();
    s.ok(VehicleCommand::Takeoff { altitude: None });
    s.run(1.0, |_| ());
    let target = s.at(200.0, 0.0, 20.0);
    s.ok(VehicleCommand::Reposition {
        target,
        speed: None,
        yaw: None,
    });
    assert_eq!(s.v.mode, FlightMode::Hold);
    // the climb to MIS_TAKEOFF_ALT finishes, then the line to the target
    let (xy, _, acc) = peaks(&mut s, 60.0);
    assert!((xy - 5.0).abs() < 1e-6, "cruise {xy} m/s");
    assert!(acc <= 3.0 + 1e-6, "acceleration {acc} m/s²");
    let to = s.v.cfg.plane.to_ned(&target);
    assert!(
        (s.pos - to).norm() < 1e-6,
        "{} from the target",
        (s.pos - to).norm()
    );
    assert_eq!(s.v.mode, FlightMode::Hold);
}

#[test]
fn a_reposition_in_the_spool_up_waits_for_the_climb_and_one_on_the_ground_is_denied() {
    let mut s = Sim::new();
    s.arm();
    let target = s.at(20.0, 0.0, 5.0);
    let r = s.cmd(VehicleCommand::Reposition {
        target,
        speed: None,
        yaw: None,
    });
    assert!(
        r.reason().is_some_and(|r| r.contains("not flying")),
        "{r:?}"
    );
    s.ok(VehicleCommand::Takeoff { altitude: None });
    s.step();
    assert!(!s.v.flying(), "still spooling up");
    s.ok(VehicleCommand::Reposition {
        target,
        speed: Some(2.0),
        yaw: None,
    });
    assert_eq!(s.v.mode, FlightMode::Hold);
    let mut low_and_moving = false;
    s.run(30.0, |s| {
        low_and_moving |= s.height() < 2.4 && s.vel.xy().norm() > 1e-6;
    });
    assert!(!low_and_moving, "flew across the ground before the climb");
    let to = s.v.cfg.plane.to_ned(&target);
    assert!((s.pos - to).norm() < 1e-6);
}

/// A vehicle hovering at `h` m above home in Hold.
fn hovering(h: f32) -> Sim {
    let mut s = Sim::new();
    s.set("MIS_TAKEOFF_ALT", h);
    s.arm();
    s.ok(VehicleCommand::Takeoff { altitude: None });
    s.until(60.0, |s| s.v.mode == FlightMode::Hold).unwrap();
    s.texts.clear();
    s
}

#[test]
fn reposition_speeds_are_flown_and_above_mpc_xy_vel_max_clamped_with_a_warning() {
    for (asked, flown) in [(Some(8.0), 8.0), (Some(20.0), 12.0), (Some(-1.0), 5.0)] {
        let mut s = hovering(10.0);
        let target = s.at(300.0, 0.0, 10.0);
        s.ok(VehicleCommand::Reposition {
            target,
            speed: asked,
            yaw: Some(1.0),
        });
        let (xy, _, _) = peaks(&mut s, 70.0);
        assert!((xy - flown).abs() < 1e-6, "{asked:?}: {xy}");
        assert_eq!(s.said("MPC_XY_VEL_MAX"), flown == 12.0, "{:?}", s.texts);
        assert!((s.v.last_setpoint.unwrap().yaw - 1.0).abs() < 1e-12);
    }
}

#[test]
fn a_landing_descends_at_px4s_speeds_and_touches_down() {
    let mut s = hovering(30.0);
    s.ok(VehicleCommand::Land);
    let mut at = Vec::new();
    s.run(60.0, |s| {
        if let Some(sp) = s.v.last_setpoint {
            at.push((s.height(), sp.velocity.z));
        }
    });
    let speed_at = |h: f64| {
        at.iter()
            .min_by(|a, b| (a.0 - h).abs().total_cmp(&(b.0 - h).abs()))
            .unwrap()
            .1
    };
    // MPC_Z_VEL_MAX_DN above MPC_LAND_ALT1, MPC_LAND_SPEED below MPC_LAND_ALT2, between
    // them interpolated (and each change ramped at 0.5 m/s²)
    assert!((speed_at(20.0) - 1.5).abs() < 0.01, "{}", speed_at(20.0));
    assert!((speed_at(7.5) - 1.1).abs() < 0.05, "{}", speed_at(7.5));
    assert!((speed_at(2.0) - 0.7).abs() < 0.01, "{}", speed_at(2.0));
    assert!(s.said("Landing detected"));
}

#[test]
fn rtl_climbs_to_rtl_return_alt_flies_home_descends_to_rtl_descend_alt_and_lands() {
    let mut s = hovering(25.0);
    let target = s.at(100.0, 50.0, 25.0);
    s.ok(VehicleCommand::Reposition {
        target,
        speed: None,
        yaw: None,
    });
    s.run(40.0, |_| ());
    s.ok(VehicleCommand::ReturnToLaunch);
    let (mut top, mut over_home_at) = (0.0_f64, None);
    let mut descend_seen = false;
    s.run(150.0, |s| {
        top = top.max(s.height());
        if s.pos.xy().norm() < 1e-6 && over_home_at.is_none() {
            over_home_at = Some(s.height());
        }
        descend_seen |= matches!(s.v.guide, Guide::RtlDescend(_));
    });
    assert!((top - 60.0).abs() < 1e-6, "return altitude {top}");
    assert!((over_home_at.unwrap() - 60.0).abs() < 1e-6);
    assert!(descend_seen);
    assert!(!s.v.power.armed(), "disarmed after landing");
    assert!(s.pos.norm() < 1e-6);
}

/// A rally point `north`, `east` m from home, on the ground (relative altitude 0).
fn rally_point(s: &Sim, north: f64, east: f64) -> MissionItem {
    let g = s.at(north, east, 0.0);
    MissionItem {
        frame: 3,
        command: crate::vehicle::NAV_RALLY_POINT,
        autocontinue: false,
        params: [0.0; 4],
        x: (g.lat_deg * 1e7).round() as i32,
        y: (g.lon_deg * 1e7).round() as i32,
        z: 0.0,
    }
}

#[test]
fn rtl_lands_on_the_rally_point_rtl_type_picks() {
    for (rtl_type, from, lands) in [
        // 0: the closest of home and the rally points
        (0.0, (70.0, 10.0), (80.0, 0.0)),
        (0.0, (-150.0, 0.0), (-200.0, 0.0)),
        (0.0, (10.0, 5.0), (0.0, 0.0)),
        // 1: a rally point even when home is closer
        (1.0, (10.0, 5.0), (80.0, 0.0)),
        // 2: home, rally points not considered
        (2.0, (70.0, 10.0), (0.0, 0.0)),
    ] {
        let mut s = hovering(25.0);
        s.set("RTL_TYPE", rtl_type);
        let points = vec![rally_point(&s, 80.0, 0.0), rally_point(&s, -200.0, 0.0)];
        s.ok(VehicleCommand::UploadRally(points.clone()));
        assert_eq!(s.cmd(VehicleCommand::ReadRally), Response::Mission(points));
        let target = s.at(from.0, from.1, 25.0);
        s.ok(VehicleCommand::Reposition {
            target,
            speed: None,
            yaw: None,
        });
        s.run(60.0, |_| ());
        s.ok(VehicleCommand::ReturnToLaunch);
        let mut top = 0.0_f64;
        s.run(200.0, |s| top = top.max(s.height()));
        let end = Vector3::new(lands.0, lands.1, 0.0);
        assert!(
            (s.pos - end).norm() < 0.05,
            "RTL_TYPE {rtl_type} from {from:?}: landed at {}",
            s.pos
        );
        assert!(!s.v.power.armed(), "disarmed after landing");
        assert!((top - 60.0).abs() < 1e-6, "return altitude {top}");
        assert_eq!(s.said("RTL: returning to rally point"), lands != (0.0, 0.0));
    }
}

fn waypoint(g: Geodetic, up: f32) -> MissionItem {
    MissionItem {
        frame: 6,
        command: NAV_WAYPOINT,
        autocontinue: true,
        params: [0.0, 1.0, 0.0, f32::NAN],
        x: (g.lat_deg * 1e7).round() as i32,
        y: (g.lon_deg * 1e7).round() as i32,
        z: up,
    }
}

#[test]
fn a_mission_at_25_m_asking_25_m_s_is_stored_clamped_with_a_warning_and_flown_home() {
    let mut s = Sim::new();
    let speed = MissionItem {
        frame: 2,
        command: DO_CHANGE_SPEED,
        autocontinue: true,
        params: [1.0, 25.0, -1.0, 0.0],
        x: 0,
        y: 0,
        z: f32::NAN,
    };
    let rtl = MissionItem {
        command: NAV_RETURN_TO_LAUNCH,
        params: [f32::NAN; 4],
        ..speed
    };
    let items = vec![
        waypoint(s.at(0.0, 0.0, 25.0), 25.0),
        speed,
        waypoint(s.at(200.0, 0.0, 25.0), 25.0),
        waypoint(s.at(200.0, 100.0, 25.0), 25.0),
        rtl,
    ];
    s.ok(VehicleCommand::UploadMission(items));
    assert!(
        s.said("Mission item 1: speed 25 m/s above MPC_XY_VEL_MAX"),
        "{:?}",
        s.texts
    );
    s.arm();
    s.ok(VehicleCommand::SetMode(FlightMode::Mission));
    let (xy, _, acc) = peaks(&mut s, 200.0);
    assert!((xy - 12.0).abs() < 1e-6, "flown at {xy} m/s");
    assert!(acc <= 3.0 + 1e-6);
    assert!(
        s.said("Mission speed 25 m/s above MPC_XY_VEL_MAX"),
        "{:?}",
        s.texts
    );
    assert!(
        !s.v.power.armed() && s.pos.norm() < 1e-6,
        "home and disarmed"
    );
}

#[test]
fn mavsdks_goto_in_the_climb_hold_then_reposition_flies_straight_there() {
    // MAVSDK's goto_location switches to Hold first, then sends DO_REPOSITION
    let mut s = Sim::new();
    s.set("MIS_TAKEOFF_ALT", 10.0);
    s.arm();
    s.ok(VehicleCommand::Takeoff { altitude: None });
    s.until(5.0, |s| s.height() > 1.0).unwrap();
    s.ok(VehicleCommand::SetMode(FlightMode::Hold));
    let target = s.at(200.0, 0.0, 20.0);
    s.ok(VehicleCommand::Reposition {
        target,
        speed: None,
        yaw: None,
    });
    assert_eq!(s.v.mode, FlightMode::Hold);
    let (xy, _, _) = peaks(&mut s, 60.0);
    assert!((xy - 5.0).abs() < 1e-6, "cruise {xy} m/s");
    let to = s.v.cfg.plane.to_ned(&target);
    assert!((s.pos - to).norm() < 1e-6);
}

/// A DO_ORBIT from `s`'s hover, as MAVSDK's do_orbit sends it.
fn orbit(s: &Sim, radius: f64, speed: f64, centre: Geodetic, yaw: f64) -> VehicleCommand {
    VehicleCommand::Orbit {
        radius: Some(radius),
        speed: Some(speed),
        yaw_behaviour: Some(yaw),
        center: Some((centre.lat_deg, centre.lon_deg)),
        altitude: Some(Altitude::Amsl(s.v.cfg.plane.origin().alt_m + s.height())),
    }
}

#[test]
fn an_orbit_of_10_m_at_2_m_s_flies_to_its_circle_and_round_it_in_orbit_mode() {
    let mut s = hovering(10.0);
    let centre = s.at(20.0, 0.0, 10.0);
    let c = orbit(&s, 10.0, 2.0, centre, 0.0);
    s.ok(c);
    assert_eq!(s.v.mode, FlightMode::Orbit);
    assert_eq!(
        s.v.mode.custom_mode(),
        (3 << 16) | (1 << 24),
        "PX4's POSCTL.ORBIT"
    );
    // 10 m to the circle's nearest point at MPC_XY_CRUISE, then round
    s.run(10.0, |_| {});
    let (mut worst, mut speed_sum, mut n) = (0.0_f64, 0.0, 0.0);
    let mut turned = 0.0;
    let mut prev: Option<Vector3<f64>> = None;
    s.run(35.0, |s| {
        let d = s.pos - Vector3::new(20.0, 0.0, s.pos.z);
        worst = worst.max((d.xy().norm() - 10.0).abs());
        speed_sum += s.vel.xy().norm();
        n += 1.0;
        if let Some(p) = prev {
            turned += (p.x * d.y - p.y * d.x).atan2(p.xy().dot(&d.xy()));
        }
        prev = Some(d);
        // the front to the centre (ORBIT_YAW_BEHAVIOUR 0)
        let to_centre = (-d.y).atan2(-d.x);
        let yaw = s.v.last_setpoint.unwrap().yaw;
        assert!(
            crate::control::geometry::wrap_pi(yaw - to_centre).abs() < 1e-6,
            "yaw {yaw} to the centre {to_centre}"
        );
    });
    assert!(worst < 1e-6, "off the circle by {worst} m");
    assert!((speed_sum / n - 2.0).abs() < 1e-6, "{} m/s", speed_sum / n);
    // 35 s at 2 m/s on 10 m: 7 rad, clockwise (seen from above)
    assert!((turned - 7.0).abs() < 0.01, "turned {turned} rad");
    assert!((s.height() - 10.0).abs() < 1e-6);
    let st =
        s.v.telemetry(s.t)
            .orbit
            .expect("ORBIT_EXECUTION_STATUS's data");
    assert_eq!(st.radius, 10.0);
}

#[test]
fn an_orbit_too_fast_for_its_radius_is_flown_at_px4s_2_m_s2() {
    let mut s = hovering(5.0);
    let centre = s.at(0.0, 0.0, 5.0);
    let c = orbit(&s, -2.0, 8.0, centre, 3.0);
    s.ok(c);
    s.run(20.0, |_| {});
    // v²/r ≤ 2 m/s²: 2 m/s on a 2 m circle, anticlockwise
    assert!(
        (s.vel.xy().norm() - 2.0).abs() < 1e-6,
        "{}",
        s.vel.xy().norm()
    );
    assert_eq!(s.v.telemetry(s.t).orbit.unwrap().radius, -2.0);
    // a mode change leaves the orbit: Hold where it is
    s.ok(VehicleCommand::Hold);
    assert!(s.v.telemetry(s.t).orbit.is_none());
}

#[test]
fn an_orbit_whose_circle_passes_through_the_vehicle_starts_circling_at_once() {
    let mut s = hovering(10.0);
    let centre = s.at(0.0, 10.0, 10.0);
    let c = orbit(&s, 10.0, 2.0, centre, 0.0);
    s.ok(c);
    s.run(5.0, |_| {});
    assert!(
        (s.vel.xy().norm() - 2.0).abs() < 1e-6,
        "{} m/s",
        s.vel.xy().norm()
    );
    let d = (s.pos - Vector3::new(0.0, 10.0, s.pos.z)).xy().norm();
    assert!((d - 10.0).abs() < 1e-6, "{d} m from the centre");
}

/// A FOLLOW_TARGET fix of a target `north`, `east` m from home on the ground, walking at
/// `vel` (NED, m/s), as MAVSDK's follow_me sends it.
fn target_fix(s: &Sim, north: f64, east: f64, vel: Vector3<f64>) -> VehicleCommand {
    VehicleCommand::FollowTargetFix(crate::vehicle::command::TargetPosition {
        at: s.at(north, east, 0.0),
        velocity: Some(vel),
    })
}

#[test]
fn follow_target_keeps_8_m_to_the_right_of_a_target_walking_north_at_1_m_s() {
    let mut s = hovering(10.0);
    s.set("FLW_TGT_DST", 8.0);
    s.set("FLW_TGT_HT", 10.0);
    s.set("FLW_TGT_FA", 90.0);
    s.ok(VehicleCommand::SetMode(FlightMode::FollowTarget));
    assert_eq!(
        s.v.mode.custom_mode(),
        (4 << 16) | (8 << 24),
        "PX4's AUTO.FOLLOW_TARGET"
    );
    // the walker starts 10 m west and 5 m south of the vehicle, fixes at 5 Hz
    let vel = Vector3::new(1.0, 0.0, 0.0);
    let start = (-5.0, -10.0);
    let (mut worst_d, mut worst_a, mut n) = (0.0_f64, 0.0_f64, 0);
    let (mut next_fix, mut jerk) = (0.0, 0.0_f64);
    let t0 = s.t.as_secs_f64();
    for _ in 0..60_000 {
        let e = s.t.as_secs_f64() - t0;
        let (north, east) = (start.0 + e, start.1);
        if e >= next_fix {
            let c = target_fix(&s, north, east, vel);
            s.ok(c);
            next_fix += 0.2;
        }
        let a0 = s.v.last_setpoint.map(|sp| sp.acceleration);
        s.step();
        if let (Some(a0), Some(sp)) = (a0, s.v.last_setpoint) {
            jerk = jerk.max((sp.acceleration - a0).norm() / DT);
        }
        if e > 30.0 {
            let off = s.pos.xy() - nalgebra::Vector2::new(north, east);
            worst_d = worst_d.max((off.norm() - 8.0).abs());
            // to the right of a target walking north: east of it
            worst_a = worst_a.max((off.y.atan2(off.x) - std::f64::consts::FRAC_PI_2).abs());
            n += 1;
        }
    }
    assert!(n > 20_000);
    // a continuous acceleration: MPC_JERK_AUTO at most
    assert!(jerk <= 4.0 + 1e-6, "jerk {jerk} m/s³");
    assert!(worst_d < 0.1, "distance off by {worst_d} m");
    assert!(
        worst_a.to_degrees() < 1.0,
        "angle off by {} deg",
        worst_a.to_degrees()
    );
    assert!((s.height() - 10.0).abs() < 1e-6, "{} m up", s.height());
    assert!((s.vel.xy() - vel.xy()).norm() < 0.05, "{}", s.vel);
    let st = s.v.follow_status(s.t).expect("following");
    assert!(!st.stale);
    // the fixes stop: 3 s later the target's estimate stands still, and so does the vehicle
    s.run(10.0, |_| {});
    assert!(s.v.follow_status(s.t).unwrap().stale);
    assert!(s.vel.norm() < 0.05, "still moving at {} m/s", s.vel.norm());
    assert_eq!(s.v.mode, FlightMode::FollowTarget, "PX4 stays in the mode");
    // Hold (MAVSDK's stop()) ends it where it is
    s.ok(VehicleCommand::Hold);
    assert!(s.v.follow_status(s.t).is_none());
}
