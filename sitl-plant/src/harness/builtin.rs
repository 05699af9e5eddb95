//! The built-in scenarios (`x4 sim --list`): `hover`, `step`, `paper`, `paper-nofault`,
//! `formation` (N vehicles) and `reconfigure`.

use super::scenario::{
    Commands, FaultChoice, FaultConfig, GustConfig, Scenario, SensorChoice, StepCommand, WindConfig,
};
use crate::physics::VehicleParams;
use autopilot::control::Tuning;
use autopilot::formation::{
    Avoidance, FormationChange, FormationEvent, FormationGeometry, FrameAlign, LeaderPath,
    SinusoidPath, SlotIndex, StartSchedule, entry_time,
};

/// Names accepted by `x4 sim`, with a line about each.
pub const BUILTIN: [(&str, &str); 6] = [
    (
        "hover",
        "one vehicle takes off from the ground to 2 m and holds; 15 s, no wind, no fault",
    ),
    (
        "step",
        "one vehicle: take-off, then 1 m steps in x, y and up, then a 90° yaw step; 25 s",
    ),
    (
        "paper",
        "the chapter's section 7: 3 vehicles, sinusoid at 2 m/s, gusts, 50 % torque loss on follower 1 at 4 s",
    ),
    ("paper-nofault", "`paper` without the motor fault"),
    (
        "formation",
        "the `paper` flight with N vehicles (--vehicles N) in the triangular pattern",
    ),
    (
        "reconfigure",
        "`paper-nofault`, leader handed to follower 2 at 6 s, spacing 3 → 4 m at 8 s; 15 s",
    ),
];

/// The built-in scenario `name` for `vehicles` vehicles (only `formation` uses the count).
pub fn builtin(name: &str, vehicles: Option<usize>) -> Option<Scenario> {
    match name {
        "hover" => Some(hover()),
        "step" => Some(step()),
        "paper" => Some(paper(true)),
        "paper-nofault" => Some(paper(false)),
        "formation" => {
            let mut s = paper(false);
            s.name = "formation".into();
            s.description = BUILTIN[4].1.into();
            s.vehicles = vehicles.unwrap_or(3);
            s.commands =
                formation_commands(SinusoidPath::default(), Avoidance::default(), Vec::new());
            // A large triangle's deepest row climbs far (rows step up by h): the flight lasts
            // until its entry is over plus 3 s, at least the chapter's 10 s, and is scored
            // over its last 2 s.
            let last = SlotIndex::of_vehicle(s.vehicles - 1);
            let path = LeaderPath::Sinusoid(SinusoidPath::default());
            let entry = StartSchedule::default().anti_collision_hold
                + entry_time(&FormationGeometry::default(), &path, last);
            s.duration = (entry + 3.0).max(10.0).ceil();
            s.metric_window = [s.duration - 2.0, s.duration];
            Some(s)
        }
        "reconfigure" => Some(reconfigure()),
        _ => None,
    }
}

/// The chapter's wind (section 7): steady (−1, 0, 0) m/s, a +2 m/s east gust from 3 s
/// for 1.5 s and a +1 m/s down gust from 5.5 s for 1 s.
pub fn chapter_wind() -> WindConfig {
    WindConfig {
        steady: [-1.0, 0.0, 0.0],
        gusts: vec![
            GustConfig {
                start: 3.0,
                duration: 1.5,
                amplitude: [0.0, 2.0, 0.0],
            },
            GustConfig {
                start: 5.5,
                duration: 1.0,
                amplitude: [0.0, 0.0, 1.0],
            },
        ],
        ..WindConfig::default()
    }
}

fn hover() -> Scenario {
    Scenario {
        name: "hover".into(),
        description: BUILTIN[0].1.into(),
        duration: 15.0,
        dt: 0.001,
        vehicles: 1,
        vehicle: VehicleParams::default(),
        controller: Tuning::default(),
        commands: Commands::Formation {
            geometry: FormationGeometry::default(),
            path: LeaderPath::Hover {
                origin: [0.0; 3],
                altitude: 2.0,
                climb_time: 2.0,
            },
            schedule: StartSchedule::default(),
            events: Vec::new(),
            transition_time: 3.0,
            frame: FrameAlign::World,
            avoidance: Avoidance::off(),
        },
        wind: WindConfig::default(),
        faults: Vec::new(),
        sensors: SensorChoice::Ideal,
        metric_window: [10.0, 15.0],
    }
}

fn step() -> Scenario {
    let s = |at: f64, offset: [f64; 3], yaw_deg: f64| StepCommand {
        at,
        offset,
        yaw_deg,
    };
    Scenario {
        name: "step".into(),
        description: BUILTIN[1].1.into(),
        duration: 25.0,
        commands: Commands::Steps {
            takeoff_altitude: 2.0,
            climb_time: 2.0,
            steps: vec![
                s(5.0, [1.0, 0.0, 0.0], 0.0),
                s(10.0, [1.0, 1.0, 0.0], 0.0),
                s(15.0, [1.0, 1.0, -1.0], 0.0),
                s(20.0, [1.0, 1.0, -1.0], 90.0),
            ],
        },
        metric_window: [5.0, 25.0],
        ..hover()
    }
}

fn paper(with_fault: bool) -> Scenario {
    Scenario {
        name: if with_fault { "paper" } else { "paper-nofault" }.into(),
        description: if with_fault {
            BUILTIN[2].1
        } else {
            BUILTIN[3].1
        }
        .into(),
        duration: 10.0,
        vehicles: 3,
        commands: formation_commands(SinusoidPath::default(), Avoidance::off(), Vec::new()),
        wind: chapter_wind(),
        faults: if with_fault {
            vec![FaultConfig {
                vehicle: 1,
                rotor: 1,
                start: 4.0,
                end: None,
                kind: FaultChoice::TorqueEfficiency,
                factor: Some(0.5),
            }]
        } else {
            Vec::new()
        },
        metric_window: [6.0, 10.0],
        ..hover()
    }
}

/// The chapter's triangle on `path` with the chapter's staggered start.
fn formation_commands(
    path: SinusoidPath,
    avoidance: Avoidance,
    events: Vec<FormationEvent>,
) -> Commands {
    Commands::Formation {
        geometry: FormationGeometry::default(),
        path: LeaderPath::Sinusoid(path),
        schedule: StartSchedule::default(),
        events,
        transition_time: 2.0,
        frame: FrameAlign::World,
        avoidance,
    }
}

/// In-flight reconfiguration: the `paper` flight (its wind, without the motor fault, so
/// the figures measure the reconfiguration), then follower 2 leads from 6 s and the spacing
/// grows to 4 m from 8 s; 15 s long, the repulsion layer on.
fn reconfigure() -> Scenario {
    let wider = FormationGeometry {
        spacing: 4.0,
        ..FormationGeometry::default()
    };
    Scenario {
        name: "reconfigure".into(),
        description: BUILTIN[5].1.into(),
        duration: 15.0,
        commands: formation_commands(
            SinusoidPath::default(),
            Avoidance::default(),
            vec![
                FormationEvent {
                    at: 6.0,
                    change: FormationChange::Leader { vehicle: 2 },
                },
                FormationEvent {
                    at: 8.0,
                    change: FormationChange::Geometry { geometry: wider },
                },
            ],
        ),
        metric_window: [12.0, 15.0],
        ..paper(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_is_valid() {
        for (name, _) in BUILTIN {
            let s = builtin(name, Some(7)).unwrap();
            s.validate("built-in")
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert_eq!(builtin("formation", Some(7)).unwrap().vehicles, 7);
        assert!(builtin("nope", None).is_none());
    }

    #[test]
    fn builtins_survive_a_toml_round_trip() {
        for (name, _) in BUILTIN {
            let s = builtin(name, None).unwrap();
            let text = toml::to_string(&s).unwrap();
            let back = Scenario::from_toml_str(&text, "round-trip").unwrap();
            assert_eq!(back, s, "{name}");
        }
    }
}
