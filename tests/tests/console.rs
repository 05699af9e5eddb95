//! The console of a scripted flight in the SITL world, socket-free: a refused command, arming,
//! a take-off, a two-waypoint mission, an offboard-loss failsafe and a landing (and, apart, a
//! stream of refused setpoints, a crash and a headless run), each a
//! `tracing` event with the vehicle's system id and the simulation time, captured in both of
//! the console's formats (PX4-like text and JSON lines) and checked in order.

mod hostbus;

use autopilot::link::host::bus;
use autopilot::vehicle::{FlightMode, MissionItem, OffboardSetpoint, VehicleCommand};
use hostbus::{send, tel};
use serde_json::Value;
use sitl_plant::console::layer::{ConsoleLayer, Format};
use sitl_plant::harness::sitl::{SitlOptions, SitlWorld};
use std::io::Write;
use std::sync::{Arc, Mutex};
use tracing_subscriber::layer::SubscriberExt;

/// A console writer the test keeps a handle on.
#[derive(Clone, Default)]
struct Buffer(Arc<Mutex<Vec<u8>>>);

impl Write for Buffer {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Buffer {
    fn text(&self) -> String {
        String::from_utf8(self.0.lock().unwrap().clone()).unwrap()
    }
}

/// A local-frame (MAV_FRAME_LOCAL_NED) waypoint at (x, y) m, 2.5 m up.
fn waypoint(x: f64, y: f64) -> MissionItem {
    MissionItem {
        frame: 1,
        command: 16,
        autocontinue: true,
        params: [0.0; 4],
        x: (x * 1e4) as i32,
        y: (y * 1e4) as i32,
        z: -2.5,
    }
}

/// The scripted flight of vehicle 1 (system id 1) of a one-vehicle world.
fn fly() {
    let mut world = SitlWorld::new(&SitlOptions {
        vehicles: 1,
        ..SitlOptions::default()
    });
    let (links, mut host) = bus(&world.initial_telemetry());
    let run = |world: &mut SitlWorld, host: &mut _, secs: f64| {
        for _ in 0..(secs * 1000.0).round() as usize {
            world.step(host);
        }
    };
    run(&mut world, &mut host, 0.5);
    send(&links[0], 0, VehicleCommand::ChangeSpeed(-1.0));
    send(
        &links[0],
        0,
        VehicleCommand::Arm {
            arm: true,
            force: false,
        },
    );
    send(&links[0], 0, VehicleCommand::Takeoff { altitude: None });
    run(&mut world, &mut host, 12.0);
    send(
        &links[0],
        0,
        VehicleCommand::UploadMission(vec![waypoint(2.0, 0.0), waypoint(2.0, 2.0)]),
    );
    send(&links[0], 0, VehicleCommand::MissionStart { first: None });
    run(&mut world, &mut host, 15.0);
    assert_eq!(tel(&links[0]).mission.state, 5, "the mission is finished");
    // offboard at the last waypoint, then silence: the offboard-loss failsafe holds
    let here = tel(&links[0]).position - tel(&links[0]).local_origin;
    let sp = OffboardSetpoint {
        position: Some(here),
        ..Default::default()
    };
    send(&links[0], 0, VehicleCommand::Setpoint(sp));
    send(&links[0], 0, VehicleCommand::SetMode(FlightMode::Offboard));
    run(&mut world, &mut host, 3.0);
    send(&links[0], 0, VehicleCommand::Land);
    run(&mut world, &mut host, 15.0);
    let t = tel(&links[0]);
    assert!(!t.armed, "landed and disarmed: {t:?}");
}

/// The flight's console in both formats, from one run (both layers see the same events).
fn consoles() -> (String, String) {
    let (text, json) = (Buffer::default(), Buffer::default());
    let subscriber = tracing_subscriber::registry()
        .with(ConsoleLayer::new(Format::Text, text.clone()))
        .with(ConsoleLayer::new(Format::Json, json.clone()));
    tracing::subscriber::with_default(subscriber, fly);
    (text.text(), json.text())
}

/// What the console must show, in this order (each a JSON line's level, message start and
/// `by` field, if it has one).
const EXPECTED: &[(&str, &str, Option<&str>)] = &[
    (
        "WARN",
        "Speed change denied: speed -1 is not positive",
        Some("gcs 255/0"),
    ),
    ("INFO", "Armed by external command", Some("gcs 255/0")),
    (
        "INFO",
        "Mode changed to TAKEOFF (was LOITER)",
        Some("gcs 255/0"),
    ),
    ("INFO", "Takeoff detected", None),
    ("INFO", "Takeoff complete", None),
    (
        "INFO",
        "Mode changed to LOITER (was TAKEOFF)",
        Some("vehicle"),
    ),
    ("INFO", "Mission of 2 items stored", Some("gcs 255/0")),
    (
        "INFO",
        "Mode changed to MISSION (was LOITER)",
        Some("gcs 255/0"),
    ),
    ("INFO", "Mission item 0 reached", None),
    ("INFO", "Mission item 1 reached", None),
    ("INFO", "Mission finished", None),
    (
        "INFO",
        "Mode changed to OFFBOARD (was MISSION)",
        Some("gcs 255/0"),
    ),
    ("WARN", "Offboard setpoints lost", None),
    (
        "INFO",
        "Mode changed to LOITER (was OFFBOARD)",
        Some("vehicle"),
    ),
    ("WARN", "Failsafe activated: LOITER", None),
    (
        "INFO",
        "Mode changed to LAND (was LOITER)",
        Some("gcs 255/0"),
    ),
    ("INFO", "Landing detected", None),
    ("INFO", "Disarmed: landed", None),
];

#[test]
fn a_scripted_flight_shows_on_the_console_in_order_with_sysid_and_sim_time() {
    let (text, json) = consoles();
    let lines: Vec<Value> = json
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    let text_lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), text_lines.len(), "{text}");
    // every event: the vehicle's target, its system id, non-decreasing simulation time,
    // and the same event in both formats
    let mut last = 0.0;
    for (j, l) in lines.iter().zip(&text_lines) {
        assert_eq!(j["target"], "x4::vehicle", "{j}");
        assert_eq!(j["sysid"], 1, "{j}");
        let t = j["t"].as_f64().unwrap();
        assert!(t >= last, "time went back at {j}");
        last = t;
        let level = j["level"].as_str().unwrap();
        let message = j["message"].as_str().unwrap();
        let head = format!("{level:<5} [vehicle 1] t={t:.3} {message}");
        assert!(l.starts_with(&head), "{l}\nagainst\n{head}");
    }
    // the expected events, in order (others may come between them)
    let mut at = 0;
    for (level, message, by) in EXPECTED {
        let found = lines[at..]
            .iter()
            .position(|j| j["message"].as_str().unwrap().starts_with(message))
            .unwrap_or_else(|| panic!("no {message:?} after line {at}:\n{text}"));
        let j = &lines[at + found];
        assert_eq!(j["level"], *level, "{j}");
        assert_eq!(j["by"].as_str(), *by, "{j}");
        at += found + 1;
    }
    // times where the script put them: arming at 0.5 s, the loss COM_OF_LOSS_T (1 s) after
    // the last setpoint
    let time_of = |m: &str| {
        lines
            .iter()
            .find(|j| j["message"].as_str().unwrap().starts_with(m))
            .and_then(|j| j["t"].as_f64())
            .unwrap()
    };
    assert_eq!(time_of("Armed by external command"), 0.5);
    let offboard = time_of("Mode changed to OFFBOARD");
    let lost = time_of("Offboard setpoints lost") - offboard;
    assert!(
        (0.4..=1.1).contains(&lost),
        "lost {lost} s after entering offboard"
    );
    // and the text console reads like PX4's
    assert!(
        text_lines
            .contains(&"INFO  [vehicle 1] t=0.500 Armed by external command by=\"gcs 255/0\""),
        "{text}"
    );
}

#[test]
fn the_same_flight_gives_the_same_console_byte_for_byte() {
    assert_eq!(consoles(), consoles());
}

#[test]
fn a_stream_of_refused_setpoints_is_one_warning_a_second_with_the_repeats_counted() {
    let json = Buffer::default();
    let subscriber =
        tracing_subscriber::registry().with(ConsoleLayer::new(Format::Json, json.clone()));
    tracing::subscriber::with_default(subscriber, || {
        let mut world = SitlWorld::new(&SitlOptions {
            vehicles: 1,
            ..SitlOptions::default()
        });
        let (links, mut host) = bus(&world.initial_telemetry());
        // 100 Hz for 2.5 s, every setpoint beyond the speed limit
        for k in 0..2500 {
            if k % 10 == 0 {
                let sp = OffboardSetpoint {
                    velocity: Some(nalgebra::Vector3::new(100.0, 0.0, 0.0)),
                    ..Default::default()
                };
                send(&links[0], 0, VehicleCommand::Setpoint(sp));
            }
            world.step(&mut host);
        }
    });
    let refused: Vec<Value> = json
        .text()
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .filter(|j| {
            j["message"]
                .as_str()
                .unwrap()
                .starts_with("Offboard setpoint rejected")
        })
        .collect();
    // at 0, 1 and 2 s; the second and third say 99 were held back before them
    assert_eq!(refused.len(), 3, "{refused:?}");
    assert_eq!(
        refused
            .iter()
            .map(|j| j["t"].as_f64().unwrap())
            .collect::<Vec<_>>(),
        [0.0, 1.0, 2.0]
    );
    assert!(refused.iter().all(|j| j["level"] == "WARN"));
    assert_eq!(refused[0].get("repeats"), None);
    assert_eq!(refused[1]["repeats"], 99);
    assert_eq!(refused[2]["repeats"], 99);
}

/// The headless run's console, as JSON lines.
fn headless(threads: usize) -> String {
    use sitl_plant::harness::{MemorySink, NoClock, RunOptions, builtin, run};
    let json = Buffer::default();
    let subscriber =
        tracing_subscriber::registry().with(ConsoleLayer::new(Format::Json, json.clone()));
    tracing::subscriber::with_default(subscriber, || {
        let scenario = builtin("reconfigure", None).unwrap();
        let opts = RunOptions {
            threads,
            log_every: 1000,
            ..RunOptions::default()
        };
        run(
            &scenario,
            &opts,
            &mut MemorySink { rows: Vec::new() },
            &NoClock,
        )
        .unwrap();
    });
    json.text()
}

#[test]
fn a_headless_run_tells_its_take_offs_and_layout_changes_the_same_on_any_thread_count() {
    let serial = headless(1);
    assert_eq!(serial, headless(1), "the same run, the same bytes");
    assert_eq!(serial, headless(3), "threads change nothing");
    let lines: Vec<Value> = serial
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let takeoffs: Vec<u64> = lines
        .iter()
        .filter(|j| j["message"] == "Takeoff detected")
        .map(|j| j["sysid"].as_u64().unwrap())
        .collect();
    assert_eq!(takeoffs, [1, 2, 3], "{serial}");
    // reconfigure: the leader handed on at 6 s, the spacing changed at 8 s
    let changes: Vec<f64> = lines
        .iter()
        .filter(|j| j["target"] == "x4::leader")
        .map(|j| j["t"].as_f64().unwrap())
        .collect();
    assert_eq!(changes.len(), 2, "{serial}");
    assert!(
        (6.0..6.1).contains(&changes[0]) && (8.0..8.1).contains(&changes[1]),
        "{serial}"
    );
}

#[test]
fn a_crash_is_an_error_on_the_console() {
    use sitl_plant::physics::PlantState;
    let json = Buffer::default();
    let subscriber =
        tracing_subscriber::registry().with(ConsoleLayer::new(Format::Json, json.clone()));
    tracing::subscriber::with_default(subscriber, || {
        let mut world = SitlWorld::new(&SitlOptions {
            vehicles: 2,
            ..SitlOptions::default()
        });
        let (_links, mut host) = bus(&world.initial_telemetry());
        world.step(&mut host);
        let (_, agent) = world.vehicle_mut(1).unwrap();
        let above = agent.body.state().position - nalgebra::Vector3::new(0.0, 0.0, 5.0);
        agent.body.set_state(PlantState::at_rest(above, 0.0));
        for _ in 0..1200 {
            world.step(&mut host);
        }
    });
    let crash: Value = json
        .text()
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .find(|j| {
            j["message"]
                .as_str()
                .unwrap()
                .starts_with("Crash: hit the ground")
        })
        .unwrap_or_else(|| panic!("{}", json.text()));
    assert_eq!(
        (&crash["level"], &crash["sysid"]),
        (&"ERROR".into(), &2.into()),
        "{crash}"
    );
    assert!(
        (0.9..1.2).contains(&crash["t"].as_f64().unwrap()),
        "{crash}"
    );
}
