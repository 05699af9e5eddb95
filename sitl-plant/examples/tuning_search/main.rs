//! Reproducible random search over the SMDO tuning, scored on several scenarios and robustness
//! cases at once, in parallel with rayon: the single-vehicle figures and the formation's.
//!
//! ```text
//! cargo run --release -p sitl-plant --example tuning_search -- [ROUNDS] [BATCH] [SEED] [--from FILE] [--dryden N]
//! cargo run --release -p sitl-plant --example tuning_search -- probe [--from FILE] [--seeds-from K]
//! ```
//!
//! Each round perturbs the current best by log-normal factors on about a third of the parameters
//! (a seeded ChaCha stream, so the same arguments give the same search), scores the batch in
//! parallel and keeps the best. Every sample is printed, so nothing is hand-picked. The score is
//! 100 per failed robustness case plus hinge penalties that start 10 % inside each threshold
//! (see `score`):
//! - the single-vehicle figures of the closed-loop tests (`sitl-plant/tests/common/`, the
//!   harness's loop on the built-in `hover` and `step`): hover, steps, gust hover,
//!   rotor-1 fault, and a fixed 22-case subset of the robustness matrix (corners, light
//!   anisotropic cases, three Dryden seeds) with typical sensor noise;
//! - the formation's figures through the harness (`sitl_plant::harness::run` on the built-in
//!   `paper` and `paper-nofault`): every vehicle's and every separation's RMS, the fault's paired
//!   effect, rotor 1's torque ratio, the PID ratio, and `paper` at mass and inertia ±20 % and on
//!   four Dryden seeds.
//!
//! The follower slot-entry blends (formation command shaping, not part of `Tuning`) are searched
//! alongside. `probe` prints every figure of both parts for one tuning, with all 20 Dryden seeds of
//! `x4 sim paper --seeds 20`. `--from FILE` starts from a JSON file
//! `{"tuning": …, "blends": [T1, T2]}` as the search prints it; without it the start is
//! `Tuning::default()` (or, with `--prototype`, `Tuning::prototype()`) and the formation's default
//! blends; `NAME=VALUE` arguments (names as in `NAMES`) override single values of the start.
//! The default tuning is the best of a search from `previous-default.json` (with the 3 s climb,
//! yaw give 0.08) with all 20 Dryden seeds scored (`--dryden 20`, seed 22, 27 rounds), with η's
//! forgetting time then set to 1.2 s by hand; the files next to this one are the other
//! candidates and starts worth keeping:
//! - `previous-default.json` is the default before it (with its blends), from searches scored
//!   on the single-vehicle figures and the formation's with four Dryden seeds. It is what the
//!   default is compared with on fresh Dryden seeds (`probe --from previous-default.json
//!   --seeds-from 20` / `40`: 5 and 4 of 20 fail, with a tumble each, against the default's 2
//!   and 4 with none) and what the 2 s and 3 s take-off climbs were compared with.
//! - `seed5-candidate.json` is the best of a 100-round search (seed 5) scored on both parts: it
//!   meets the nominal paper-nofault figures and keeps the formation in 26 of 28 robustness
//!   cases, but misses the single-vehicle gust ratio (peak 0.246 m against 0.219 m), so it is
//!   not the default; continue from it.
//! - `next-candidate.args` holds the NAME=VALUE overrides of the best of two more searches from
//!   `previous-default.json` (seed 16 with all 20 Dryden seeds of `paper` in the score, then
//!   seed 17 with the single-vehicle gust ratio as a hard constraint): `probe $(cat
//!   next-candidate.args)` keeps the formation in all 20 Dryden seeds and every mass/inertia
//!   case with no tumble, at the gust ratio's limit (0.219 m), but its hover error (1.3 mm)
//!   misses the hover's 1 mm, follower 1 is at 0.135 m RMS in `paper` and `reconfigure` settles
//!   in 4.9 s: not the default; a next search could start from it.
//! - `robust-candidate.args` is the default as the search printed it, with η's forgetting time
//!   at the search's 2.29 s: the formation is kept in all 20 seeds and, unlike a search fitted
//!   to those seeds alone, it holds on fresh ones (`probe --seeds-from 20` / `40`: 2 and 4 of 20
//!   fail, no tumble), but follower 1 is at 0.106 m in `paper`, the fault adds 0.054 m RMS and
//!   0.160 m max and rotor 1's torque goes ×2.52; with 1.2 s it meets them.
#[path = "../../tests/common/mod.rs"]
mod common;

mod paper;

use autopilot::control::{ControllerKind, Tuning};
use autopilot::formation::StartSchedule;
use common::*;
use paper::{Blends, Nominal, PaperRun, RobustCase, dryden_cases, mass_inertia_cases};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal, Uniform};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What the search varies: the tuning and the follower blends.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Candidate {
    tuning: Tuning,
    blends: Blends,
}

/// Names of the searched parameters, in the order of [`fields`].
const NAMES: [&str; 34] = [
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
    "al.yaw_give",
    "r.eta_time_constant",
    "f.placement_blend",
    "f.anti_collision_blend",
    "r.ff",
    "r.ff_tau",
    "ar.dff",
    "ar.dff_tau",
];

fn fields(c: &mut Candidate) -> [&mut f64; 34] {
    let t = &mut c.tuning;
    let tr = &mut t.translation;
    let ar = &mut t.attitude_reference;
    let a = &mut t.attitude;
    let r = &mut t.rotor;
    let p = &mut t.position_reference.limits;
    let [b1, b2] = &mut c.blends;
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
        &mut t.allocation.yaw_give,
        &mut r.effectiveness_time_constant,
        b1,
        b2,
        &mut r.speed_feed_forward,
        &mut r.speed_feed_forward_tau,
        &mut ar.disturbance_feed_forward,
        &mut ar.disturbance_feed_forward_tau,
    ]
}

fn get(c: &Candidate) -> Vec<f64> {
    let mut c = *c;
    fields(&mut c).iter().map(|x| **x).collect()
}

fn set(base: &Candidate, x: &[f64]) -> Candidate {
    let mut c = *base;
    for (f, v) in fields(&mut c).into_iter().zip(x) {
        *f = *v;
    }
    // one observer for all three translation axes
    c.tuning.translation.observer_z = c.tuning.translation.observer_xy;
    c
}

/// PID (PX4 defaults) gust peak, measured once by the same code: the bar for the 3× ratio.
fn pid_gust_peak() -> f64 {
    let sc = gust_hover(10.0);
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

/// The single-vehicle part of the score, on the closed-loop tests' flights.
fn score_single_vehicle(t: &Tuning, pid_peak: f64) -> (f64, String) {
    let k = ControllerKind::Smdo;
    let mut s = 0.0;
    let h = fly(k, t, &hover(15.0));
    let e_h = max_over(&h, 10.0, 15.0, error);
    s += hinge(e_h, 1e-3) + hinge(rotor_spread(&h, 10.0, 15.0), 0.005);
    let st = fly(k, t, &steps());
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
    let g = fly(k, t, &gust_hover(10.0));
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
    let f = fly(k, t, &rotor1_fault_hover());
    let exc = max_over(&f, 6.0, 15.0, error);
    let ratio = mean_over(&f, 12.0, 15.0, |x| x.torque_command[0])
        / mean_over(&f, 5.0, 6.0, |x| x.torque_command[0]);
    s += hinge(exc, 0.05) + hinge((ratio - 2.0).abs(), 0.05);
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
        "hover {e_h:.1e} settle {worst_settle:.2} over {worst_over:.3} lim {lim:.2} yaw {yaw_loss:.3} gust {peak:.3} vy {vy:.3} vz {vz:.3} fault {exc:.3} x{ratio:.3} robust fails {fails} worst rms {worst_rms:.3}"
    );
    (s, info)
}

/// Score of one `paper` robustness case: 100 for a tumble, 100 for a lost formation (worst
/// separation RMS above 0.3 m) unless the case is excused, else a hinge.
fn robust_penalty(c: &RobustCase, r: &PaperRun) -> (f64, bool) {
    let sep = r.worst_sep().min(10.0);
    if r.tumbled {
        return (100.0, true);
    }
    if c.excused() {
        return (0.1 * hinge(sep, 0.3), false);
    }
    if sep > 0.3 {
        (100.0 + sep, true)
    } else {
        (hinge(sep, 0.3), false)
    }
}

/// The formation's part of the score, through the harness.
fn score_formation(c: &Candidate, robust: &[RobustCase]) -> (f64, String) {
    let n = Nominal::fly(&c.tuning, &c.blends);
    let mut s = 0.0;
    for run in [&n.fault, &n.nofault] {
        s += run.rms.iter().map(|&x| hinge(x, 0.10)).sum::<f64>();
        s += run.sep.iter().map(|&x| hinge(x, 0.10)).sum::<f64>();
        s += run.worst_rms() + run.worst_sep();
        if run.tumbled {
            s += 100.0;
        }
    }
    let (dr, dm, df) = n.fault_effect();
    s += hinge(dr, 0.05) + hinge(dm, 0.15) + 0.3 * hinge(df, 0.15);
    s += hinge((n.torque_ratio() - 2.0).abs(), 0.3);
    s += hinge(3.0 * n.fault.mean_rms(), n.pid.mean_rms());
    let mut fails = 0;
    let mut worst_sep: f64 = 0.0;
    for rc in robust {
        let r = rc.fly(&c.tuning, &c.blends);
        let (p, failed) = robust_penalty(rc, &r);
        s += p;
        fails += failed as usize;
        if !rc.excused() {
            worst_sep = worst_sep.max(r.worst_sep());
        }
    }
    // the large formation: the last 2 s within 0.2 m of d, never closer than 1 m
    let big = fly_builtin("formation", Some(100), &c.tuning);
    let big_sep = worst_separation(&big).min(10.0);
    let big_closest = big.closest_approach.map_or(10.0, |a| a.distance);
    s += hinge(big_sep, 0.2) + hinge(1.0 / big_closest, 1.0);
    if !big.crashes.is_empty() {
        s += 100.0;
    }
    let info = format!(
        "{} | paper robust fails {fails} worst sep {worst_sep:.3} | formation 100: sep {big_sep:.3} closest {big_closest:.2} crashes {}",
        n.line(),
        big.crashes.len()
    );
    (s, info)
}

/// The `paper` robustness cases the search scores: the mass/inertia cases and the first
/// `dryden` Dryden seeds (4 unless `--dryden N`; the probe flies all 20).
fn search_robust_cases(dryden: u64) -> Vec<RobustCase> {
    let mut v = mass_inertia_cases();
    v.extend(dryden_cases(0..dryden));
    v
}

fn score(c: &Candidate, pid_peak: f64, robust: &[RobustCase]) -> (f64, String) {
    let (s3, i3) = score_single_vehicle(&c.tuning, pid_peak);
    let (s4, i4) = score_formation(c, robust);
    (s3 + s4, format!("{i3} || {i4}"))
}

/// Every formation figure for one candidate, with all 8 mass/inertia cases and 20 seeds.
fn probe(c: &Candidate, pid_peak: f64, first_seed: u64) {
    let (s3, i3) = score_single_vehicle(&c.tuning, pid_peak);
    println!("single vehicle (score {s3:.3}): {i3}");
    let n = Nominal::fly(&c.tuning, &c.blends);
    println!("{}", n.line());
    println!(
        "paper max {:?}; nofault max {:?}; tilt {:.1}° / {:.1}°",
        n.fault.max, n.nofault.max, n.fault.tilt, n.nofault.tilt
    );
    let mut cases = mass_inertia_cases();
    cases.extend(dryden_cases(first_seed..first_seed + 20));
    let rows: Vec<(RobustCase, PaperRun)> = cases
        .par_iter()
        .map(|rc| (*rc, rc.fly(&c.tuning, &c.blends)))
        .collect();
    for (rc, r) in &rows {
        let (p, failed) = robust_penalty(rc, r);
        println!(
            "{:<22} rms {:.3}/{:.3}/{:.3} sep {:.3}/{:.3}/{:.3} tilt {:5.1}° {}{}",
            rc.name(),
            r.rms[0],
            r.rms[1],
            r.rms[2],
            r.sep[0],
            r.sep[1],
            r.sep[2],
            r.tilt,
            if failed { "FAIL" } else { "ok" },
            if rc.excused() {
                format!(" (excused, penalty {p:.2})")
            } else {
                String::new()
            }
        );
    }
}

fn load(path: &str) -> Candidate {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The built-in `name` (for `vehicles`) flown with `tuning`: its summary.
fn fly_builtin(
    name: &str,
    vehicles: Option<usize>,
    tuning: &Tuning,
) -> sitl_plant::harness::Summary {
    let mut s = sitl_plant::harness::builtin(name, vehicles).expect("a built-in scenario");
    s.controller = *tuning;
    let opts = sitl_plant::harness::RunOptions::default();
    sitl_plant::harness::run(&s, &opts, &mut Discard, &sitl_plant::harness::NoClock)
        .expect("a valid scenario")
}

/// The worst separation error of a run's metric window, m.
fn worst_separation(sum: &sitl_plant::harness::Summary) -> f64 {
    sum.separations
        .iter()
        .map(|p| p.error.max)
        .fold(0.0, f64::max)
}

/// A sink that keeps no rows (the summary has the figures).
struct Discard;

impl sitl_plant::harness::RowSink for Discard {
    fn row(&mut self, _: usize, _: &sitl_plant::harness::log::Row) -> std::io::Result<()> {
        Ok(())
    }
}

fn main() {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let from = argv
        .iter()
        .position(|a| a == "--from")
        .and_then(|i| argv.get(i + 1))
        .map(|p| load(p));
    let sched = StartSchedule::default();
    let start = if argv.iter().any(|a| a == "--prototype") {
        Tuning::prototype()
    } else {
        Tuning::default()
    };
    let mut base = from.unwrap_or(Candidate {
        tuning: start,
        blends: [sched.placement_blend, sched.anti_collision_blend],
    });
    // NAME=VALUE overrides one searched parameter of the start
    for a in &argv {
        if let Some((name, value)) = a.split_once('=')
            && let (Some(i), Ok(v)) = (NAMES.iter().position(|n| *n == name), value.parse())
        {
            let mut x = get(&base);
            x[i] = v;
            base = set(&base, &x);
        }
    }
    let pid_peak = pid_gust_peak();
    println!(
        "PID (PX4 defaults) gust peak {pid_peak:.4} m → SMDO target {:.4} m",
        pid_peak / 3.0
    );
    if argv.first().map(String::as_str) == Some("trace") {
        // trace MASS INERTIA SEED|- VEHICLE: follower rows every 0.1 s, for diagnosis
        let num = |i: usize| argv.get(i).and_then(|a| a.parse::<f64>().ok());
        let rc = RobustCase {
            mass: num(1).unwrap_or(1.0),
            inertia: num(2).unwrap_or(1.0),
            dryden: num(3).map(|s| s as u64),
        };
        paper::trace(&rc, &base, num(4).unwrap_or(1.0) as usize);
        return;
    }
    if argv.first().map(String::as_str) == Some("fly") {
        // fly NAME [N]: a built-in with the candidate's tuning, its formation figures
        let name = argv.get(1).map(String::as_str).unwrap_or("reconfigure");
        let n = argv.get(2).and_then(|a| a.parse().ok());
        let sum = fly_builtin(name, n, &base.tuning);
        let worst = worst_separation(&sum);
        println!(
            "{name}: worst separation error in the window {worst:.3} m, closest {:?}, crashes {}, changes {:?}",
            sum.closest_approach.map(|c| (c.distance, c.t)),
            sum.crashes.len(),
            sum.layout_changes
                .iter()
                .map(|c| (c.at, c.separations_settle_s, c.settled))
                .collect::<Vec<_>>()
        );
        return;
    }
    if argv.first().map(String::as_str) == Some("robust3") {
        for hover in [true, false] {
            for (m, i) in [
                (0.8, 0.8),
                (0.8, 1.2),
                (1.2, 0.8),
                (1.2, 1.2),
                (1.0, 1.0),
                (0.8, 1.0),
            ] {
                let r = robustness(&fly(
                    ControllerKind::Smdo,
                    &base.tuning,
                    &robust_case(hover, m, [i; 3], None),
                ));
                println!(
                    "hover {hover} m {m} i {i}: rms {:.3} tilt {:.1} tumbled {} ground {}",
                    r.rms,
                    r.max_tilt.to_degrees(),
                    r.tumbled,
                    r.ground_contact
                );
            }
            for seed in 0..3 {
                let r = robustness(&fly(
                    ControllerKind::Smdo,
                    &base.tuning,
                    &robust_case(hover, 1.0, [1.0; 3], Some(seed)),
                ));
                println!(
                    "hover {hover} dryden {seed}: rms {:.3} tilt {:.1} tumbled {} ground {}",
                    r.rms,
                    r.max_tilt.to_degrees(),
                    r.tumbled,
                    r.ground_contact
                );
            }
        }
        return;
    }
    if argv.first().map(String::as_str) == Some("probe") {
        // --seeds-from K: Dryden seeds K..K+20 instead of the scored 0..20 (a validation set)
        let first = argv
            .iter()
            .position(|a| a == "--seeds-from")
            .and_then(|i| argv.get(i + 1)?.parse().ok())
            .unwrap_or(0);
        probe(&base, pid_peak, first);
        return;
    }
    let dryden_at = argv.iter().position(|a| a == "--dryden");
    let dryden = dryden_at
        .and_then(|i| argv.get(i + 1))
        .and_then(|a| a.parse().ok())
        .unwrap_or(4);
    let args: Vec<u64> = argv
        .iter()
        .enumerate()
        .filter(|(i, _)| dryden_at.is_none_or(|d| *i != d + 1))
        .filter_map(|(_, a)| a.parse().ok())
        .collect();
    let rounds = args.first().copied().unwrap_or(20);
    let batch = args.get(1).copied().unwrap_or(8) as usize;
    let seed = args.get(2).copied().unwrap_or(1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = Uniform::new(0.0, 1.0).expect("a valid range");
    let robust = search_robust_cases(dryden);
    let mut best_x = get(&base);
    let (mut best_s, info) = score(&base, pid_peak, &robust);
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
            .map(|x| score(&set(&base, x), pid_peak, &robust))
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
