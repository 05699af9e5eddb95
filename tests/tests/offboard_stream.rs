//! A trajectory streamed to a vehicle as OFFBOARD samples at 100 Hz, the formation leader's
//! rate, is flown as well as the same trajectory given at every 1 ms step: between samples
//! the vehicle carries each along its velocity, acceleration and the jerk of the last two,
//! so the command it tracks has no staircase. Through the SITL world without sockets, so
//! every figure is deterministic: 9.7 mm RMS (max 20 mm) both ways; with the acceleration
//! held between samples instead, the 100 Hz stream was flown 148 mm RMS (max 211 mm) off
//! the path, the error the formation leader's followers showed before.

mod hostbus;

use autopilot::link::host::{VehicleLink, bus};
use autopilot::vehicle::{FlightMode, LandedState, OffboardSetpoint, VehicleCommand};
use hostbus::{send, tel};
use nalgebra::Vector3;
use sitl_plant::harness::sitl::{SitlOptions, SitlWorld};

/// The chapter's path in the vehicle's own frame: 2 m/s north, a 1 m sinusoid east at
/// 1.2 rad/s (lateral acceleration up to 1.44 m/s², jerk up to 1.73 m/s³), `start` at t = 0.
fn sample(start: Vector3<f64>, t: f64) -> OffboardSetpoint {
    let (a, w) = (1.0, 1.2);
    let (s, c) = (w * t).sin_cos();
    OffboardSetpoint {
        position: Some(start + Vector3::new(2.0 * t, a * s, 0.0)),
        velocity: Some(Vector3::new(2.0, a * w * c, 0.0)),
        acceleration: Some(Vector3::new(0.0, -a * w * w * s, 0.0)),
        yaw: Some(0.0),
        yaw_rate: None,
        sampled_at: None,
    }
}

/// Flies vehicle 0 along the path, a sample every `every` steps of 1 ms, for 10 s; returns
/// the RMS and the largest distance from the path over its last 6 s, m.
fn fly(every: usize) -> (f64, f64) {
    let mut world = SitlWorld::new(&SitlOptions::default());
    let (links, mut host) = bus(&world.initial_telemetry());
    let link: &VehicleLink = &links[0];
    let mut steps = |n: usize, world: &mut SitlWorld| {
        for _ in 0..n {
            world.step(&mut host);
        }
    };
    steps(500, &mut world); // the estimator settles before arming
    send(
        link,
        0,
        VehicleCommand::Arm {
            arm: true,
            force: false,
        },
    );
    send(link, 0, VehicleCommand::Takeoff { altitude: None });
    steps(10_000, &mut world);
    let t0 = tel(link);
    assert_eq!(t0.landed, LandedState::InAir);
    let start = t0.position;
    // PX4's order: setpoints first, then OFFBOARD
    send(link, 0, VehicleCommand::Setpoint(sample(start, 0.0)));
    send(link, 0, VehicleCommand::SetMode(FlightMode::Offboard));
    let (mut sum, mut worst, mut n) = (0.0, 0.0_f64, 0);
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        if k % every == 0 {
            send(link, 0, VehicleCommand::Setpoint(sample(start, t)));
        }
        steps(1, &mut world);
        let now = tel(link);
        assert_eq!(now.mode, FlightMode::Offboard);
        if t >= 4.0 {
            // the telemetry is of the step just flown, which ends at t + 1 ms
            let want = sample(start, t + 1e-3).position.unwrap_or_default();
            let e = (now.position - want).norm();
            sum += e * e;
            worst = worst.max(e);
            n += 1;
        }
    }
    ((sum / f64::from(n)).sqrt(), worst)
}

#[test]
fn samples_at_100_hz_are_flown_as_well_as_a_command_every_step() {
    let (rms_1khz, max_1khz) = fly(1);
    let (rms_100hz, max_100hz) = fly(10);
    println!(
        "path error, last 6 s: every step RMS {rms_1khz:.4} m (max {max_1khz:.4}); \
         100 Hz samples RMS {rms_100hz:.4} m (max {max_100hz:.4})"
    );
    // the vehicle tracks the chapter's path to centimetres either way ...
    assert!(rms_1khz < 0.02, "every step: RMS {rms_1khz} m");
    // ... and the 100 Hz stream costs at most a millimetre more
    assert!(
        rms_100hz < rms_1khz + 1e-3 && max_100hz < max_1khz + 2e-3,
        "100 Hz: RMS {rms_100hz} m, max {max_100hz} m against {rms_1khz} m, {max_1khz} m"
    );
}
