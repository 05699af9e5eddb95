//! Crashes in the SITL world, reported to the vehicles that suffer them: a vehicle dropped
//! from 5 m hits the ground at 9–9.9 m/s (√(2·g·5) less drag), and a follower flown into
//! its neighbour is stopped by a collision report as their rotor discs meet (0.96 m between
//! centres for the X-4's 0.48 m rotor-tip radius). Both show MAV_STATE_EMERGENCY (telemetry's
//! `emergency`) and say what happened.

mod hostbus;

use autopilot::link::host::{Outgoing, bus};
use autopilot::vehicle::{FlightMode, OffboardSetpoint, VehicleCommand, VehicleEvent};
use hostbus::{send, tel};
use nalgebra::Vector3;
use sitl_plant::harness::sitl::{SitlOptions, SitlWorld};
use sitl_plant::physics::PlantState;
use std::sync::Arc;
use tokio::sync::broadcast::Receiver;

fn texts(rx: &mut Receiver<Arc<Outgoing>>) -> Vec<String> {
    let mut out = Vec::new();
    while let Ok(o) = rx.try_recv() {
        if let Outgoing::Event(VehicleEvent::StatusText(_, s)) = o.as_ref() {
            out.push(s.clone());
        }
    }
    out
}

#[test]
fn a_vehicle_dropped_from_5_m_reports_a_9_9_m_s_ground_impact() {
    let mut world = SitlWorld::new(&SitlOptions {
        vehicles: 1,
        ..SitlOptions::default()
    });
    let (links, mut host) = bus(&world.initial_telemetry());
    let mut rx = links[0].outbox.subscribe();
    world.step(&mut host);
    let (_, agent) = world.vehicle_mut(0).unwrap();
    agent
        .body
        .set_state(PlantState::at_rest(Vector3::new(0.0, 0.0, -5.0), 0.0));
    for _ in 0..1200 {
        world.step(&mut host);
    }
    let said = texts(&mut rx);
    let crash = said
        .iter()
        .find(|t| t.starts_with("Crash: hit the ground at"))
        .unwrap_or_else(|| panic!("{said:?}"));
    let speed: f64 = crash["Crash: hit the ground at ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // drag slows the fall a little below the vacuum figure
    let vacuum = (2.0 * 9.81 * 5.0_f64).sqrt();
    assert!(speed <= vacuum + 0.05 && speed > 9.0, "{crash}");
    assert!(tel(&links[0]).emergency);
}

#[test]
fn a_follower_flown_into_its_neighbour_is_reported_at_rotor_contact() {
    let opts = SitlOptions {
        vehicles: 2,
        ..SitlOptions::default()
    };
    let starts = [Vector3::zeros(), Vector3::new(2.0, 0.0, 0.0)];
    let mut world = SitlWorld::new_at(&opts, &starts);
    let (links, mut host) = bus(&world.initial_telemetry());
    let mut rx: Vec<_> = links.iter().map(|l| l.outbox.subscribe()).collect();
    let mut closest = f64::MAX;
    let mut run =
        |world: &mut SitlWorld, host: &mut _, secs: f64, offboard: Option<Vector3<f64>>| {
            for k in 0..(secs * 1000.0) as usize {
                if let Some(p) = offboard.filter(|_| k % 50 == 0) {
                    let sp = OffboardSetpoint {
                        position: Some(p),
                        ..Default::default()
                    };
                    send(&links[1], 1, VehicleCommand::Setpoint(sp));
                }
                world.step(host);
                let d = (tel(&links[1]).position - tel(&links[0]).position).norm();
                closest = closest.min(d);
            }
        };
    run(&mut world, &mut host, 0.1, None);
    for (i, link) in links.iter().enumerate() {
        let arm = VehicleCommand::Arm {
            arm: true,
            force: false,
        };
        send(link, i, arm);
        send(link, i, VehicleCommand::Takeoff { altitude: None });
    }
    run(&mut world, &mut host, 8.0, None);
    assert!(texts(&mut rx[1]).iter().all(|t| !t.contains("Collision")));
    // vehicle 2 (local origin at its spawn, 2 m north of vehicle 1) is told to fly to
    // vehicle 1's position: 0.5 m short of it, well inside the contact distance
    let onto = Some(Vector3::new(-1.5, 0.0, -2.5));
    send(
        &links[1],
        1,
        VehicleCommand::Setpoint(OffboardSetpoint {
            position: onto,
            ..Default::default()
        }),
    );
    send(&links[1], 1, VehicleCommand::SetMode(FlightMode::Offboard));
    run(&mut world, &mut host, 6.0, onto);
    for (i, other) in [(0, 2), (1, 1)] {
        let said = texts(&mut rx[i]);
        let hit = said
            .iter()
            .find(|t| t.starts_with(&format!("Collision with vehicle {other}: ")))
            .unwrap_or_else(|| panic!("vehicle {}: {said:?}", i + 1));
        let d: f64 = hit
            .split(": ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        // reported as the discs meet: within a few mm of 0.96 m at these speeds (the text
        // rounds to cm)
        assert!(d > 0.9 && d <= 0.96, "{hit}");
        let t = tel(&links[i]);
        assert!(t.emergency, "vehicle {}", i + 1);
        assert_eq!(t.mode, FlightMode::Land, "vehicle {}", i + 1);
    }
    assert!(closest < 0.96, "closest approach {closest} m");
}
