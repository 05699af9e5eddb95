//! The position-loss failsafe on the vehicle's own clock: a vehicle held 2.5 m up (its
//! frame held there, so only the mode logic is under test) stops getting GNSS fixes.

use super::super::failsafe::tests::Flight;
use super::*;
use crate::control::Setpoint;
use crate::hal::SensorFrame;
use crate::vehicle::command::VehicleCommand;
use nalgebra::Vector3;

const TICK: f64 = 0.01;

/// Ticks `f` for `secs` with the last GNSS fix at `fix` (None: fresh every tick).
fn run(f: &mut Flight, secs: f64, fix: Option<TimeUs>) {
    for _ in 0..(secs / TICK).round() as u64 {
        f.t = f.t + TimeUs::from_secs_f64(TICK);
        let mut frame = SensorFrame::at_rest(f.t, f.at, f.v.cfg.model.gravity);
        frame.rotor_speed = [f.v.cfg.model.hover_speed(); 4];
        if let Some(t) = fix {
            frame.sampled.gnss = t;
        }
        f.v.tick(&frame, f.t);
        for e in f.v.drain_events() {
            if let crate::vehicle::command::VehicleEvent::StatusText(_, s) = e {
                f.texts.push(s);
            }
        }
    }
}

#[test]
fn hold_without_fixes_for_com_pos_fs_delay_descends_blind_and_refuses_hold() {
    let mut f = Flight::hovering();
    let fix = Some(f.t);
    run(&mut f, 0.99, fix);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(f.v.telemetry(f.t).health.gnss);
    run(&mut f, 0.03, fix);
    assert_eq!(f.v.mode, FlightMode::Land);
    assert!(f.v.alarms.failsafe() && f.v.blind_descent);
    assert!(!f.v.telemetry(f.t).health.gnss);
    assert!(f.said("No valid local position estimate"));
    assert!(f.said("Failsafe activated: Autopilot disengaged, switching to Descend"));
    for (cmd, mode) in [
        (VehicleCommand::Hold, "Hold"),
        (VehicleCommand::ReturnToLaunch, "Return"),
        (VehicleCommand::SetMode(FlightMode::Mission), "Mission"),
    ] {
        match f.v.command(cmd, f.t) {
            Response::TemporarilyRejected(why) => assert!(
                why.starts_with(&format!(
                    "Switching to mode '{mode}' is currently not possible"
                )),
                "{why}"
            ),
            r => panic!("{mode}: {r:?}"),
        }
    }
    assert_eq!(f.v.mode, FlightMode::Land);
    // the controller sees no horizontal error: it is told it is where the setpoint is
    let sp = Setpoint {
        position: Vector3::new(3.0, -4.0, -2.0),
        velocity: Vector3::new(0.5, 0.0, 0.7),
        acceleration: Vector3::zeros(),
        yaw: 0.0,
    };
    let cf = f.v.control_frame(&ControlTarget::Trajectory(sp));
    assert_eq!(cf.position, Vector3::new(3.0, -4.0, f.at.z));
    assert_eq!(cf.velocity, Vector3::new(0.5, 0.0, 0.0));
    // fixes again: the failsafe ends in Hold where the vehicle is
    f.texts.clear();
    run(&mut f, 0.02, None);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(!f.v.alarms.failsafe());
    assert!(f.said("Local position estimate valid again"));
    let cf = f.v.control_frame(&ControlTarget::Trajectory(sp));
    assert_eq!(cf.position, f.at);
}

#[test]
fn a_landing_under_way_goes_on_blind_and_nothing_acts_on_the_ground() {
    let mut f = Flight::hovering();
    f.ok(VehicleCommand::Land);
    let fix = Some(f.t);
    run(&mut f, 1.02, fix);
    assert_eq!(f.v.mode, FlightMode::Land);
    assert!(f.v.alarms.failsafe() && f.v.blind_descent);

    let mut g = Flight::grounded();
    let fix = Some(g.t);
    run(&mut g, 1.5, fix);
    assert!(!g.v.alarms.failsafe());
    assert!(g.said("No valid local position estimate"));
    g.ok(VehicleCommand::Arm {
        arm: true,
        force: false,
    });
    assert!(matches!(
        g.v.command(VehicleCommand::Takeoff { altitude: None }, g.t),
        Response::TemporarilyRejected(_)
    ));
}

#[test]
fn position_mode_falls_back_to_altitude_or_descends_as_com_posctl_navl_says() {
    use crate::vehicle::manual::Sticks;
    for (navl, mode, action) in [
        (0.0, FlightMode::Altitude, "Altitude"),
        (1.0, FlightMode::Land, "Descend"),
    ] {
        let mut f = Flight::hovering();
        f.set("COM_POSCTL_NAVL", navl);
        let sticks = VehicleCommand::ManualControl(Sticks::CENTRED);
        f.ok(sticks.clone());
        f.ok(VehicleCommand::SetMode(FlightMode::Position));
        let fix = Some(f.t);
        // the sticks keep coming (COM_RC_LOSS_T 0.5 s) while the fixes do not
        for secs in [0.4, 0.4, 0.22] {
            run(&mut f, secs, fix);
            f.ok(sticks.clone());
        }
        assert_eq!(f.v.mode, mode, "COM_POSCTL_NAVL {navl}");
        assert!(f.v.alarms.failsafe());
        let said = format!("Failsafe activated: Autopilot disengaged, switching to {action}");
        assert!(f.said(&said), "{:?}", f.texts);
        // Altitude flies on without a position; a switch back to Position is refused
        assert!(matches!(
            f.v.command(VehicleCommand::SetMode(FlightMode::Position), f.t),
            Response::TemporarilyRejected(_)
        ));
    }
}
