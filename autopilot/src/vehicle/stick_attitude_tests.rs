//! The attitude stick modes on the vehicle's own clock: entered only with sticks, armed only
//! with the throttle at the bottom, the sticks' attitude, rates and thrust handed to the
//! controller, a landing on a low throttle, and the sticks' loss as in Position mode.

use crate::control::{ControlTarget, Orientation};
use crate::vehicle::command::{Response, VehicleCommand};
use crate::vehicle::failsafe::tests::Flight;
use crate::vehicle::manual::Sticks;
use crate::vehicle::mode::FlightMode;
use crate::vehicle::power::Motors;

fn sticks(roll: f64, pitch: f64, throttle: f64) -> VehicleCommand {
    VehicleCommand::ManualControl(Sticks {
        roll,
        pitch,
        throttle,
        yaw: 0.0,
    })
}

const ARM: VehicleCommand = VehicleCommand::Arm {
    arm: true,
    force: false,
};

/// What the controller is handed this tick.
fn target(f: &mut Flight) -> ControlTarget {
    let t = f.t;
    f.v.guide(t).expect("flying")
}

#[test]
fn the_attitude_modes_need_sticks_and_arm_only_with_the_throttle_at_the_bottom() {
    for (mode, label) in [
        (FlightMode::Stabilized, "Stabilized"),
        (FlightMode::Manual, "Manual"),
        (FlightMode::Acro, "Acro"),
    ] {
        let mut f = Flight::grounded();
        let r = f.v.command(VehicleCommand::SetMode(mode), f.t);
        assert_eq!(
            r,
            Response::TemporarilyRejected(format!(
                "Switching to {label} is currently not possible: no manual control input"
            ))
        );
        f.ok(sticks(0.0, 0.0, 0.0));
        f.ok(VehicleCommand::SetMode(mode));
        assert_eq!(
            f.v.command(ARM, f.t),
            Response::Denied("Arming denied: high throttle".into())
        );
        // PX4's "throttle low": below -0.8 of the stick
        f.ok(sticks(0.0, 0.0, -0.85));
        f.ok(ARM);
        f.ok(sticks(0.0, 0.0, -0.5));
        f.run(0.2);
        assert_eq!(f.v.power.motors(), Motors::Idle, "{label}: below hover");
        f.ok(sticks(0.0, 0.0, 0.6));
        f.run(0.05);
        assert_ne!(f.v.power.motors(), Motors::Idle, "{label}: above hover");
        assert_eq!(f.v.mode, mode);
    }
}

#[test]
fn stabilized_hands_the_controller_the_sticks_tilt_and_the_throttle_curves_thrust() {
    let mut f = Flight::hovering();
    f.ok(sticks(0.5, 0.0, 0.0));
    f.ok(VehicleCommand::SetMode(FlightMode::Stabilized));
    let hover = f.v.settings.thr_hover;
    let ControlTarget::Attitude(c) = target(&mut f) else {
        panic!("an attitude")
    };
    let Orientation::Attitude(q) = c.orientation else {
        panic!("{c:?}")
    };
    let (roll, pitch, _) = q.euler_angles();
    assert!(
        (roll.to_degrees() - 10.0).abs() < 1e-9,
        "half of 20°: {roll}"
    );
    assert!(pitch.abs() < 1e-9);
    assert!((c.thrust - hover).abs() < 1e-12, "centred throttle hovers");
    f.ok(sticks(0.0, 0.0, -1.0));
    let ControlTarget::Attitude(c) = target(&mut f) else {
        panic!()
    };
    assert!(
        (c.thrust - 0.08).abs() < 1e-12,
        "MPC_MANTHR_MIN at the bottom"
    );
    // Manual is flown as Stabilized
    f.ok(VehicleCommand::SetMode(FlightMode::Manual));
    let ControlTarget::Attitude(c) = target(&mut f) else {
        panic!()
    };
    assert!(matches!(c.orientation, Orientation::Attitude(_)));
}

#[test]
fn acro_hands_the_controller_body_rates_and_the_throttle_stick_as_thrust() {
    let mut f = Flight::hovering();
    f.ok(sticks(1.0, 0.0, 0.0));
    f.ok(VehicleCommand::SetMode(FlightMode::Acro));
    let ControlTarget::Attitude(c) = target(&mut f) else {
        panic!()
    };
    let Orientation::Rates(w) = c.orientation else {
        panic!("{c:?}")
    };
    assert!((w.x.to_degrees() - 100.0).abs() < 1e-9 && w.y == 0.0 && w.z == 0.0);
    assert_eq!(c.thrust, 0.5, "PX4's Acro: the stick itself");
    // back to Position: a trajectory again
    f.ok(VehicleCommand::SetMode(FlightMode::Position));
    assert!(matches!(target(&mut f), ControlTarget::Trajectory(_)));
}

#[test]
fn a_low_throttle_on_the_ground_lands_and_lost_sticks_fail_safe_as_in_position() {
    let mut f = Flight::hovering();
    f.ok(sticks(0.0, 0.0, -1.0));
    f.ok(VehicleCommand::SetMode(FlightMode::Stabilized));
    f.set("COM_RC_LOSS_T", 30.0);
    f.run(0.3);
    assert!(!f.said("Landing detected"), "2.5 m up: {:?}", f.texts);
    f.at = nalgebra::Vector3::zeros();
    // the land detector counts control periods (1 ms), one per 10 ms tick here, so PX4's
    // 0.5 s is 5 s of these ticks
    f.run(4.8);
    assert!(!f.said("Landing detected"));
    f.run(0.4);
    assert!(f.said("Landing detected"), "{:?}", f.texts);
    assert_eq!(f.v.power.motors(), Motors::Idle);
    assert_eq!(f.v.mode, FlightMode::Stabilized);
    // in the air, the sticks' silence is NAV_RCL_ACT's Return
    let mut f = Flight::hovering();
    f.ok(sticks(0.0, 0.0, 0.0));
    f.ok(VehicleCommand::SetMode(FlightMode::Acro));
    f.run(0.52);
    assert_eq!(f.v.mode, FlightMode::Rtl);
    assert!(f.said("Manual control lost for 0.5 s (COM_RC_LOSS_T): returning to launch"));
}
