//! The link-loss failsafes on the vehicle's own clock: a vehicle hovering 2.5 m up (its
//! sensor frame held there, so only the mode logic is under test) loses its ground station,
//! its offboard stream or its formation leader, and must do what the parameters say, when
//! they say, and say so.

use super::*;
use crate::control::{AirframeModel, ControllerKind, Tuning};
use crate::hal::{SensorFrame, TimeUs};
use crate::vehicle::command::{Response, Severity, VehicleCommand, VehicleEvent};
use crate::vehicle::params::MAV_PARAM_TYPE_REAL32;
use crate::vehicle::{OffboardSetpoint, TangentPlane, VehicleConfig};
use nalgebra::Vector3;

/// Tick period of these tests, s (coarser than the control period: only modes are checked).
const TICK: f64 = 0.01;

pub(crate) struct Flight {
    pub(crate) v: Vehicle,
    pub(crate) t: TimeUs,
    pub(crate) at: Vector3<f64>,
    pub(crate) texts: Vec<String>,
}

impl Flight {
    /// A vehicle armed and flying in Hold 2.5 m above home.
    pub(crate) fn hovering() -> Flight {
        let mut f = Flight::grounded();
        f.ok(VehicleCommand::Arm {
            arm: true,
            force: false,
        });
        f.ok(VehicleCommand::Takeoff { altitude: None });
        f.run(0.1);
        assert!(f.v.flying());
        f.ok(VehicleCommand::Hold);
        f.texts.clear();
        f
    }

    /// A vehicle on the ground at home, disarmed.
    pub(crate) fn grounded() -> Flight {
        let mut v = Vehicle::new(VehicleConfig {
            system_id: 1,
            controller: ControllerKind::Smdo,
            model: AirframeModel::x4(),
            tuning: Tuning::default(),
            dt: 0.001,
            plane: TangentPlane::default(),
            host_params: Vec::new(),
        });
        Flight {
            v: {
                let g = v.cfg.model.gravity;
                v.tick(
                    &SensorFrame::at_rest(TimeUs::ZERO, Vector3::zeros(), g),
                    TimeUs::ZERO,
                );
                v
            },
            t: TimeUs::ZERO,
            at: Vector3::new(0.0, 0.0, -2.5),
            texts: Vec::new(),
        }
    }

    pub(crate) fn ok(&mut self, cmd: VehicleCommand) {
        let r = self.v.command(cmd.clone(), self.t);
        assert_eq!(r, Response::Accepted, "{cmd:?}");
    }

    pub(crate) fn set(&mut self, name: &str, value: f32) {
        self.ok(VehicleCommand::SetParam {
            name: name.into(),
            mav_type: MAV_PARAM_TYPE_REAL32,
            raw: value,
        });
    }

    /// Ticks for `secs` s at the hover point; collects status texts.
    pub(crate) fn run(&mut self, secs: f64) {
        let steps = (secs / TICK).round() as u64;
        for _ in 0..steps {
            self.t = self.t + TimeUs::from_secs_f64(TICK);
            let mut frame = SensorFrame::at_rest(self.t, self.at, self.v.cfg.model.gravity);
            frame.rotor_speed = [self.v.cfg.model.hover_speed(); 4];
            self.v.tick(&frame, self.t);
            for e in self.v.drain_events() {
                if let VehicleEvent::StatusText(_, s) = e {
                    self.texts.push(s);
                }
            }
        }
    }

    pub(crate) fn said(&self, part: &str) -> bool {
        self.texts.iter().any(|t| t.contains(part))
    }
}

#[test]
fn ground_station_loss_returns_after_com_dl_loss_t_only_once_a_gcs_was_heard() {
    let mut f = Flight::hovering();
    f.set("NAV_DLL_ACT", 2.0);
    // no ground station ever heard: 30 s of silence do nothing
    f.run(30.0);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(!f.said("Ground station"));
    f.ok(VehicleCommand::Heartbeat(PeerKind::GroundStation));
    // COM_DL_LOSS_T is 10 s: still holding at 9.9 s of silence, returning by 10.1 s
    f.run(9.9);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(!f.v.alarms.failsafe());
    f.run(0.2);
    assert_eq!(f.v.mode, FlightMode::Rtl);
    assert!(f.v.alarms.failsafe());
    assert!(f.said("Ground station link lost for 10.0 s (COM_DL_LOSS_T): returning to launch"));
    f.ok(VehicleCommand::Heartbeat(PeerKind::GroundStation));
    assert!(
        f.v.drain_events().any(|e| e
            == VehicleEvent::StatusText(Severity::Info, "Ground station link regained".into()))
    );
}

#[test]
fn each_nav_dll_act_value_flies_its_action_and_zero_only_reports() {
    for (act, mode) in [
        (0.0, FlightMode::Hold),
        (1.0, FlightMode::Hold),
        (2.0, FlightMode::Rtl),
        (3.0, FlightMode::Land),
    ] {
        let mut f = Flight::hovering();
        f.set("NAV_DLL_ACT", act);
        f.set("COM_DL_LOSS_T", 5.0);
        f.ok(VehicleCommand::Heartbeat(PeerKind::GroundStation));
        f.run(5.1);
        assert_eq!(f.v.mode, mode, "NAV_DLL_ACT {act}");
        assert_eq!(f.v.alarms.failsafe(), act > 0.0, "NAV_DLL_ACT {act}");
        assert!(f.said("Ground station link lost for 5.0 s"));
    }
    // out of PX4's range for this vehicle: refused, naming the parameter
    let mut f = Flight::hovering();
    let r = f.v.command(
        VehicleCommand::SetParam {
            name: "NAV_DLL_ACT".into(),
            mav_type: MAV_PARAM_TYPE_REAL32,
            raw: 5.0,
        },
        f.t,
    );
    assert!(
        r.reason().is_some_and(|w| w.contains("NAV_DLL_ACT")),
        "{r:?}"
    );
}

fn offboard(f: &mut Flight) {
    let sp = OffboardSetpoint {
        position: Some(Vector3::new(0.0, 0.0, -2.5)),
        ..Default::default()
    };
    f.ok(VehicleCommand::Setpoint(sp));
}

#[test]
fn offboard_setpoints_lost_for_com_of_loss_t_hold() {
    let mut f = Flight::hovering();
    offboard(&mut f);
    f.ok(VehicleCommand::SetMode(FlightMode::Offboard));
    for _ in 0..50 {
        offboard(&mut f);
        f.run(0.1);
    }
    assert_eq!(f.v.mode, FlightMode::Offboard, "{:?}", f.texts);
    // COM_OF_LOSS_T is 1 s; the last setpoint is 0.1 s old
    f.run(0.85);
    assert_eq!(f.v.mode, FlightMode::Offboard);
    f.run(0.1);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(f.v.alarms.failsafe() && f.said("Offboard setpoints lost for 1.0 s"));
}

/// A level attitude on MPC_THR_HOVER (SET_ATTITUDE_TARGET).
fn level(f: &Flight) -> VehicleCommand {
    VehicleCommand::AttitudeSetpoint(crate::control::AttitudeCommand {
        orientation: crate::control::Orientation::Attitude(nalgebra::UnitQuaternion::identity()),
        thrust: f.v.settings.thr_hover,
    })
}

#[test]
fn an_attitude_stream_starts_offboard_and_its_loss_holds_as_a_position_stream() {
    let mut f = Flight::hovering();
    let r =
        f.v.command(VehicleCommand::SetMode(FlightMode::Offboard), f.t);
    assert!(
        r.reason()
            .is_some_and(|w| w.contains("no setpoint received")),
        "{r:?}"
    );
    f.ok(level(&f));
    f.ok(VehicleCommand::SetMode(FlightMode::Offboard));
    for _ in 0..20 {
        f.ok(level(&f));
        f.run(0.1);
    }
    assert_eq!(f.v.mode, FlightMode::Offboard, "{:?}", f.texts);
    // no position setpoint while the attitude is flown: nothing to report as a target
    assert_eq!(f.v.telemetry(f.t).target, None);
    f.run(0.85);
    assert_eq!(f.v.mode, FlightMode::Offboard);
    f.run(0.1);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(f.v.alarms.failsafe() && f.said("Offboard setpoints lost for 1.0 s"));
}

#[test]
fn attitude_setpoints_that_cannot_be_flown_are_refused_saying_why() {
    let mut f = Flight::hovering();
    let attitude = |thrust: f64, orientation| {
        VehicleCommand::AttitudeSetpoint(crate::control::AttitudeCommand {
            orientation,
            thrust,
        })
    };
    let level = crate::control::Orientation::Attitude(nalgebra::UnitQuaternion::identity());
    let spin = |w: f64| crate::control::Orientation::Rates(Vector3::new(0.0, 0.0, w));
    for (cmd, why) in [
        (attitude(1.2, level), "thrust 1.2 is outside 0..1"),
        (attitude(-0.1, level), "thrust -0.1 is outside 0..1"),
        (attitude(f64::NAN, level), "thrust is not a number"),
        (attitude(0.5, spin(f64::NAN)), "body rate is not a number"),
        (
            attitude(0.5, spin(5.0)),
            "body rate 286 deg/s beyond 220 deg/s",
        ),
    ] {
        let r = f.v.command(cmd, f.t);
        assert_eq!(
            r,
            Response::Denied(format!("Offboard setpoint rejected: {why}"))
        );
    }
    // none of them counts as a setpoint: offboard still has nothing to follow
    assert!(f.v.command(VehicleCommand::SetMode(FlightMode::Offboard), f.t) != Response::Accepted);
}

/// Follows a leader in Offboard for 5 s: a setpoint every 10 ms, its heartbeat every second.
fn follow(f: &mut Flight) {
    offboard(f);
    f.ok(VehicleCommand::SetMode(FlightMode::Offboard));
    for i in 0..500 {
        if i % 100 == 0 {
            f.ok(VehicleCommand::Heartbeat(PeerKind::FormationLeader));
        }
        offboard(f);
        f.run(0.01);
    }
}

#[test]
fn a_lost_formation_leader_makes_followers_hold_then_land() {
    let mut f = Flight::hovering();
    follow(&mut f);
    // the leader's last heartbeat was 1 s ago, its last setpoint 0.01 s ago: offboard loss
    // holds 1 s later, the leader loss (FMN_LDR_LOSS_T, 3 s after its last heartbeat, so
    // 2 s from now) arms the landing, and FMN_LDR_LAND_T 10 s later it lands
    f.run(1.1);
    assert_eq!(f.v.mode, FlightMode::Hold);
    f.run(0.8);
    assert!(!f.said("Formation leader lost"));
    f.run(0.2);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(f.said("Formation leader lost for 3.0 s (FMN_LDR_LOSS_T): holding, landing in 10.0 s"));
    f.run(9.8);
    assert_eq!(f.v.mode, FlightMode::Hold, "{:?}", f.texts);
    f.run(0.2);
    assert_eq!(f.v.mode, FlightMode::Land);
    assert!(f.v.alarms.failsafe() && f.said("landing after 10.0 s in Hold"));
}

#[test]
fn the_leader_back_or_the_operator_in_charge_cancels_the_landing() {
    let mut f = Flight::hovering();
    follow(&mut f);
    f.run(4.0);
    assert!(f.said("holding, landing in 10.0 s"));
    f.ok(VehicleCommand::Heartbeat(PeerKind::FormationLeader));
    assert!(
        f.v.drain_events()
            .any(|e| e
                == VehicleEvent::StatusText(Severity::Info, "Formation leader regained".into()))
    );
    f.run(15.0);
    assert_eq!(f.v.mode, FlightMode::Hold);

    let mut f = Flight::hovering();
    follow(&mut f);
    f.run(4.0);
    // the operator takes over: Hold by command clears the failsafe, no landing follows
    f.ok(VehicleCommand::Hold);
    f.run(15.0);
    assert_eq!(f.v.mode, FlightMode::Hold);

    // a vehicle that was not following (Hold by the operator before the leader went quiet)
    let mut f = Flight::hovering();
    f.ok(VehicleCommand::Heartbeat(PeerKind::FormationLeader));
    f.run(15.0);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(f.said("Formation leader lost for 3.0 s") && !f.said("landing"));
}
