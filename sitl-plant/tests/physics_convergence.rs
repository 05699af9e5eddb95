//! RK4's order on a smooth manoeuvre: halving dt cuts the error about 16×.

use nalgebra::{UnitQuaternion, Vector3};
use sitl_plant::physics::{Inputs, PlantModel, PlantState, VehicleParams, WindCoupling};

/// A vehicle aloft climbing at 5 m/s through the air in a 2 m/s crosswind, rolled and
/// tumbling slowly, with four different constant torques: the rotors accelerate unevenly,
/// drag, drag torque, thrust moments, motor reaction and gyroscopic terms all act. Constant
/// inputs keep the right-hand side smooth, so the zero-order hold does not limit the order;
/// and no air-velocity or body-rate component crosses zero (the drag terms x|x| are only C¹
/// there, which would cost RK4 its order) — checked below.
fn manoeuvre() -> (PlantModel, PlantState, Inputs) {
    let p = VehicleParams::default();
    let w_h = p.hover_rotor_speed();
    let mut s = PlantState::at_rest(Vector3::new(0.0, 0.0, -50.0), w_h);
    s.velocity = Vector3::new(4.0, -2.0, -3.0);
    s.attitude = UnitQuaternion::from_euler_angles(0.1, -0.05, 0.3);
    s.body_rate = Vector3::new(0.8, -1.2, 0.7);
    s.rotor_speed = [w_h, 0.995 * w_h, 1.004 * w_h, 0.998 * w_h];
    let h = p.hover_torque();
    let u = Inputs {
        torque: [1.01 * h, 0.99 * h, 1.0 * h, 1.005 * h],
        thrust_scale: [1.0; 4],
        wind: Vector3::new(0.0, 2.0, 0.0),
        coupling: WindCoupling::AirRelative,
    };
    (PlantModel::new(p), s, u)
}

fn run(dt: f64, duration: f64) -> PlantState {
    let (m, mut s, u) = manoeuvre();
    let n = (duration / dt).round() as usize;
    for _ in 0..n {
        s = m.rk4_step(&s, &u, dt);
    }
    s
}

fn error(a: &PlantState, b: &PlantState) -> f64 {
    let mut e = (a.position - b.position).norm()
        + (a.velocity - b.velocity).norm()
        + a.attitude.angle_to(&b.attitude)
        + (a.body_rate - b.body_rate).norm();
    for i in 0..4 {
        e += 1e-3 * (a.rotor_speed[i] - b.rotor_speed[i]).abs();
    }
    e
}

#[test]
fn halving_dt_reduces_the_error_14_to_18_times() {
    let duration = 1.0;
    let reference = run(1.0 / 4096.0, duration);
    let coarse = error(&run(1.0 / 64.0, duration), &reference);
    let fine = error(&run(1.0 / 128.0, duration), &reference);
    let finer = error(&run(1.0 / 256.0, duration), &reference);
    let (m, mut s, u) = manoeuvre();
    for _ in 0..1000 {
        s = m.rk4_step(&s, &u, 1e-3);
        let vb = s.attitude.inverse_transform_vector(&(s.velocity - u.wind));
        assert!(
            vb.abs().min() > 0.1 && s.body_rate.abs().min() > 0.1,
            "{vb} {}",
            s.body_rate
        );
    }
    let r1 = coarse / fine;
    let r2 = fine / finer;
    println!("errors {coarse:.3e} {fine:.3e} {finer:.3e}; ratios {r1:.2} {r2:.2}");
    // the manoeuvre is not trivial: it moved and turned
    assert!((reference.position - Vector3::new(0.0, 0.0, -50.0)).norm() > 2.0);
    assert!((14.0..=18.0).contains(&r1), "ratio {r1}");
    assert!((14.0..=18.0).contains(&r2), "ratio {r2}");
}
