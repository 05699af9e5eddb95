//! Rotational dynamics: torque-free tumbling, quaternion norm, rotor spin-up.

use nalgebra::{UnitQuaternion, Vector3};
use sitl_plant::physics::{Inertia, Inputs, PlantModel, PlantState, VehicleParams};

/// A tumbling body with products of inertia and nothing to exert a torque: rotors stopped,
/// no airframe drag torque (C_ADT = 0).
fn torque_free() -> (PlantModel, PlantState) {
    let p = VehicleParams {
        inertia: Inertia {
            ixy: -0.0015,
            ixz: 0.002,
            iyz: 0.001,
            ..Inertia::default()
        },
        drag_torque_coefficient: [0.0; 3],
        ..VehicleParams::default()
    };
    let mut s = PlantState::at_rest(Vector3::new(0.0, 0.0, -1000.0), 0.0);
    s.attitude = UnitQuaternion::from_euler_angles(0.2, -0.4, 1.0);
    // Spinning mostly about the intermediate axis: the most sensitive, chaotic-looking case.
    s.body_rate = Vector3::new(0.3, 2.0, -0.5);
    (PlantModel::new(p), s)
}

fn momentum_and_energy(m: &PlantModel, s: &PlantState) -> (Vector3<f64>, f64) {
    let i = m.params().inertia.matrix();
    let h_body = i * s.body_rate;
    (s.attitude * h_body, 0.5 * s.body_rate.dot(&h_body))
}

#[test]
fn torque_free_tumbling_conserves_world_momentum_and_energy() {
    let (m, mut s) = torque_free();
    let u = Inputs::calm([0.0; 4]);
    let (h0, e0) = momentum_and_energy(&m, &s);
    let mut worst_h: f64 = 0.0;
    let mut worst_e: f64 = 0.0;
    for _ in 0..10_000 {
        s = m.rk4_step(&s, &u, 1e-3);
        let (h, e) = momentum_and_energy(&m, &s);
        worst_h = worst_h.max((h - h0).norm() / h0.norm());
        worst_e = worst_e.max(((e - e0) / e0).abs());
    }
    println!("10 s tumbling: |ΔH|/|H| ≤ {worst_h:.2e}, |ΔE|/E ≤ {worst_e:.2e}");
    assert!(worst_h < 1e-8, "angular momentum drift {worst_h:e}");
    assert!(worst_e < 1e-8, "energy drift {worst_e:e}");
    // and the body really tumbled: the rate changed direction in the body
    assert!((s.body_rate - Vector3::new(0.3, 2.0, -0.5)).norm() > 0.5);
}

#[test]
fn quaternion_stays_unit_over_1e5_tumbling_steps() {
    let (m, mut s) = torque_free();
    let u = Inputs::calm([0.0; 4]);
    let mut worst: f64 = 0.0;
    for _ in 0..100_000 {
        s = m.rk4_step(&s, &u, 1e-3);
        worst = worst.max((s.attitude.quaternion().norm() - 1.0).abs());
    }
    println!("1e5 steps: max | |q| − 1 | = {worst:.2e}");
    assert!(worst < 1e-12, "quaternion norm error {worst:e}");
}

#[test]
fn rotor_spins_up_to_the_analytic_steady_speed_of_eq_4() {
    let p = VehicleParams::default();
    let m = PlantModel::new(p);
    let tau = 0.15;
    let k = p.drag_torque_constant();
    let c = p.viscous_friction;
    let j = p.rotor_inertia;
    // kΩ² + cΩ = τ: roots Ω₁ > 0 > Ω₂.
    let disc = (c * c + 4.0 * k * tau).sqrt();
    let w1 = (-c + disc) / (2.0 * k);
    let w2 = (-c - disc) / (2.0 * k);
    assert!((w1 - p.steady_rotor_speed(tau)).abs() < 1e-9);
    // From rest, j Ω̇ = −k(Ω − Ω₁)(Ω − Ω₂) integrates to
    // (Ω − Ω₁)/(Ω − Ω₂) = (Ω₁/Ω₂)·exp(−k(Ω₁ − Ω₂)t/j).
    let exact = |t: f64| {
        let r = (w1 / w2) * (-k * (w1 - w2) * t / j).exp();
        (w1 - r * w2) / (1.0 - r)
    };
    let mut s = PlantState::at_rest(Vector3::new(0.0, 0.0, -1000.0), 0.0);
    let u = Inputs::calm([tau; 4]);
    let mut worst: f64 = 0.0;
    for n in 1..=10_000 {
        s = m.rk4_step(&s, &u, 1e-3);
        worst = worst.max((s.rotor_speed[0] - exact(n as f64 * 1e-3)).abs());
    }
    println!("spin-up to {w1:.4} rad/s: transient error ≤ {worst:.2e} rad/s");
    assert!(worst < 1e-6, "transient error {worst:e}");
    for w in s.rotor_speed {
        assert!((w - w1).abs() < 1e-6, "after 10 s {w} vs {w1}");
    }
    // 0.15 N·m holds 1170.2 rad/s
    assert!((w1 - 1170.2).abs() < 0.05, "{w1}");
}

/// Motor torque and axle friction act between airframe and rotor, so they must leave the
/// total angular momentum R(Iω + Σ j_z s_i Ω_i ẑ) unchanged: this ties the signs of the motor
/// reaction, the rotor dynamics and the gyroscopic term together. External torques are
/// switched off (no thrust, no rotor or airframe aerodynamic drag torque); the motors run
/// four different torques so the rotors spin up unevenly and the airframe yaws and wobbles.
#[test]
fn internal_motor_torques_conserve_total_angular_momentum() {
    let p = VehicleParams {
        inertia: Inertia {
            ixz: 0.002,
            ..Inertia::default()
        },
        thrust_coefficient: 0.0,
        rotor_drag_coefficient: 0.0,
        drag_torque_coefficient: [0.0; 3],
        ..VehicleParams::default()
    };
    let m = PlantModel::new(p);
    let rotors = p.rotors();
    let total = |s: &PlantState| {
        let mut h = p.inertia.matrix() * s.body_rate;
        for (g, w) in rotors.iter().zip(s.rotor_speed) {
            h.z += p.rotor_inertia * g.spin * w;
        }
        s.attitude * h
    };
    let mut s = PlantState::at_rest(Vector3::new(0.0, 0.0, -1000.0), 500.0);
    s.body_rate = Vector3::new(0.5, -0.3, 0.2);
    let u = Inputs::calm([0.1, 0.05, 0.02, 0.08]);
    let h0 = total(&s);
    let mut worst: f64 = 0.0;
    for _ in 0..5000 {
        s = m.rk4_step(&s, &u, 1e-3);
        worst = worst.max((total(&s) - h0).norm() / h0.norm());
    }
    println!(
        "5 s of uneven motor torques: |ΔH|/|H| ≤ {worst:.2e}, yaw rate now {:.3}",
        s.body_rate.z
    );
    assert!(worst < 1e-10, "total angular momentum drift {worst:e}");
    // the reaction really acted: the airframe yaw rate changed by a lot
    assert!((s.body_rate.z - 0.2).abs() > 0.5);
}
