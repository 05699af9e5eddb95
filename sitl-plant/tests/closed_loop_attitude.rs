//! Attitude and body-rate commands flown against the plant, the translation loop bypassed:
//! from a hover at 10 m each controller rolls to 10° on a thrust that keeps the weight
//! carried (settled within 1° in 1.5 s, held within 0.5° after), yaws at 30°/s on a body-rate
//! command (the heading's rate within 3 % of it, 10 % for the PID baseline's bare rate loop)
//! and, back on a trajectory setpoint, stops and comes back to hold where the command found
//! it (within 0.1 m/s after 15 s, never tilting past 30°).

use autopilot::control::{
    AirframeModel, AttitudeCommand, ControlTarget, ControllerKind, FlightController, Orientation,
    Setpoint, Tuning, hover_thrust,
};
use autopilot::hal::{SensorFrame, TimeUs};
use nalgebra::{UnitQuaternion, Vector3};
use sitl_plant::physics::{SensorModel, Sensors, SimVehicle, VehicleParams, WindCoupling};

const DT: f64 = 1e-3;

/// One X-4 hovering at 10 m on ideal sensors, flown by a controller of `kind`.
struct Flight {
    body: SimVehicle,
    sensors: Sensors,
    controller: FlightController,
    frame: SensorFrame,
    k: u64,
}

impl Flight {
    fn new(kind: ControllerKind) -> Flight {
        let p = VehicleParams::default();
        let body = SimVehicle::new(p, Vector3::new(0.0, 0.0, -10.0), p.hover_rotor_speed());
        let mut sensors = Sensors::new(SensorModel::ideal(), 1, 0);
        let frame = sensors.sample(TimeUs::ZERO, &body);
        Flight {
            body,
            sensors,
            controller: FlightController::new(kind, &AirframeModel::x4(), &Tuning::default(), DT),
            frame,
            k: 0,
        }
    }

    /// Flies `target` for `seconds`, calling `each` with every frame.
    fn fly(&mut self, target: ControlTarget, seconds: f64, mut each: impl FnMut(&SensorFrame)) {
        for _ in 0..(seconds / DT).round() as u64 {
            let t = TimeUs(self.k * 1000);
            let cmd = self.controller.track(&self.frame, &target);
            self.body
                .step(&cmd, Vector3::zeros(), WindCoupling::VelocityOffset, t, DT);
            self.k += 1;
            self.frame = self.sensors.sample(TimeUs(self.k * 1000), &self.body);
            each(&self.frame);
        }
    }
}

fn roll_of(f: &SensorFrame) -> f64 {
    f.attitude.euler_angles().0
}

fn heading_of(f: &SensorFrame) -> f64 {
    autopilot::control::geometry::yaw_of(&f.attitude)
}

fn check(kind: ControllerKind) {
    let mut f = Flight::new(kind);
    let hold = Setpoint::hold(Vector3::new(0.0, 0.0, -10.0), 0.0);
    f.fly(ControlTarget::Trajectory(hold), 2.0, |_| {});
    let hover = hover_thrust(&AirframeModel::x4(), &Tuning::default());

    // 10° of roll on the thrust that carries the weight at that tilt
    let roll = 10f64.to_radians();
    let attitude = AttitudeCommand {
        orientation: Orientation::Attitude(UnitQuaternion::from_euler_angles(roll, 0.0, 0.0)),
        thrust: hover / roll.cos(),
    };
    let z0 = f.frame.position.z;
    let (mut t, mut settled, mut worst) = (0.0, None, 0.0_f64);
    f.fly(ControlTarget::Attitude(attitude), 3.0, |fr| {
        t += DT;
        let e = (roll_of(fr) - roll).abs();
        if e > 1f64.to_radians() {
            settled = None;
        } else if settled.is_none() {
            settled = Some(t);
        }
        if t > 1.5 {
            worst = worst.max(e);
        }
    });
    let settled = settled.expect("never within 1°");
    println!(
        "{kind:?}: roll settled within 1° after {settled:.3} s, then within {:.3}°; z moved {:.3} m",
        worst.to_degrees(),
        f.frame.position.z - z0
    );
    assert!(
        settled < 1.5,
        "{kind:?}: roll within 1° only after {settled} s"
    );
    assert!(
        worst < 0.5f64.to_radians(),
        "{kind:?}: roll off by {worst} rad"
    );
    // the weight stays carried: under 10 cm/s of sink or climb
    assert!(
        f.frame.velocity.z.abs() < 0.1,
        "{kind:?}: vz {}",
        f.frame.velocity.z
    );
    // and the vehicle accelerates sideways at g·tan(10°)
    assert!(
        f.frame.velocity.y > 3.0,
        "{kind:?}: vy {}",
        f.frame.velocity.y
    );

    // 30°/s of yaw on body rates, level, hover thrust
    let rate = 30f64.to_radians();
    let rates = AttitudeCommand {
        orientation: Orientation::Rates(Vector3::new(0.0, 0.0, rate)),
        thrust: hover,
    };
    let mut headings = Vec::new();
    f.fly(ControlTarget::Attitude(rates), 4.0, |fr| {
        headings.push(heading_of(fr))
    });
    // the heading's rate over the last 2 s (unwrapped), against the command
    let tail = &headings[2000..];
    let turned: f64 = tail
        .windows(2)
        .map(|w| autopilot::control::geometry::wrap_pi(w[1] - w[0]))
        .sum();
    let measured = turned / ((tail.len() - 1) as f64 * DT);
    println!(
        "{kind:?}: yaw rate {:.2}°/s for 30°/s",
        measured.to_degrees()
    );
    // the cascade tracks the attitude the rates integrate to; the PID baseline, as PX4,
    // hands them to its rate PID alone, whose integral the yaw allocation's saturation
    // freezes during the spin-up (it settles 7 % fast)
    let within = match kind {
        ControllerKind::Smdo => 0.03,
        ControllerKind::Pid => 0.10,
    };
    assert!(
        (measured / rate - 1.0).abs() < within,
        "{kind:?}: yaw rate {measured} rad/s"
    );

    // back on a trajectory: stop and hold where the vehicle went
    let here = f.frame.position;
    let mut tilt_max = 0.0_f64;
    f.fly(
        ControlTarget::Trajectory(Setpoint::hold(here, heading_of(&f.frame))),
        15.0,
        |fr| {
            let up = autopilot::control::geometry::thrust_axis(&fr.attitude);
            tilt_max = tilt_max.max((-up.z).acos());
        },
    );
    let speed = f.frame.velocity.norm();
    println!(
        "{kind:?}: back on a trajectory, {speed:.3} m/s after 15 s, tilted at most {:.1}°",
        tilt_max.to_degrees()
    );
    assert!(speed < 0.1, "{kind:?}: still moving at {speed} m/s");
    assert!(
        tilt_max < 30f64.to_radians(),
        "{kind:?}: tilted {tilt_max} rad"
    );
}

#[test]
fn smdo_tracks_attitude_and_rate_commands() {
    check(ControllerKind::Smdo);
}

#[test]
fn pid_tracks_attitude_and_rate_commands() {
    check(ControllerKind::Pid);
}
