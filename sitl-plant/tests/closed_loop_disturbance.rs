//! Hover under the chapter's gusts and under a 50 % torque loss on rotor 1.
mod common;
use autopilot::control::{ControllerKind, Tuning};
use common::*;

/// Gust hover, judged from t = 2.5 s (after the 2 s take-off; the gusts start at 3 s).
fn gust_log(kind: ControllerKind) -> Vec<Sample> {
    let sc = gust_hover(10.0);
    fly(kind, &Tuning::default(), &sc)
}

#[test]
fn smdo_gust_peak_is_three_times_smaller_than_px4_pid() {
    let smdo = max_over(&gust_log(ControllerKind::Smdo), 2.5, 10.0, error);
    let pid = max_over(&gust_log(ControllerKind::Pid), 2.5, 10.0, error);
    assert!(3.0 * smdo <= pid, "peak error SMDO {smdo} m, PID {pid} m");
}

/// v̂ (≈ −disturbance, the correction the loop adds) against the wind's rate ẇ, 0.5 s after each
/// gust's peak (y at 3.75 s, z at 6.0 s), within 10 % of the gust's peak disturbance πA/T.
fn v_hat_error(log: &[Sample], t: f64, axis: usize, peak: f64) -> f64 {
    let wdot = (at(log, t + 0.001).wind[axis] - at(log, t - 0.001).wind[axis]) / 0.002;
    (at(log, t).v_hat_translation[axis] + wdot).abs() / peak
}

#[test]
fn translation_observer_tracks_the_y_gust() {
    let log = gust_log(ControllerKind::Smdo);
    let e = v_hat_error(&log, 4.25, 1, std::f64::consts::PI * 2.0 / 1.5);
    assert!(
        e <= 0.10,
        "y gust: |v̂ + ẇ| is {:.1} % of the peak",
        e * 100.0
    );
}

#[test]
fn translation_observer_tracks_the_z_gust() {
    let log = gust_log(ControllerKind::Smdo);
    let e = v_hat_error(&log, 6.5, 2, std::f64::consts::PI);
    assert!(
        e <= 0.10,
        "z gust: |v̂ + ẇ| is {:.1} % of the peak",
        e * 100.0
    );
}

#[test]
fn torque_loss_on_rotor_1_is_absorbed_and_its_torque_doubles() {
    let sc = rotor1_fault_hover();
    let log = fly(ControllerKind::Smdo, &Tuning::default(), &sc);
    let excursion = max_over(&log, 6.0, 15.0, error);
    assert!(excursion < 0.05, "excursion {excursion} m");
    let before = mean_over(&log, 5.0, 6.0, |s| s.torque_command[0]);
    let after = mean_over(&log, 12.0, 15.0, |s| s.torque_command[0]);
    assert!(
        (after / before - 2.0).abs() < 0.05,
        "torque {before} → {after} N·m"
    );
}
