//! Scratch: prints the figures of every closed-loop case (run with --nocapture, --ignored).
mod common;
use autopilot::control::{ControllerKind, Tuning};
use common::*;

#[test]
#[ignore = "exploration: prints the single-vehicle figures of the default tuning (--release -- --ignored --nocapture); the asserted versions are in closed_loop_*.rs"]
fn print_figures() {
    let t = Tuning::default();
    for kind in [ControllerKind::Smdo, ControllerKind::Pid] {
        let log = fly(kind, &t, &hover(15.0));
        println!(
            "{kind:?} hover: err last5 {:.2e} m, spread {:.3e}, max tilt {:.1}°, peak err {:.3}",
            max_over(&log, 10.0, 15.0, error),
            rotor_spread(&log, 10.0, 15.0),
            max_over(&log, 0.0, 15.0, |s| s.tilt).to_degrees(),
            max_over(&log, 0.0, 15.0, error)
        );
        let log = fly(kind, &t, &steps());
        for (i, t0) in STEP_TIMES[..3].iter().enumerate() {
            let size = if i == 2 { -1.0 } else { 1.0 };
            let (ts, os) = step_response(&log, i, *t0, t0 + 5.0, size);
            println!(
                "{kind:?} step axis {i}: settle {ts:.2} s, overshoot {:.1} %",
                os * 100.0
            );
        }
        println!(
            "{kind:?} yaw step: max err {:.3} m, final yaw {:.1}°, at-limit {:.3} s",
            max_over(&log, 20.0, 25.0, error),
            log.last().unwrap().yaw.to_degrees(),
            longest_at_limit(&log, 0.0, 0.22)
        );
    }
}

#[test]
#[ignore = "exploration: prints gust and fault figures; asserted in closed_loop_disturbance.rs"]
fn print_disturbance_figures() {
    let t = Tuning::default();
    for kind in [ControllerKind::Smdo, ControllerKind::Pid] {
        let sc = gust_hover(15.0);
        let log = fly(kind, &t, &sc);
        println!(
            "{kind:?} gust: peak err t>=2.5 {:.4} m (h {:.4} v {:.4}), t>=0 {:.4}, max tilt {:.1}°",
            max_over(&log, 2.5, 15.0, error),
            max_over(&log, 2.5, 15.0, |s| (s.position - s.command).xy().norm()),
            max_over(&log, 2.5, 15.0, |s| (s.position.z - s.command.z).abs()),
            max_over(&log, 0.0, 15.0, error),
            max_over(&log, 0.0, 15.0, |s| s.tilt).to_degrees()
        );
        for tc in [4.25, 6.5, 3.75, 6.0] {
            let a = at(&log, tc - 0.001);
            let b = at(&log, tc + 0.001);
            let wdot = (b.wind - a.wind) / 0.002;
            let s = at(&log, tc);
            println!(
                "   t={tc}: wdot {:.3?} v̂ {:.3?}",
                wdot.as_slice(),
                s.v_hat_translation.as_slice()
            );
        }
        let sc = rotor1_fault_hover();
        let log = fly(kind, &t, &sc);
        let before = mean_over(&log, 5.0, 6.0, |s| s.torque_command[0]);
        let after = mean_over(&log, 12.0, 15.0, |s| s.torque_command[0]);
        println!(
            "{kind:?} fault: excursion {:.4} m, torque {before:.4} -> {after:.4} (x{:.3}), max tilt {:.1}°",
            max_over(&log, 6.0, 15.0, error),
            after / before,
            max_over(&log, 6.0, 15.0, |s| s.tilt).to_degrees()
        );
    }
}

fn gust_peak(kind: ControllerKind, t: &Tuning) -> (f64, f64, f64) {
    let sc = gust_hover(10.0);
    let log = fly(kind, t, &sc);
    let v = at(&log, 6.5).v_hat_translation.z;
    (
        max_over(&log, 2.5, 10.0, error),
        max_over(&log, 0.0, 10.0, |s| s.tilt).to_degrees(),
        v,
    )
}

#[test]
#[ignore = "exploration: prints the gust peak for tuning variants, for the search; asserts nothing"]
fn print_gust_variants() {
    let base = Tuning::default();
    let mut variants: Vec<(&str, Tuning)> = vec![("default", base)];
    let mut t = base;
    t.attitude_reference.k_r = 30.0;
    t.attitude_reference.k_w = 120.0;
    t.attitude_reference.jerk_max = 300.0;
    t.attitude_reference.accel_max = 25.0;
    t.attitude_reference.rate_max = 2.5;
    variants.push(("fast ref", t));
    let mut t2 = t;
    t2.attitude.omega_tilt = 20.0;
    variants.push(("fast ref + ω_a 20", t2));
    let mut t3 = t2;
    t3.rotor.omega = 85.0;
    variants.push(("fast ref + ω_a 20 + ω_r 85", t3));
    let mut t4 = t3;
    t4.translation.omega_xy = 1.0;
    t4.translation.omega_z = 1.0;
    t4.translation.observer_xy.beta = 80.0;
    t4.translation.observer_xy.tau = 0.005;
    t4.attitude.alpha_max = 1e3;
    t4.attitude_reference.rate_feed_forward = false;
    variants.push(("prototype hover tuning", t4));
    let mut t5 = t3;
    t5.attitude.omega_tilt = 8.0;
    t5.rotor.omega = 40.0;
    variants.push(("fast ref + ω_a 8 + ω_r 40", t5));
    for (name, t) in &variants {
        let (p, tilt, v) = gust_peak(ControllerKind::Smdo, t);
        println!("{name:32}: gust peak {p:.4} m, max tilt {tilt:.1}°, v̂z(6.5) {v:.3}");
    }
}

#[test]
#[ignore = "exploration: prints noisy-sensor hover, step and Dryden figures of two attitude-reference tunings, for the search; asserts nothing"]
fn print_noise_variants() {
    let base = Tuning::default();
    let mut fast = base;
    fast.attitude_reference.k_r = 30.0;
    fast.attitude_reference.k_w = 120.0;
    fast.attitude_reference.jerk_max = 300.0;
    fast.attitude_reference.accel_max = 25.0;
    fast.attitude_reference.rate_max = 2.5;
    for (name, t) in [("default", base), ("fast ref", fast)] {
        for kind in [ControllerKind::Smdo, ControllerKind::Pid] {
            let log = fly(kind, &t, &robust_case(true, 1.0, [1.0; 3], None));
            let log2 = fly(kind, &t, &robust_case(false, 1.0, [1.0; 3], None));
            let sc3 = robust_case(true, 1.0, [1.0; 3], Some(1));
            let log3 = fly(kind, &t, &sc3);
            println!(
                "{name} {kind:?} noisy hover: max err t>3 {:.3}, max tilt {:.1}; step: max err {:.3}, at-limit {:.3}s; dryden1: max err {:.3} tilt {:.1}",
                max_over(&log, 3.0, 15.0, error),
                max_over(&log, 0.0, 15.0, |s| s.tilt).to_degrees(),
                max_over(&log2, 3.0, 25.0, |s| (s.position - s.reference).norm()),
                longest_at_limit(&log2, 0.0, 0.22),
                max_over(&log3, 3.0, 15.0, error),
                max_over(&log3, 0.0, 15.0, |s| s.tilt).to_degrees()
            );
        }
    }
}

#[test]
#[ignore = "exploration: prints a trace of the 0.8× mass case with and without sensor noise, for debugging; the ±20 % mass cases are scored by the robustness matrix (closed_loop_robustness.rs, x4 sim --sweep)"]
fn print_light_mass() {
    for noisy in [false, true] {
        let mut sc = robust_case(true, 0.8, [1.0; 3], None);
        if !noisy {
            sc.scenario.sensors = sitl_plant::harness::scenario::SensorChoice::Ideal;
        }
        let log = fly(ControllerKind::Smdo, &Tuning::default(), &sc);
        for s in log.iter().step_by(500) {
            println!(
                "noisy {noisy} t {:.1} p {:.3?} tilt {:.1} w {:.0?} tau {:.3?} vhat {:.2?}",
                s.t,
                s.position.as_slice(),
                s.tilt.to_degrees(),
                s.rotor_speed,
                s.torque_command,
                s.v_hat_translation.as_slice()
            );
        }
    }
}

#[test]
#[ignore = "exploration: prints the bandwidth-matched PID's figures, for comparison; asserts nothing"]
fn print_matched_pid() {
    let mut t = Tuning::default();
    t.pid = autopilot::control::PidTuning::bandwidth_matched(
        t.translation.omega_xy,
        t.translation.omega_z,
        t.attitude.omega_tilt,
        t.attitude.omega_yaw,
    );
    let log = fly(ControllerKind::Pid, &t, &hover(15.0));
    println!(
        "matched PID hover: err last5 {:.2e} m, max tilt {:.1}°",
        max_over(&log, 10.0, 15.0, error),
        max_over(&log, 0.0, 15.0, |s| s.tilt).to_degrees()
    );
    let log = fly(ControllerKind::Pid, &t, &steps());
    for (i, t0) in STEP_TIMES[..3].iter().enumerate() {
        let size = if i == 2 { -1.0 } else { 1.0 };
        let (ts, os) = step_response(&log, i, *t0, t0 + 5.0, size);
        println!(
            "matched PID step axis {i}: settle {ts:.2} s, overshoot {:.1} %",
            os * 100.0
        );
    }
    println!(
        "matched PID yaw: final {:.1}°, loss {:.3} m",
        log.last().unwrap().yaw.to_degrees(),
        max_over(&log, 20.0, 25.0, error)
    );
    let (p, tilt, _) = gust_peak(ControllerKind::Pid, &t);
    println!("matched PID gust peak {p:.4} m, max tilt {tilt:.1}°");
}
