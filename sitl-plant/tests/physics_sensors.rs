//! Sensors: ideal by default; seeded noise, bias and delay when asked.

use autopilot::hal::{MotorCommand, TimeUs};
use nalgebra::Vector3;
use sitl_plant::physics::{
    SensorModel, Sensors, SimVehicle, VectorChannel, VehicleParams, WindCoupling,
};

fn falling() -> SimVehicle {
    SimVehicle::new(
        VehicleParams::default(),
        Vector3::new(0.0, 0.0, -100.0),
        0.0,
    )
}

fn step(v: &mut SimVehicle, k: u64) {
    v.step(
        &MotorCommand::OFF,
        Vector3::new(1.0, 0.0, 0.0),
        WindCoupling::VelocityOffset,
        TimeUs(k * 1000),
        1e-3,
    );
}

#[test]
fn ideal_sensors_report_the_truth() {
    let p = VehicleParams::default();
    let mut v = SimVehicle::new(p, Vector3::new(0.0, 0.0, -5.0), p.hover_rotor_speed());
    let cmd = MotorCommand {
        torque: [p.hover_torque(); 4],
    };
    v.step(
        &cmd,
        Vector3::new(1.0, 0.0, 0.0),
        WindCoupling::VelocityOffset,
        TimeUs::ZERO,
        1e-3,
    );
    let mut s = Sensors::new(SensorModel::ideal(), 0, 0);
    let f = s.sample(TimeUs(1000), &v);
    assert_eq!(f.time, TimeUs(1000));
    assert_eq!(f.position, v.state().position);
    // the ground velocity, offset included
    assert!((f.velocity - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
    assert_eq!(f.attitude, v.state().attitude);
    assert_eq!(f.rotor_speed, v.state().rotor_speed);
    // hovering, the accelerometer reads the thrust: (0, 0, −g)
    assert!(
        (f.accel - Vector3::new(0.0, 0.0, -p.gravity)).norm() < 1e-9,
        "{}",
        f.accel
    );
    // resting on the ground, level: also (0, 0, −g), as SensorFrame::at_rest says
    let ground = SimVehicle::new(p, Vector3::zeros(), 0.0);
    let f = s.sample(TimeUs(2000), &ground);
    assert_eq!(f.accel, Vector3::new(0.0, 0.0, -p.gravity));
}

#[test]
fn typical_noise_has_the_stated_sigma_and_is_seeded() {
    let mut v = falling();
    step(&mut v, 0);
    let mut s = Sensors::new(SensorModel::typical(), 9, 1);
    let truth = Sensors::truth(TimeUs(1000), &v);
    let n = 20_000;
    let (mut gyro_sq, mut pos_sq, mut rotor_sq) = (0.0, 0.0, 0.0);
    for _ in 0..n {
        let f = s.sample(TimeUs(1000), &v);
        gyro_sq += (f.gyro - truth.gyro).norm_squared();
        pos_sq += (f.position - truth.position).norm_squared();
        rotor_sq += f.rotor_speed.iter().map(|w| w * w).sum::<f64>();
    }
    let gyro = (gyro_sq / (3 * n) as f64).sqrt();
    let pos = (pos_sq / (3 * n) as f64).sqrt();
    let rotor = (rotor_sq / (4 * n) as f64).sqrt();
    println!("σ gyro {gyro:.5} rad/s, position {pos:.5} m, rotor {rotor:.4} rad/s");
    // standard error of a σ estimate from N white samples is σ/√(2N) < 0.4 %: allow 2 %
    assert!((gyro / 0.005 - 1.0).abs() < 0.02);
    assert!((pos / 0.02 - 1.0).abs() < 0.02);
    assert!((rotor / 2.0 - 1.0).abs() < 0.02);

    let frames = |seed, index| {
        let mut s = Sensors::new(SensorModel::typical(), seed, index);
        (0..10)
            .map(|_| s.sample(TimeUs(1000), &v))
            .collect::<Vec<_>>()
    };
    assert_eq!(frames(3, 0), frames(3, 0));
    assert_ne!(frames(3, 0), frames(3, 1));
    assert_ne!(frames(3, 0), frames(4, 0));
}

#[test]
fn bias_and_delay_are_applied_per_channel() {
    let model = SensorModel {
        position: VectorChannel {
            sigma: 0.0,
            bias: [0.0; 3],
            delay_steps: 3,
        },
        accel: VectorChannel {
            sigma: 0.0,
            bias: [0.1, -0.2, 0.3],
            delay_steps: 0,
        },
        ..SensorModel::ideal()
    };
    let mut s = Sensors::new(model, 0, 0);
    let mut v = falling();
    let mut truths = Vec::new();
    for k in 0..10u64 {
        step(&mut v, k);
        let t = TimeUs((k + 1) * 1000);
        truths.push(Sensors::truth(t, &v));
        let f = s.sample(t, &v);
        let k = k as usize;
        assert_eq!(f.position, truths[k.saturating_sub(3)].position, "step {k}");
        assert_eq!(f.velocity, truths[k].velocity);
        assert_eq!(f.accel, truths[k].accel + Vector3::new(0.1, -0.2, 0.3));
    }
}
