//! `step` against the plant with the default tuning: raw 1 m steps in x, y and up, then a 90°
//! yaw step. Each position step settles to 2 % within 3.5 s with overshoot < 10 %, no torque
//! stays at a limit for more than 0.3 s, and the yaw step loses at most 5 cm.
mod common;
use autopilot::control::{ControllerKind, Tuning};
use common::*;

fn check(kind: ControllerKind) {
    let log = fly(kind, &Tuning::default(), &steps());
    for (axis, t0) in STEP_TIMES[..3].iter().enumerate() {
        let size = if axis == 2 { -1.0 } else { 1.0 };
        let (settle, over) = step_response(&log, axis, *t0, t0 + 5.0, size);
        assert!(
            settle <= 3.5,
            "{kind:?} axis {axis}: 2 % settling {settle} s"
        );
        assert!(over < 0.10, "{kind:?} axis {axis}: overshoot {over}");
    }
    let at_limit = longest_at_limit(&log, 0.0, 0.22);
    assert!(
        at_limit <= 0.3,
        "{kind:?}: a torque sat at a limit for {at_limit} s"
    );
    let yaw_loss = max_over(&log, STEP_TIMES[3], 25.0, error);
    assert!(yaw_loss <= 0.05, "{kind:?}: the yaw step lost {yaw_loss} m");
    let yaw = log.last().unwrap().yaw;
    assert!(
        (yaw - std::f64::consts::FRAC_PI_2).abs() < 2f64.to_radians(),
        "{kind:?}: yaw {yaw}"
    );
}

#[test]
fn smdo_steps_settle_fast_without_overshoot() {
    check(ControllerKind::Smdo);
}
