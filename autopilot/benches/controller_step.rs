//! One tick of the flight controller (`FlightController::update`), SMDO and PID, at hover
//! and in a manoeuvre: with the plant step, the cost that bounds how many vehicles a core
//! can fly.
//!
//! `cargo bench -p autopilot --bench controller_step`. The sensor frames are kinematically
//! consistent with the setpoint (the vehicle tracks it closely, attitude tilted for the
//! required acceleration), so every loop of the cascade sees realistic, non-zero inputs
//! without needing the plant in this crate. The manoeuvre is a 2 m circle at 1 rad/s with
//! full velocity and acceleration feed-forward and a slowly turning heading; the frames
//! carry a small tracking error so the observers and sliding surfaces are never idle.

use autopilot::control::{AirframeModel, ControllerKind, FlightController, Setpoint, Tuning};
use autopilot::hal::{SensorFrame, SensorTimes, TimeUs};
use divan::{Bencher, black_box};
use nalgebra::{UnitQuaternion, Vector3};

fn main() {
    divan::main();
}

const DT: f64 = 1e-3;

/// The setpoint at time `t` and a sensor frame of a vehicle flying it with a small error.
fn sample(t: f64, manoeuvre: bool, m: &AirframeModel) -> (Setpoint, SensorFrame) {
    let (r, w) = (2.0, 1.0);
    let (s, c) = (w * t).sin_cos();
    let sp = if manoeuvre {
        Setpoint {
            position: Vector3::new(r * c, r * s, -3.0),
            velocity: Vector3::new(-r * w * s, r * w * c, 0.0),
            acceleration: Vector3::new(-r * w * w * c, -r * w * w * s, 0.0),
            yaw: 0.2 * t,
        }
    } else {
        Setpoint::hold(Vector3::new(0.0, 0.0, -3.0), 0.0)
    };
    // Specific force needed for the commanded acceleration (NED, gravity +z).
    let f = sp.acceleration - Vector3::new(0.0, 0.0, m.gravity);
    let zb = -f.normalize();
    let tilt = UnitQuaternion::rotation_between(&Vector3::z(), &zb)
        .unwrap_or_else(UnitQuaternion::identity);
    let attitude = tilt * UnitQuaternion::from_euler_angles(0.0, 0.0, sp.yaw);
    let wobble = Vector3::new((7.0 * t).sin(), (5.0 * t).cos(), (3.0 * t).sin()) * 0.01;
    let frame = SensorFrame {
        time: TimeUs::from_secs_f64(t),
        position: sp.position + wobble,
        velocity: sp.velocity + wobble * 0.5,
        attitude,
        gyro: Vector3::new(0.0, 0.0, if manoeuvre { 0.2 } else { 0.0 }) + wobble * 0.2,
        accel: Vector3::new(0.0, 0.0, -f.norm()) + wobble,
        rotor_speed: [m.hover_speed(); 4],
        power: None,
        sampled: SensorTimes::all(TimeUs::from_secs_f64(t)),
    };
    (sp, frame)
}

fn bench_update(bencher: Bencher, kind: ControllerKind, manoeuvre: bool) {
    let model = AirframeModel::x4();
    let mut c = FlightController::new(kind, &model, &Tuning::default(), DT);
    // Inputs precomputed for a period of the circle, so only the controller is timed.
    let inputs: Vec<(Setpoint, SensorFrame)> = (0..6283)
        .map(|k| sample(k as f64 * DT, manoeuvre, &model))
        .collect();
    // Settle first: the bench times steady operation, not the first ticks after power-on.
    for (sp, f) in inputs.iter().cycle().take(5000) {
        c.update(f, sp);
    }
    let mut k = 0usize;
    bencher.bench_local(move || {
        let (sp, f) = &inputs[k % inputs.len()];
        k += 1;
        c.update(black_box(f), black_box(sp))
    });
}

/// SMDO cascade holding a point.
#[divan::bench]
fn smdo_hover(bencher: Bencher) {
    bench_update(bencher, ControllerKind::Smdo, false);
}

/// SMDO cascade flying a circle with feed-forward and a turning heading.
#[divan::bench]
fn smdo_manoeuvre(bencher: Bencher) {
    bench_update(bencher, ControllerKind::Smdo, true);
}

/// PID baseline holding a point.
#[divan::bench]
fn pid_hover(bencher: Bencher) {
    bench_update(bencher, ControllerKind::Pid, false);
}

/// PID baseline flying the circle.
#[divan::bench]
fn pid_manoeuvre(bencher: Bencher) {
    bench_update(bencher, ControllerKind::Pid, true);
}
