//! Changes commanded in flight (a ground station through the formation leader): members
//! chosen at the start, events scheduled while flying, a parked vehicle moved.

use super::*;
use nalgebra::Vector3;

fn hover_plan(n: usize) -> FormationPlan {
    let g = FormationGeometry::default();
    let mut p = FormationPlan::simple(
        g,
        LeaderPath::Hover {
            origin: [0.0, 0.0, -2.0],
            altitude: 0.0,
            climb_time: 1.0,
        },
        StartSchedule::default(),
        FormationPlan::ground_starts(&g, Vector3::new(0.0, 0.0, -2.0), n),
    );
    p.transition_time = 2.0;
    p
}

/// Flies every vehicle exactly on its command at 100 Hz from `t0` to `t1`.
fn fly(f: &mut Formation, fixes: &mut [VehicleFix], t0: f64, t1: f64) -> Vec<Reference> {
    let mut out = Vec::new();
    let steps = ((t1 - t0) * 100.0).round() as usize;
    for k in 0..=steps {
        for _ in 0..3 {
            f.commands(t0 + k as f64 * 0.01, fixes, &mut out);
            for (fx, c) in fixes.iter_mut().zip(&out) {
                fx.position = c.position;
                fx.velocity = c.velocity;
            }
        }
    }
    out
}

fn at_holds(p: &FormationPlan) -> Vec<VehicleFix> {
    p.holds
        .iter()
        .map(|&h| VehicleFix {
            position: h,
            velocity: Vector3::zeros(),
        })
        .collect()
}

#[test]
fn a_vehicle_left_out_waits_at_its_hold_and_the_first_member_leads() {
    let p = hover_plan(3);
    let mut fixes = at_holds(&p);
    let holds = p.holds.clone();
    let mut f = Formation::with_members(p, &[1, 0]);
    assert_eq!(f.layout().members, vec![1, 0]);
    let out = fly(&mut f, &mut fixes, 0.0, 10.0);
    // vehicle 1 leads (tracks the hover point), vehicle 0 takes the first follower's slot
    assert!((out[1].position - Vector3::new(0.0, 0.0, -2.0)).norm() < 1e-9);
    let slot = FormationGeometry::default().slot_offset(SlotIndex::of_vehicle(1));
    assert!((out[0].position - (out[1].position + slot)).norm() < 1e-6);
    assert_eq!(out[2].position, holds[2]);
    assert_eq!(out[2].velocity, Vector3::zeros());
    // nonsense members are dropped
    assert_eq!(
        Formation::with_members(hover_plan(2), &[7, 1, 1])
            .layout()
            .members,
        vec![1]
    );
}

#[test]
fn a_spacing_scheduled_in_flight_is_flown_after_its_transition() {
    let p = hover_plan(3);
    let mut fixes = at_holds(&p);
    let mut f = Formation::new(p);
    fly(&mut f, &mut fixes, 0.0, 8.0);
    let wider = FormationGeometry {
        spacing: 4.0,
        ..FormationGeometry::default()
    };
    f.schedule(FormationEvent {
        at: 8.0,
        change: FormationChange::Geometry { geometry: wider },
    });
    let mid = fly(&mut f, &mut fixes, 8.0, 8.5);
    let d_mid = (mid[0].position - mid[1].position).norm();
    assert!(d_mid > 3.0 + 1e-3 && d_mid < 4.0 - 1e-3, "{d_mid}");
    let out = fly(&mut f, &mut fixes, 8.5, 14.0);
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let d = (out[a].position - out[b].position).norm();
        assert!((d - 4.0).abs() < 1e-6, "{a}-{b}: {d} m");
    }
    assert_eq!(f.layout_count(), 2);
}

#[test]
fn a_parked_vehicle_joins_from_where_it_was_moved() {
    let p = hover_plan(3);
    let mut fixes = at_holds(&p);
    let mut f = Formation::with_members(p, &[0, 1]);
    fly(&mut f, &mut fixes, 0.0, 8.0);
    let hover = Vector3::new(-3.0, 3.0, -2.5);
    assert!(f.park(2, hover));
    assert!(!f.park(0, hover), "a member cannot be parked");
    fixes[2].position = hover;
    let out = fly(&mut f, &mut fixes, 8.0, 8.0);
    assert_eq!(out[2].position, hover);
    f.schedule(FormationEvent {
        at: 8.01,
        change: FormationChange::Join { vehicle: 2 },
    });
    let start = fly(&mut f, &mut fixes, 8.01, 8.01);
    assert!(
        (start[2].position - hover).norm() < 1e-9,
        "{}",
        start[2].position
    );
    let out = fly(&mut f, &mut fixes, 8.01, 16.0);
    assert_eq!(f.layout().members.len(), 3);
    let d = (out[2].position - out[0].position).norm();
    assert!((d - 3.0).abs() < 1e-6, "{d}");
}
