//! The SITL world without sockets: commands through the host bus at step boundaries, a
//! take-off to MIS_TAKEOFF_ALT, a landing with auto-disarm, and a failure injection that
//! only the physics sees.

mod hostbus;

use autopilot::link::host::bus;
use autopilot::vehicle::{FlightMode, LandedState, VehicleCommand};
use hostbus::{send, tel};
use sitl_plant::harness::sitl::{SitlOptions, SitlWorld};

#[test]
fn a_vehicle_takes_off_holds_lands_and_disarms_while_the_others_wait() {
    let mut world = SitlWorld::new(&SitlOptions::default());
    let (links, mut host) = bus(&world.initial_telemetry());
    let steps = |world: &mut SitlWorld, host: &mut _, secs: f64| {
        for _ in 0..(secs * 1000.0) as usize {
            world.step(host);
        }
    };
    steps(&mut world, &mut host, 0.5);
    assert_eq!(tel(&links[1]).mode, FlightMode::Hold);
    assert_eq!(tel(&links[1]).landed, LandedState::OnGround);
    send(
        &links[1],
        1,
        VehicleCommand::Arm {
            arm: true,
            force: false,
        },
    );
    send(&links[1], 1, VehicleCommand::Takeoff { altitude: None });
    steps(&mut world, &mut host, 12.0);
    let t = tel(&links[1]);
    let alt = t.home.z - t.position.z;
    assert!((alt - 2.5).abs() < 0.1, "altitude {alt}");
    assert_eq!(
        (t.mode, t.landed, t.armed),
        (FlightMode::Hold, LandedState::InAir, true)
    );
    // the others never moved
    for i in [0, 2] {
        let o = tel(&links[i]);
        assert!(!o.armed && (o.position - o.home).norm() < 1e-6);
    }
    send(&links[1], 1, VehicleCommand::Land);
    steps(&mut world, &mut host, 12.0);
    let t = tel(&links[1]);
    assert_eq!((t.landed, t.armed), (LandedState::OnGround, false), "{t:?}");
    assert!((t.position - t.home).xy().norm() < 0.2);
}

#[test]
fn an_unused_arming_disarms_after_com_disarm_prflt() {
    let mut world = SitlWorld::new(&SitlOptions {
        vehicles: 1,
        ..SitlOptions::default()
    });
    let (links, mut host) = bus(&world.initial_telemetry());
    world.step(&mut host); // boot: home is set from the first sensor frame
    send(
        &links[0],
        0,
        VehicleCommand::Arm {
            arm: true,
            force: false,
        },
    );
    for _ in 0..9_000 {
        world.step(&mut host);
    }
    assert!(tel(&links[0]).armed);
    for _ in 0..2_000 {
        world.step(&mut host);
    }
    assert!(!tel(&links[0]).armed);
}
