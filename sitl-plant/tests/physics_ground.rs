//! The ground: resting contact, lift-off, touchdowns soft and hard.

use autopilot::hal::{MotorCommand, TimeUs};
use nalgebra::{UnitQuaternion, Vector3};
use sitl_plant::physics::{PlantState, SimVehicle, VehicleParams, WindCoupling};

const DT: f64 = 1e-3;

fn run(v: &mut SimVehicle, cmd: &MotorCommand, wind: Vector3<f64>, steps: u64) {
    let t0 = v.time().0;
    for k in 0..steps {
        v.step(
            cmd,
            wind,
            WindCoupling::VelocityOffset,
            TimeUs(t0 + k * 1000),
            DT,
        );
    }
}

#[test]
fn a_vehicle_rests_without_sinking_bouncing_sliding_or_turning() {
    let p = VehicleParams::default();
    let w = 0.7 * p.hover_rotor_speed();
    let mut s = PlantState::at_rest(Vector3::new(1.0, 2.0, 0.0), w);
    // tilted 5° on uneven legs, so thrust pushes sideways, and the rotors uneven (a yaw torque)
    s.attitude = UnitQuaternion::from_euler_angles(0.087, 0.0, 0.4);
    let mut v = SimVehicle::from_state(p, s);
    let h = p.holding_torque(w);
    let cmd = MotorCommand {
        torque: [1.1 * h, 0.9 * h, h, h],
    };
    // even a 3 m/s wind offset (no surface layer here) must not move it
    run(&mut v, &cmd, Vector3::new(3.0, 0.0, 0.0), 5000);
    let s = v.state();
    assert!(v.on_ground());
    assert_eq!(s.position, Vector3::new(1.0, 2.0, 0.0));
    assert_eq!(s.ground_velocity(), Vector3::zeros());
    assert_eq!(s.body_rate, Vector3::zeros());
    assert_eq!(
        s.attitude,
        UnitQuaternion::from_euler_angles(0.087, 0.0, 0.4)
    );
    assert!(v.crash().is_none());
    // the accelerometer feels the ground holding it up: |f| = g
    assert!((v.specific_force().norm() - p.gravity).abs() < 1e-12);
}

#[test]
fn a_vehicle_lifts_off_once_thrust_exceeds_weight() {
    let p = VehicleParams::default();
    let w_h = p.hover_rotor_speed();
    let mut v = SimVehicle::new(p, Vector3::zeros(), 0.9 * w_h);
    let cmd = MotorCommand { torque: [0.12; 4] };
    let mut lift_off = None;
    for k in 0..3000u64 {
        v.step(
            &cmd,
            Vector3::zeros(),
            WindCoupling::VelocityOffset,
            TimeUs(k * 1000),
            DT,
        );
        if lift_off.is_none() && !v.on_ground() {
            lift_off = Some(v.state().rotor_speed[0]);
        }
    }
    let w_lift = lift_off.expect("never lifted off");
    // it leaves the ground in the step its rotors pass hover speed (≤ 1.3 rad/s per step)
    println!(
        "lift-off at Ω = {w_lift:.3} rad/s (hover {w_h:.3}); altitude after 3 s {:.3} m",
        v.state().altitude()
    );
    assert!(w_lift > w_h && w_lift < w_h + 1.5, "lift-off at {w_lift}");
    assert!(v.state().altitude() > 0.5);
    assert!(v.crash().is_none());
}

#[test]
fn a_hard_touchdown_is_recorded_as_a_crash() {
    let p = VehicleParams::default();
    let mut v = SimVehicle::new(p, Vector3::new(0.0, 0.0, -5.0), 0.0);
    run(&mut v, &MotorCommand::OFF, Vector3::zeros(), 3000);
    let crash = *v.crash().expect("a 5 m drop must crash");
    // √(2·g·5) = 9.90 m/s in vacuum; drag takes off a little
    println!(
        "crash at {:?}: {:.3} m/s, tilt {:.2e} rad",
        crash.time, crash.speed, crash.tilt
    );
    assert!(crash.speed > 9.3 && crash.speed < 9.91, "{}", crash.speed);
    assert!(crash.tilt < 1e-9);
    assert!(crash.time > TimeUs::from_millis(1000) && crash.time < TimeUs::from_millis(1050));
    // and afterwards it lies still on the ground
    assert!(v.on_ground());
    assert_eq!(v.state().position.z, 0.0);
    assert_eq!(v.state().ground_velocity(), Vector3::zeros());
}

#[test]
fn a_gentle_landing_is_not_a_crash() {
    let p = VehicleParams::default();
    // 3 cm drop: 0.77 m/s at contact
    let mut v = SimVehicle::new(p, Vector3::new(0.0, 0.0, -0.03), 0.0);
    run(&mut v, &MotorCommand::OFF, Vector3::zeros(), 500);
    assert!(v.on_ground());
    assert!(v.crash().is_none());
    assert_eq!(v.state().position.z, 0.0);
}

#[test]
fn touching_down_on_its_side_is_a_crash() {
    let p = VehicleParams::default();
    let mut s = PlantState::at_rest(Vector3::new(0.0, 0.0, -0.005), 0.0);
    s.attitude = UnitQuaternion::from_euler_angles(70f64.to_radians(), 0.0, 0.0);
    s.velocity = Vector3::new(0.0, 0.0, 0.3);
    let mut v = SimVehicle::from_state(p, s);
    run(&mut v, &MotorCommand::OFF, Vector3::zeros(), 100);
    let crash = v.crash().expect("70° at touchdown must crash");
    assert!(crash.speed < 1.0);
    assert!(
        (crash.tilt.to_degrees() - 70.0).abs() < 0.5,
        "{}",
        crash.tilt.to_degrees()
    );
}
