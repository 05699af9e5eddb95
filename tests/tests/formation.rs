//! Issue 4's large formation and in-flight reconfiguration, flown headless with the default
//! tuning: nobody tumbles, nobody comes within 1 m of anybody.

use sitl_plant::harness::{MemorySink, NoClock, RunOptions, Summary, builtin, run};

fn fly(name: &str, vehicles: Option<usize>) -> Summary {
    let s = builtin(name, vehicles).expect("built-in scenario");
    // Only the summary is needed; keep memory small for 100 vehicles.
    let opts = RunOptions {
        log_every: 1_000_000,
        ..RunOptions::default()
    };
    run(&s, &opts, &mut MemorySink { rows: Vec::new() }, &NoClock).expect("the scenario runs")
}

fn assert_no_tumble(s: &Summary) {
    for v in &s.per_vehicle {
        assert!(
            v.tumbled_at.is_none(),
            "{}: vehicle {} tumbled at {:?} s",
            s.scenario,
            v.vehicle,
            v.tumbled_at
        );
        assert!(
            s.crashes.is_empty(),
            "{}: crashes {:?}",
            s.scenario,
            s.crashes
        );
    }
}

#[test]
fn a_hundred_vehicles_fly_the_paper_path_without_coming_within_a_metre() {
    let s = fly("formation", Some(100));
    assert_no_tumble(&s);
    let closest = s
        .closest_approach
        .expect("neighbours at 3 m are within the 2.5 m watch range at some point");
    assert!(
        closest.distance >= 1.0,
        "vehicles {:?} came {:.3} m close at {:.2} s",
        closest.pair,
        closest.distance,
        closest.t
    );
    // every lattice edge of the 100-vehicle triangle is scored
    assert_eq!(s.separations.len(), 259);
}

#[test]
fn reconfiguration_hands_over_the_lead_and_widens_without_a_near_miss() {
    let s = fly("reconfigure", None);
    assert_no_tumble(&s);
    let closest = s
        .closest_approach
        .expect("the handover brings vehicles within 2.5 m");
    assert!(
        closest.distance >= 1.0,
        "vehicles {:?} came {:.3} m close at {:.2} s",
        closest.pair,
        closest.distance,
        closest.t
    );
    assert_eq!(s.layout_changes.len(), 2);
    // by the end, every separation is within 0.2 m of the new 4 m spacing
    let last = s.layout_changes.last().unwrap();
    assert!(
        last.settled,
        "separations not within 0.2 m of 4 m at the end: {last:?}"
    );
    for p in &s.separations {
        if p.nominal == 4.0 {
            assert!(
                p.error.rms < 0.3,
                "pair {:?}: RMS {:.3} m over the last 3 s",
                p.pair,
                p.error.rms
            );
        }
    }
}
