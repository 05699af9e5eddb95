//! The stick modes' rules on the vehicle's own clock: entered only with sticks, armed only
//! with the throttle low enough, a throttle up takes off, and the sticks' silence for
//! COM_RC_LOSS_T is NAV_RCL_ACT's failsafe.

use crate::vehicle::command::{Response, VehicleCommand};
use crate::vehicle::failsafe::tests::Flight;
use crate::vehicle::manual::Sticks;
use crate::vehicle::mode::FlightMode;
use crate::vehicle::power::Motors;

fn sticks(throttle: f64) -> VehicleCommand {
    VehicleCommand::ManualControl(Sticks {
        throttle,
        ..Sticks::CENTRED
    })
}

const ARM: VehicleCommand = VehicleCommand::Arm {
    arm: true,
    force: false,
};

#[test]
fn position_mode_needs_sticks_and_arming_in_it_a_throttle_at_most_above_centre() {
    let mut f = Flight::grounded();
    let r =
        f.v.command(VehicleCommand::SetMode(FlightMode::Position), f.t);
    assert_eq!(
        r,
        Response::TemporarilyRejected(
            "Switching to Position is currently not possible: no manual control input".into()
        )
    );
    f.ok(sticks(1.0));
    f.ok(VehicleCommand::SetMode(FlightMode::Position));
    let r = f.v.command(ARM, f.t);
    assert_eq!(
        r,
        Response::Denied("Arming denied: throttle above center".into())
    );
    // 0.2 above the centre is still "not above"
    f.ok(sticks(0.2));
    f.ok(ARM);
    assert_eq!(f.v.mode, FlightMode::Position);
    f.run(0.2);
    assert_eq!(
        f.v.power.motors(),
        Motors::Idle,
        "a centred throttle stays down"
    );
    f.ok(sticks(0.8));
    f.run(0.05);
    assert_ne!(f.v.power.motors(), Motors::Idle, "throttle up takes off");
    assert_eq!(f.v.mode, FlightMode::Position);
}

#[test]
fn arming_in_a_stick_mode_without_sticks_is_refused_and_the_mode_survives_a_disarm() {
    let mut f = Flight::grounded();
    f.ok(sticks(0.0));
    f.ok(VehicleCommand::SetMode(FlightMode::Altitude));
    f.run(1.0);
    let r = f.v.command(ARM, f.t);
    assert_eq!(
        r,
        Response::Denied("Arming denied: no manual control input".into())
    );
    f.ok(sticks(-1.0));
    f.ok(ARM);
    f.ok(VehicleCommand::Arm {
        arm: false,
        force: false,
    });
    assert_eq!(f.v.mode, FlightMode::Altitude);
}

/// Hovering in Position mode with sticks last sent at the start.
fn in_position() -> Flight {
    let mut f = Flight::hovering();
    f.ok(sticks(0.0));
    f.ok(VehicleCommand::SetMode(FlightMode::Position));
    f
}

#[test]
fn sticks_silent_for_com_rc_loss_t_return_to_launch_by_default() {
    let mut f = in_position();
    f.run(0.49);
    assert_eq!(f.v.mode, FlightMode::Position);
    f.run(0.03);
    assert_eq!(f.v.mode, FlightMode::Rtl);
    assert!(
        f.said("Manual control lost for 0.5 s (COM_RC_LOSS_T): returning to launch"),
        "{:?}",
        f.texts
    );
    assert!(f.v.alarms.failsafe());
    f.ok(sticks(0.0));
    f.run(0.01);
    assert!(f.said("Manual control regained"));
    // the pilot takes over again
    f.ok(VehicleCommand::SetMode(FlightMode::Position));
    assert!(!f.v.alarms.failsafe());
}

#[test]
fn nav_rcl_act_and_com_rcl_except_choose_what_a_loss_does() {
    let mut f = in_position();
    f.set("NAV_RCL_ACT", 1.0);
    f.set("COM_RC_LOSS_T", 2.0);
    f.run(1.9);
    assert_eq!(f.v.mode, FlightMode::Position);
    f.run(0.2);
    assert_eq!(f.v.mode, FlightMode::Hold);
    // Hold excepted (bit 1): a loss in Hold only reports
    let mut f = Flight::hovering();
    f.set("COM_RCL_EXCEPT", 2.0);
    f.ok(sticks(0.0));
    f.run(1.0);
    assert_eq!(f.v.mode, FlightMode::Hold);
    assert!(
        f.said("no action in this mode (COM_RCL_EXCEPT)"),
        "{:?}",
        f.texts
    );
    // sticks that stopped before the arming are no failsafe
    let mut f = Flight::grounded();
    f.ok(sticks(0.0));
    f.run(1.0);
    f.texts.clear();
    f.ok(ARM);
    f.ok(VehicleCommand::Takeoff { altitude: None });
    f.run(2.0);
    assert!(!f.said("Manual control lost"), "{:?}", f.texts);
    assert!(f.v.flying() && !f.v.alarms.failsafe());
}

#[test]
fn position_mode_asked_for_in_the_spool_up_sits_landed_and_disarms() {
    let mut f = Flight::grounded();
    f.at = nalgebra::Vector3::zeros();
    // the sticks are sent once here: keep them fresh for the whole test
    f.set("COM_RC_LOSS_T", 30.0);
    f.ok(sticks(0.0));
    f.ok(ARM);
    f.ok(VehicleCommand::Takeoff { altitude: None });
    f.ok(VehicleCommand::SetMode(FlightMode::Position));
    // the stick trajectory steps at the control period (1 ms) once per 10 ms tick here, so
    // PX4's 0.5 s touchdown time is 5 s of these ticks
    f.run(6.0);
    assert!(f.said("Landing detected"), "{:?}", f.texts);
    f.run(2.5);
    assert!(!f.v.power.armed(), "COM_DISARM_LAND after the touchdown");
    assert_eq!(f.v.mode, FlightMode::Position);
}
