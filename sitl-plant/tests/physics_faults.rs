//! Actuator faults: the chapter's 50 % torque loss and the others, composed.

use autopilot::hal::{MotorCommand, TimeUs};
use nalgebra::Vector3;
use sitl_plant::physics::{
    Fault, FaultError, FaultKind, FaultSchedule, SimVehicle, VehicleParams, WindCoupling,
};

fn hovering() -> SimVehicle {
    let p = VehicleParams::default();
    SimVehicle::new(p, Vector3::new(0.0, 0.0, -50.0), p.hover_rotor_speed())
}

#[test]
fn half_efficiency_halves_the_applied_torque_from_the_start_time() {
    let mut v = hovering();
    v.set_faults(FaultSchedule::new(vec![Fault {
        start: TimeUs::from_millis(4000),
        end: None,
        rotor: 0,
        kind: FaultKind::TorqueEfficiency(0.5),
    }]));
    let cmd = MotorCommand { torque: [0.1; 4] };
    let mut applied = Vec::new();
    for k in 3998..4003u64 {
        v.step(
            &cmd,
            Vector3::zeros(),
            WindCoupling::VelocityOffset,
            TimeUs(k * 1000),
            1e-3,
        );
        applied.push(v.applied_torque());
    }
    assert_eq!(applied[0], [0.1; 4]);
    assert_eq!(applied[1], [0.1; 4]); // the step starting at 3.999 s
    for a in &applied[2..] {
        assert_eq!(*a, [0.05, 0.1, 0.1, 0.1]);
    }
}

#[test]
fn commands_are_clipped_to_the_motor_limits_before_the_fault() {
    let mut v = hovering();
    v.set_faults(FaultSchedule::new(vec![Fault {
        start: TimeUs::ZERO,
        end: None,
        rotor: 1,
        kind: FaultKind::TorqueEfficiency(0.5),
    }]));
    let cmd = MotorCommand {
        torque: [0.5, 0.5, -0.1, f64::NAN],
    };
    v.step(
        &cmd,
        Vector3::zeros(),
        WindCoupling::VelocityOffset,
        TimeUs::ZERO,
        1e-3,
    );
    assert_eq!(v.applied_torque(), [0.22, 0.11, 0.0, 0.0]);
}

#[test]
fn faults_compose_across_rotors_and_time_windows() {
    let s = FaultSchedule::new(vec![
        Fault {
            start: TimeUs::from_millis(1000),
            end: None,
            rotor: 0,
            kind: FaultKind::TorqueEfficiency(0.5),
        },
        Fault {
            start: TimeUs::from_millis(1500),
            end: Some(TimeUs::from_millis(2500)),
            rotor: 0,
            kind: FaultKind::TorqueEfficiency(0.5),
        },
        Fault {
            start: TimeUs::from_millis(2000),
            end: Some(TimeUs::from_millis(3000)),
            rotor: 2,
            kind: FaultKind::MotorStop,
        },
        Fault {
            start: TimeUs::ZERO,
            end: None,
            rotor: 3,
            kind: FaultKind::ThrustEfficiency(0.8),
        },
    ]);
    let at = |ms| s.effects(TimeUs::from_millis(ms));
    assert_eq!(at(500).torque_scale, [1.0, 1.0, 1.0, 1.0]);
    assert_eq!(at(1200).torque_scale, [0.5, 1.0, 1.0, 1.0]);
    assert_eq!(at(2200).torque_scale, [0.25, 1.0, 0.0, 1.0]);
    assert_eq!(at(2500).torque_scale, [0.5, 1.0, 0.0, 1.0]); // end is exclusive
    assert_eq!(at(3000).torque_scale, [0.5, 1.0, 1.0, 1.0]);
    assert_eq!(at(0).thrust_scale, [1.0, 1.0, 1.0, 0.8]);
}

#[test]
fn a_stopped_motor_spins_down_and_a_thrust_loss_drops_the_vehicle() {
    let p = VehicleParams::default();
    let mut v = hovering();
    v.set_faults(FaultSchedule::new(vec![
        Fault {
            start: TimeUs::ZERO,
            end: None,
            rotor: 2,
            kind: FaultKind::MotorStop,
        },
        Fault {
            start: TimeUs::ZERO,
            end: None,
            rotor: 3,
            kind: FaultKind::ThrustEfficiency(0.5),
        },
    ]));
    let cmd = MotorCommand {
        torque: [p.hover_torque(); 4],
    };
    v.step(
        &cmd,
        Vector3::zeros(),
        WindCoupling::VelocityOffset,
        TimeUs::ZERO,
        1e-3,
    );
    let d = v.model().derivative(v.state(), v.inputs());
    // rotor 3 (index 2) decelerates at (kΩ_h² + c_vΩ_h)/j_z = 887 rad/s²
    assert!((d.rotor_speed[2] + p.hover_torque() / p.rotor_inertia).abs() < 2.0);
    // half of one rotor's thrust missing: 1/8 g less, while rotor 3 is still near hover
    assert!(
        (d.velocity.z - p.gravity / 8.0).abs() < 0.01,
        "{}",
        d.velocity.z
    );
}

#[test]
fn malformed_faults_are_refused() {
    let f = |rotor, kind| Fault {
        start: TimeUs::ZERO,
        end: None,
        rotor,
        kind,
    };
    assert_eq!(
        FaultSchedule::try_new(vec![f(4, FaultKind::MotorStop)]),
        Err(FaultError::NoSuchRotor { index: 0, rotor: 4 })
    );
    assert!(matches!(
        FaultSchedule::try_new(vec![
            f(0, FaultKind::MotorStop),
            f(1, FaultKind::TorqueEfficiency(1.5))
        ]),
        Err(FaultError::BadEfficiency { index: 1, .. })
    ));
    let mut s = FaultSchedule::none();
    assert!(s.push(f(0, FaultKind::ThrustEfficiency(-0.1))).is_err());
    assert!(s.push(f(0, FaultKind::ThrustEfficiency(0.9))).is_ok());
    assert_eq!(s.faults().len(), 1);
}
