//! The large formation and in-flight reconfiguration, flown headless with the default
//! tuning: nobody tumbles, nobody comes within 1 m of anybody, the separations settle.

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

/// No pair ever closer than 1 m (the closest approach is only recorded inside the 2.5 m
/// watch range: none recorded is farther still).
fn assert_no_near_miss(s: &Summary) {
    if let Some(closest) = s.closest_approach {
        assert!(
            closest.distance >= 1.0,
            "{}: vehicles {:?} came {:.3} m close at {:.2} s",
            s.scenario,
            closest.pair,
            closest.distance,
            closest.t
        );
    }
}

#[test]
fn a_hundred_vehicles_fly_the_paper_path_without_coming_within_a_metre() {
    let s = fly("formation", Some(100));
    assert_no_tumble(&s);
    assert_no_near_miss(&s);
    // every lattice edge of the 100-vehicle triangle is scored, over the last 2 s
    assert_eq!(s.separations.len(), 259);
    assert_eq!(s.metric_window[1] - s.metric_window[0], 2.0);
    for p in &s.separations {
        assert!(
            p.error.max <= 0.2,
            "pair {:?}: {:.3} m off {} m in the last 2 s",
            p.pair,
            p.error.max,
            p.nominal
        );
    }
}

#[test]
fn reconfiguration_hands_over_the_lead_and_widens_without_a_near_miss() {
    let s = fly("reconfigure", None);
    assert_no_tumble(&s);
    assert_no_near_miss(&s);
    // the triangle turns whole through the handover: nobody comes inside the 2.5 m watch
    // range (a straight-line blend brought two vehicles to 1.44 m)
    assert!(
        s.closest_approach.is_none(),
        "closest approach {:?}",
        s.closest_approach
    );
    assert_eq!(s.layout_changes.len(), 2);
    // each change settles within 0.2 m of its spacing within 3 s; the 6 s handover must do
    // so before the 8 s change cuts its period short
    for (change, spacing) in s.layout_changes.iter().zip([3.0, 4.0]) {
        assert!(
            change.settled && change.separations_settle_s <= 3.0,
            "the change at {} s to {spacing} m took {:.2} s to settle (settled: {})",
            change.at,
            change.separations_settle_s,
            change.settled
        );
    }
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
