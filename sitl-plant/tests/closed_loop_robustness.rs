//! The robustness matrix of issue 3 with the default tuning and typical sensor noise: mass and
//! each inertia axis at −20 %, 0 and +20 % (all 81 combinations) and 10 Dryden "light" seeds,
//! each for `hover` and `step`. No tumble (tilt ≤ 60°), no ground contact after take-off, and at
//! most 0.3 m RMS from the tracked reference after take-off.
#[path = "closed_loop_support.rs"]
mod support;
use autopilot::control::{ControllerKind, Tuning};
use rayon::prelude::*;
use support::*;

fn run_matrix(kind: ControllerKind) -> Vec<(String, Robustness)> {
    let t = Tuning::default();
    robustness_matrix()
        .into_par_iter()
        .map(|(name, sc)| (name, robustness(&fly(kind, &t, &sc))))
        .collect()
}

fn report(kind: ControllerKind) -> usize {
    let rows = run_matrix(kind);
    let mut fails = 0;
    for (name, r) in &rows {
        let bad = r.tumbled || r.ground_contact || r.rms > 0.3;
        fails += bad as usize;
        if bad {
            println!(
                "{kind:?} FAIL {name}: rms {:.3} m, max tilt {:.1}°, ground {}",
                r.rms,
                r.max_tilt.to_degrees(),
                r.ground_contact
            );
        }
    }
    let worst = rows.iter().map(|(_, r)| r.rms).fold(0.0, f64::max);
    let tilt = rows.iter().map(|(_, r)| r.max_tilt).fold(0.0, f64::max);
    println!(
        "{kind:?}: {fails} of {} cases fail; worst RMS {worst:.3} m, worst tilt {:.1}°",
        rows.len(),
        tilt.to_degrees()
    );
    fails
}

/// The matrix's corners (mass and all inertia axes together at ±20 %) and two Dryden seeds,
/// hover only: a subset cheap enough for every `cargo test`.
#[test]
fn smdo_flies_the_matrix_corners_with_sensor_noise() {
    let t = Tuning::default();
    let mut cases = Vec::new();
    for m in [0.8, 1.2] {
        for i in [0.8, 1.2] {
            cases.push((format!("m{m} I{i}"), robust_case(true, m, [i; 3], None)));
        }
    }
    for seed in [3, 7] {
        cases.push((
            format!("dryden {seed}"),
            robust_case(true, 1.0, [1.0; 3], Some(seed)),
        ));
    }
    let rows: Vec<(String, Robustness)> = cases
        .into_par_iter()
        .map(|(n, sc)| (n, robustness(&fly(ControllerKind::Smdo, &t, &sc))))
        .collect();
    for (name, r) in rows {
        assert!(
            !r.tumbled && !r.ground_contact && r.rms <= 0.3,
            "{name}: {r:?}"
        );
    }
}

#[test]
#[ignore = "long (182 runs); run with --release -- --ignored --nocapture"]
fn smdo_flies_the_whole_robustness_matrix() {
    assert_eq!(report(ControllerKind::Smdo), 0);
}

#[test]
#[ignore = "long (182 runs); the baseline's figures, for comparison"]
fn pid_robustness_matrix_report() {
    report(ControllerKind::Pid);
}
