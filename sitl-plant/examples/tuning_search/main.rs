//! Reproducible random search over the SMDO tuning, scored on several scenarios and robustness
//! cases at once, in parallel with rayon (issue 3).
//!
//! `cargo run --release -p sitl-plant --example tuning_search -- [ROUNDS] [BATCH] [SEED]`
//!
//! Each round perturbs the current best by log-normal factors on about a third of the parameters
//! (a seeded ChaCha stream, so the same arguments give the same search), scores the batch in
//! parallel and keeps the best. Every sample is printed, so nothing is hand-picked. The score is
//! 100 per failed robustness case plus hinge penalties that start 10 % inside each threshold of
//! the issue (see `score`); the robustness part is a fixed 22-case subset of the matrix
//! (its corners, the light anisotropic cases, three Dryden seeds) with typical sensor noise. The winner is printed as JSON for `Tuning`.
#[path = "../../tests/closed_loop_support.rs"]
mod support;

use autopilot::control::{ControllerKind, Tuning};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal, Uniform};
use rayon::prelude::*;
use support::*;

/// Names of the searched parameters, in the order of [`get`] and [`set`].
const NAMES: [&str; 26] = [
    "t.omega_xy",
    "t.omega_z",
    "t.rho",
    "t.beta",
    "t.tau",
    "t.tilt_max",
    "ar.k_r",
    "ar.k_w",
    "ar.rate_max",
    "ar.accel_max",
    "ar.jerk_max",
    "a.omega_tilt",
    "a.omega_yaw",
    "a.rho",
    "a.beta",
    "a.tau",
    "a.alpha_max",
    "r.omega",
    "r.rho",
    "r.beta",
    "r.tau",
    "p.k",
    "p.k_v",
    "p.speed",
    "p.accel",
    "p.jerk",
];

fn fields(t: &mut Tuning) -> [&mut f64; 26] {
    let tr = &mut t.translation;
    let ar = &mut t.attitude_reference;
    let a = &mut t.attitude;
    let r = &mut t.rotor;
    let p = &mut t.position_reference.limits;
    [
        &mut tr.omega_xy,
        &mut tr.omega_z,
        &mut tr.observer_xy.rho,
        &mut tr.observer_xy.beta,
        &mut tr.observer_xy.tau,
        &mut tr.tilt_max,
        &mut ar.k_r,
        &mut ar.k_w,
        &mut ar.rate_max,
        &mut ar.accel_max,
        &mut ar.jerk_max,
        &mut a.omega_tilt,
        &mut a.omega_yaw,
        &mut a.observer_tilt.rho,
        &mut a.observer_tilt.beta,
        &mut a.observer_tilt.tau,
        &mut a.alpha_max,
        &mut r.omega,
        &mut r.observer.rho,
        &mut r.observer.beta,
        &mut r.observer.tau,
        &mut p.k,
        &mut p.k_v,
        &mut p.speed,
        &mut p.accel,
        &mut p.jerk,
    ]
}

fn get(t: &Tuning) -> Vec<f64> {
    let mut c = *t;
    fields(&mut c).iter().map(|x| **x).collect()
}

fn set(base: &Tuning, x: &[f64]) -> Tuning {
    let mut t = *base;
    for (f, v) in fields(&mut t).into_iter().zip(x) {
        *f = *v;
    }
    // one observer for all three translation axes
    t.translation.observer_z = t.translation.observer_xy;
    t
}

/// PID (PX4 defaults) gust peak, measured once by the same code: the bar for the 3× ratio.
fn pid_gust_peak() -> f64 {
    let mut sc = Scenario::new(10.0, takeoff);
    sc.wind = chapter_wind();
    max_over(
        &fly(ControllerKind::Pid, &Tuning::default(), &sc),
        2.5,
        10.0,
        error,
    )
}

/// hinge(m, thr): 0 well inside the threshold, growing from 90 % of it.
fn hinge(m: f64, thr: f64) -> f64 {
    10.0 * (m / thr - 0.9).max(0.0)
}

/// Scores a tuning (lower is better) and returns the figures behind the score.
fn score(t: &Tuning, pid_peak: f64) -> (f64, String) {
    let k = ControllerKind::Smdo;
    let mut s = 0.0;
    let hover = fly(k, t, &Scenario::new(15.0, takeoff));
    let e_h = max_over(&hover, 10.0, 15.0, error);
    s += hinge(e_h, 1e-3) + hinge(rotor_spread(&hover, 10.0, 15.0), 0.005);
    let st = fly(k, t, &Scenario::new(25.0, steps));
    let mut worst_settle: f64 = 0.0;
    let mut worst_over: f64 = 0.0;
    for (axis, t0) in STEP_TIMES[..3].iter().enumerate() {
        let size = if axis == 2 { -1.0 } else { 1.0 };
        let (ts, os) = step_response(&st, axis, *t0, t0 + 5.0, size);
        worst_settle = worst_settle.max(ts);
        worst_over = worst_over.max(os);
    }
    let lim = longest_at_limit(&st, 0.0, 0.22);
    let yaw_loss = max_over(&st, STEP_TIMES[3], 25.0, error);
    s +=
        hinge(worst_settle, 3.5) + hinge(worst_over, 0.1) + hinge(lim, 0.3) + hinge(yaw_loss, 0.05);
    let mut sc = Scenario::new(10.0, takeoff);
    sc.wind = chapter_wind();
    let g = fly(k, t, &sc);
    let peak = max_over(&g, 2.5, 10.0, error);
    let vy = {
        let wd = (at(&g, 4.251).wind.y - at(&g, 4.249).wind.y) / 0.002;
        (at(&g, 4.25).v_hat_translation.y + wd).abs() / (std::f64::consts::PI * 2.0 / 1.5)
    };
    let vz = {
        let wd = (at(&g, 6.501).wind.z - at(&g, 6.499).wind.z) / 0.002;
        (at(&g, 6.5).v_hat_translation.z + wd).abs() / std::f64::consts::PI
    };
    s += 3.0 * hinge(peak, pid_peak / 3.0) + hinge(vy, 0.1) + hinge(vz, 0.1) + peak;
    let mut sc = Scenario::new(12.0, takeoff);
    sc.faults = vec![half_torque_rotor1(6.0)];
    let f = fly(k, t, &sc);
    let exc = max_over(&f, 6.0, 12.0, error);
    let ratio = mean_over(&f, 10.0, 12.0, |x| x.torque_command[0])
        / mean_over(&f, 5.0, 6.0, |x| x.torque_command[0]);
    s += hinge(exc, 0.05) + hinge((ratio - 2.0).abs(), 0.1);
    // robustness subset with sensor noise
    let mut fails = 0;
    let mut worst_rms: f64 = 0.0;
    let mut cases = Vec::new();
    for hover in [true, false] {
        for (m, i) in [(0.8, 0.8), (0.8, 1.2), (1.2, 0.8), (1.2, 1.2)] {
            cases.push(robust_case(hover, m, [i; 3], None));
        }
        // anisotropic light-airframe cases: the hardest corner of the matrix
        for i in [
            [1.0, 1.0, 1.2],
            [1.2, 0.8, 1.0],
            [0.8, 1.2, 1.0],
            [1.2, 1.2, 0.8],
        ] {
            cases.push(robust_case(hover, 0.8, i, None));
        }
        for seed in 0..3 {
            cases.push(robust_case(hover, 1.0, [1.0; 3], Some(seed)));
        }
    }
    for c in &cases {
        let r = robustness(&fly(k, t, c));
        if r.tumbled || r.ground_contact || r.rms > 0.3 {
            fails += 1;
        }
        worst_rms = worst_rms.max(r.rms);
        s += hinge(r.rms.min(10.0), 0.3);
    }
    s += 100.0 * fails as f64;
    let info = format!(
        "hover {e_h:.1e} settle {worst_settle:.2} over {worst_over:.3} lim {lim:.2} yaw {yaw_loss:.3} gust {peak:.3} vy {vy:.3} vz {vz:.3} fault {exc:.3} x{ratio:.2} robust fails {fails} worst rms {worst_rms:.3}"
    );
    (s, info)
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let rounds = args.first().copied().unwrap_or(20);
    let batch = args.get(1).copied().unwrap_or(8) as usize;
    let seed = args.get(2).copied().unwrap_or(1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = Uniform::new(0.0, 1.0).expect("a valid range");
    let pid_peak = pid_gust_peak();
    println!(
        "PID (PX4 defaults) gust peak {pid_peak:.4} m → SMDO target {:.4} m",
        pid_peak / 3.0
    );
    let base = Tuning::default();
    let mut best_x = get(&base);
    let (mut best_s, info) = score(&base, pid_peak);
    println!("start: score {best_s:.3} {info}");
    for round in 0..rounds {
        let cands: Vec<Vec<f64>> = (0..batch)
            .map(|_| {
                best_x
                    .iter()
                    .map(|v| {
                        if unit.sample(&mut rng) < 0.33 {
                            let n: f64 = StandardNormal.sample(&mut rng);
                            v * (0.28 * n).exp()
                        } else {
                            *v
                        }
                    })
                    .collect()
            })
            .collect();
        let scored: Vec<(f64, String)> = cands
            .par_iter()
            .map(|x| score(&set(&base, x), pid_peak))
            .collect();
        for (i, (s, info)) in scored.iter().enumerate() {
            println!("round {round} cand {i}: score {s:.3} {info}");
        }
        if let Some((i, (s, _))) = scored
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.0.total_cmp(&b.1.0))
            && *s < best_s
        {
            best_s = *s;
            best_x = cands[i].clone();
            println!("round {round}: new best {best_s:.3}");
            for (n, v) in NAMES.iter().zip(&best_x) {
                println!("  {n} = {v:.5}");
            }
        }
    }
    println!("best score {best_s:.3}");
    println!(
        "{}",
        serde_json::to_string_pretty(&set(&base, &best_x)).unwrap_or_default()
    );
}
