//! GNSS switched off at 20 m in Hold (MAV_CMD_INJECT_FAILURE as the link hands it over):
//! the vehicle notices from its data alone, reports it, descends without a position and
//! lands softly, disarming as after any landing.

use autopilot::link::host::{Outgoing, VehicleLink, bus};
use autopilot::vehicle::{
    Altitude, FlightMode, LandedState, MAV_PARAM_TYPE_REAL32, Response, Telemetry, VehicleCommand,
    VehicleEvent,
};
use nalgebra::Vector3;
use sitl_plant::harness::sitl::{SitlOptions, SitlWorld};
use tokio::sync::broadcast::Receiver;

/// The world of one vehicle, its link, its status texts and the plant's truth.
struct Flight {
    world: SitlWorld,
    host: autopilot::link::host::HostBus,
    link: VehicleLink,
    outbox: Receiver<std::sync::Arc<Outgoing>>,
    texts: Vec<(f64, String)>,
}

impl Flight {
    fn new() -> Self {
        let mut world = SitlWorld::new(&SitlOptions {
            vehicles: 1,
            ..SitlOptions::default()
        });
        let (mut links, host) = bus(&world.initial_telemetry());
        let link = links.remove(0);
        let outbox = link.outbox.subscribe();
        Flight {
            world,
            host,
            link,
            outbox,
            texts: Vec::new(),
        }
    }

    /// `command` at this step boundary, as the link hands it over; its answer.
    fn send(&mut self, command: VehicleCommand) -> Response {
        let now = self.world.time();
        let (v, _) = self.world.vehicle_mut(0).unwrap();
        v.command(command, now)
    }

    fn tel(&self) -> Telemetry {
        *self.link.telemetry.borrow()
    }

    fn t(&self) -> f64 {
        self.world.time().as_secs_f64()
    }

    /// The plant's true position and velocity.
    fn truth(&mut self) -> (Vector3<f64>, Vector3<f64>, bool) {
        let (_, a) = self.world.vehicle_mut(0).unwrap();
        let s = a.body.state();
        (s.position, s.ground_velocity(), a.body.on_ground())
    }

    /// One step; keeps the status texts.
    fn step(&mut self) {
        self.world.step(&mut self.host);
        while let Ok(o) = self.outbox.try_recv() {
            if let Outgoing::Event(VehicleEvent::StatusText(_, s)) = o.as_ref() {
                self.texts
                    .push((self.world.time().as_secs_f64(), s.clone()));
            }
        }
    }

    fn run_until(&mut self, limit: f64, done: impl Fn(&Telemetry) -> bool) -> bool {
        let end = self.t() + limit;
        while self.t() < end {
            self.step();
            if done(&self.tel()) {
                return true;
            }
        }
        false
    }

    fn said(&self, part: &str) -> Option<f64> {
        self.texts
            .iter()
            .find(|(_, s)| s.contains(part))
            .map(|(t, _)| *t)
    }
}

#[test]
fn gps_off_at_20_m_descends_without_a_position_lands_softly_and_disarms() {
    let mut f = Flight::new();
    f.step();
    let ok = Response::Accepted;
    assert_eq!(
        f.send(VehicleCommand::SetParam {
            name: "SYS_FAILURE_EN".into(),
            mav_type: MAV_PARAM_TYPE_REAL32,
            raw: 1.0,
        }),
        ok
    );
    assert_eq!(
        f.send(VehicleCommand::Arm {
            arm: true,
            force: false,
        }),
        ok
    );
    assert_eq!(
        f.send(VehicleCommand::Takeoff {
            altitude: Some(Altitude::AboveHome(20.0)),
        }),
        ok
    );
    assert!(f.run_until(40.0, |t| t.mode == FlightMode::Hold && t.armed));
    // settle in Hold at 20 m
    f.run_until(3.0, |_| false);
    let t = f.tel();
    assert!((t.home.z - t.position.z - 20.0).abs() < 0.2, "{t:?}");
    assert!(t.health.gnss);
    let (at_loss, _, _) = f.truth();
    assert_eq!(
        f.send(VehicleCommand::InjectFailure {
            unit: 4,
            kind: 1,
            instance: 0,
        }),
        ok
    );
    let t0 = f.t();
    assert!(f.run_until(3.0, |t| !t.health.gnss));
    let noticed = f.t() - t0;
    let t = f.tel();
    assert_eq!((t.mode, t.failsafe), (FlightMode::Land, true));
    assert!(t.health.baro && t.health.gyro);
    // noticed after COM_POS_FS_DELAY (1 s) without a fix, at the first step past it
    assert!((1.0..1.01).contains(&noticed), "noticed after {noticed} s");
    assert!(
        f.said("No valid local position estimate").is_some(),
        "{:?}",
        f.texts
    );
    assert!(f.said("switching to Descend").is_some(), "{:?}", f.texts);
    // a mode that needs a position is refused meanwhile
    assert!(matches!(
        f.send(VehicleCommand::SetMode(FlightMode::Hold)),
        Response::TemporarilyRejected(_)
    ));
    f.step();
    assert_eq!(f.tel().mode, FlightMode::Land);

    // down to the ground: the truth's sink rate at contact, the drift from the loss point
    let mut last_vz = 0.0;
    let mut touchdown = None;
    let mut drift: f64 = 0.0;
    let end = f.t() + 90.0;
    while f.t() < end && f.tel().armed {
        let (p, v, grounded) = f.truth();
        drift = drift.max((p - at_loss).xy().norm());
        if grounded && touchdown.is_none() {
            touchdown = Some((f.t(), last_vz));
        }
        last_vz = v.z;
        f.step();
    }
    let t = f.tel();
    let (landed_at, sink) = touchdown.expect("touched down");
    println!(
        "GPS off at 20 m: noticed after {noticed:.3} s, touchdown {:.1} s after the loss at {sink:.2} m/s, drift {drift:.2} m, disarmed at {:.1} s",
        landed_at - t0,
        f.t() - t0
    );
    assert!(!t.armed && t.landed == LandedState::OnGround, "{t:?}");
    assert!(sink <= 1.0, "touchdown at {sink} m/s");
    // calm air: only what the last horizontal motion and the held integrator do
    assert!(drift < 1.0, "drifted {drift} m");
    assert!(f.world.vehicle_mut(0).unwrap().1.body.crash().is_none());
    assert!(f.said("Disarmed").is_some());
}
