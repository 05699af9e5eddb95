//! `hover` against the plant with the default tuning: take-off to 2 m and hold.
mod common;
use autopilot::control::{ControllerKind, Tuning};
use common::*;

#[test]
fn smdo_hover_holds_position_to_a_millimetre_with_equal_rotor_speeds() {
    let log = fly(ControllerKind::Smdo, &Tuning::default(), &hover(15.0));
    let err = max_over(&log, 10.0, 15.0, error);
    let spread = rotor_spread(&log, 10.0, 15.0);
    assert!(err < 1e-3, "position error over the last 5 s: {err} m");
    assert!(
        spread < 0.005,
        "rotor-speed spread over the last 5 s: {spread}"
    );
    assert!(
        !log.iter().any(|s| s.t > 1.0 && s.on_ground),
        "no ground contact after take-off"
    );
}

#[test]
fn pid_hover_holds_position_to_a_millimetre_with_equal_rotor_speeds() {
    let log = fly(ControllerKind::Pid, &Tuning::default(), &hover(15.0));
    let err = max_over(&log, 10.0, 15.0, error);
    let spread = rotor_spread(&log, 10.0, 15.0);
    assert!(err < 1e-3, "position error over the last 5 s: {err} m");
    assert!(
        spread < 0.005,
        "rotor-speed spread over the last 5 s: {spread}"
    );
}

#[test]
fn the_same_run_gives_the_same_commands_bit_for_bit() {
    let sc = hover(3.0);
    let a = fly(ControllerKind::Smdo, &Tuning::default(), &sc);
    let b = fly(ControllerKind::Smdo, &Tuning::default(), &sc);
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| x.torque_command == y.torque_command && x.position == y.position)
    );
}
