//! One full vehicle step as the run loop does it: sensors, flight controller, wind and
//! plant (`SimAgent::sense`, `FlightController::update`, `SimAgent::step`). Its inverse
//! is the single-core ceiling of vehicle-seconds per CPU-second at 1 kHz (before the
//! formation, metrics and logging).
//!
//! `cargo bench -p sitl-plant --bench vehicle_step`. The vehicle flies the chapter's
//! conditions (steady wind, gusts, ideal sensors: the `formation` scenario) and, in the
//! second case, light Dryden turbulence with typical sensor noise. It is first flown up to
//! a 2 m hold and into a slow circle; the bench restarts from that snapshot every 4 s of
//! simulated time so the work per step stays representative.

use autopilot::control::{AirframeModel, ControllerKind, FlightController, Setpoint};
use autopilot::hal::TimeUs;
use divan::{Bencher, black_box};
use nalgebra::Vector3;
use sitl_plant::harness::builtin;
use sitl_plant::harness::scenario::{SensorChoice, TurbulenceChoice};
use sitl_plant::harness::world::SimAgent;

fn main() {
    divan::main();
}

const DT: f64 = 1e-3;
const WARM_UP: u64 = 4000;
const PERIOD: u64 = 4000;

fn setpoint(k: u64) -> Setpoint {
    let t = k as f64 * DT;
    if t < 3.0 {
        return Setpoint::hold(Vector3::new(0.0, 0.0, -2.0), 0.0);
    }
    let (s, c) = (0.5 * (t - 3.0)).sin_cos();
    Setpoint {
        position: Vector3::new(c - 1.0, s, -2.0),
        velocity: Vector3::new(-0.5 * s, 0.5 * c, 0.0),
        acceleration: Vector3::new(-0.25 * (c), -0.25 * s, 0.0),
        yaw: 0.0,
    }
}

fn bench_vehicle(bencher: Bencher, kind: ControllerKind, rough: bool) {
    let mut scenario = builtin("formation", Some(1)).expect("built-in scenario");
    if rough {
        scenario.wind.turbulence = Some(TurbulenceChoice::Light);
        scenario.sensors = SensorChoice::Typical;
    }
    let mut agent = SimAgent::new(&scenario, 0, Vector3::zeros(), 0);
    let mut ctl = FlightController::new(kind, &AirframeModel::x4(), &scenario.controller, DT);
    let dt_us = TimeUs::from_secs_f64(DT);
    let step = |agent: &mut SimAgent, ctl: &mut FlightController, k: u64| {
        let time = TimeUs(k * dt_us.0);
        let frame = agent.sense(time);
        let motor = ctl.update(&frame, &setpoint(k));
        agent.step(&motor, time, DT)
    };
    for k in 0..WARM_UP {
        step(&mut agent, &mut ctl, k);
    }
    let (agent0, ctl0) = (agent.clone(), ctl.clone());
    let mut k = WARM_UP;
    bencher.bench_local(move || {
        if k == WARM_UP + PERIOD {
            agent.clone_from(&agent0);
            ctl.clone_from(&ctl0);
            k = WARM_UP;
        }
        let out = step(black_box(&mut agent), &mut ctl, k);
        k += 1;
        out.state.position.z
    });
}

/// SMDO, the chapter's wind (steady + gusts), ideal sensors.
#[divan::bench]
fn smdo_chapter_wind(bencher: Bencher) {
    bench_vehicle(bencher, ControllerKind::Smdo, false);
}

/// SMDO, light Dryden turbulence and typical sensor noise.
#[divan::bench]
fn smdo_turbulence_noise(bencher: Bencher) {
    bench_vehicle(bencher, ControllerKind::Smdo, true);
}

/// PID baseline, the chapter's wind, ideal sensors.
#[divan::bench]
fn pid_chapter_wind(bencher: Bencher) {
    bench_vehicle(bencher, ControllerKind::Pid, false);
}
