//! Hover equilibrium and free fall: the plant's two exact reference cases.

use autopilot::hal::{MotorCommand, TimeUs};
use nalgebra::Vector3;
use sitl_plant::physics::{
    Inputs, PlantModel, PlantState, SimVehicle, VehicleParams, WindCoupling, derivative,
};

#[test]
fn hover_rotor_speed_holds_the_vehicle_still() {
    let p = VehicleParams::default();
    let w_h = p.hover_rotor_speed();
    // √(mg/4b) with b = (ρ/2)c_rdf = 1.3234e-5 N·s²: 896.8 rad/s.
    assert!((w_h - 896.8).abs() < 0.05, "hover speed {w_h}");
    let tau_h = p.hover_torque();
    // eq. 4 steady state: τ = (ρ/2)c_rdt Ω² + c_v Ω = 0.08603 + 0.00269 N·m.
    let eq4 = 0.5 * p.air_density * p.rotor_drag_coefficient * w_h * w_h + p.viscous_friction * w_h;
    assert!((tau_h - eq4).abs() < 1e-15);
    assert!((tau_h - 0.0887).abs() < 5e-5, "hover torque {tau_h}");

    let s = PlantState::at_rest(Vector3::new(0.0, 0.0, -5.0), w_h);
    let d = derivative(&s, &Inputs::calm([tau_h; 4]), &p);
    assert!(
        d.velocity.norm() < 1e-9,
        "acceleration {}",
        d.velocity.norm()
    );
    assert!(
        d.body_rate.norm() < 1e-9,
        "angular acceleration {}",
        d.body_rate
    );
    for wd in d.rotor_speed {
        // The holding torque is exactly eq. 4's steady state: no rotor acceleration.
        assert!(wd.abs() < 1e-9, "rotor acceleration {wd}");
    }
    // The accelerometer reads the thrust: −g along body z.
    assert!((d.specific_force - Vector3::new(0.0, 0.0, -p.gravity)).norm() < 1e-12);
}

#[test]
fn hover_is_held_for_ten_seconds_through_the_vehicle_api() {
    let p = VehicleParams::default();
    let start = Vector3::new(1.0, 2.0, -5.0);
    let mut v = SimVehicle::new(p, start, p.hover_rotor_speed());
    let cmd = MotorCommand {
        torque: [p.hover_torque(); 4],
    };
    for k in 0..10_000u64 {
        v.step(
            &cmd,
            Vector3::zeros(),
            WindCoupling::VelocityOffset,
            TimeUs(k * 1000),
            1e-3,
        );
    }
    let s = v.state();
    assert!(
        (s.position - start).norm() < 1e-9,
        "drift {}",
        (s.position - start).norm()
    );
    assert!(s.body_rate.norm() < 1e-9);
    assert_eq!(v.applied_torque(), [p.hover_torque(); 4]);
    assert!(!v.on_ground() && v.crash().is_none());
}

/// The reference figure: 1 s of free fall from rest lands within 1e-9 m of g/2. Airframe drag
/// would spoil that (at 9.8 m/s it is 5.7 N), so this vehicle has C_ADF = 0 — a fall in
/// vacuum, where the acceleration is exactly g and RK4 is exact. The next test keeps the drag
/// and compares against the closed-form quadratic-drag fall instead.
#[test]
fn free_fall_in_vacuum_drops_g_over_two_in_one_second() {
    let p = VehicleParams {
        drag_area: [0.0; 3],
        ..VehicleParams::default()
    };
    let mut v = SimVehicle::new(p, Vector3::new(0.0, 0.0, -100.0), 0.0);
    for k in 0..1000u64 {
        v.step(
            &MotorCommand::OFF,
            Vector3::zeros(),
            WindCoupling::VelocityOffset,
            TimeUs(k * 1000),
            1e-3,
        );
    }
    let fallen = v.state().position.z + 100.0;
    assert!((fallen - p.gravity / 2.0).abs() < 1e-9, "fell {fallen}");
    assert!((v.state().velocity.z - p.gravity).abs() < 1e-9);
    assert_eq!(v.state().rotor_speed, [0.0; 4]);
}

#[test]
fn free_fall_with_drag_matches_the_closed_form() {
    let p = VehicleParams::default();
    let model = PlantModel::new(p);
    // Level, falling along body z: drag (ρ/2)C_z v², terminal speed v_t = √(2mg/(ρ C_z)),
    // z(t) = (v_t²/g)·ln cosh(g t / v_t).
    let vt = (2.0 * p.mass * p.gravity / (p.air_density * p.drag_area[2])).sqrt();
    let mut s = PlantState::at_rest(Vector3::new(0.0, 0.0, -100.0), 0.0);
    let u = Inputs::calm([0.0; 4]);
    for _ in 0..1000 {
        s = model.rk4_step(&s, &u, 1e-3);
    }
    let exact = vt * vt / p.gravity * (p.gravity / vt).cosh().ln();
    let fallen = s.position.z + 100.0;
    assert!(
        (fallen - exact).abs() < 1e-9,
        "fell {fallen}, closed form {exact}"
    );
    // and the drag is not negligible: 13 mm short of the vacuum fall
    assert!(p.gravity / 2.0 - fallen > 0.01);
}
