//! Behaviour of whole formation flights: start, fixed point, changes in flight.

use super::*;
use nalgebra::Vector3;

fn plan(n: usize) -> FormationPlan {
    let g = FormationGeometry::default();
    FormationPlan::simple(
        g,
        LeaderPath::Sinusoid(SinusoidPath::default()),
        StartSchedule::default(),
        FormationPlan::ground_starts(&g, Vector3::zeros(), n),
    )
}

/// Everyone exactly where their commands say, stepping at 100 Hz; returns the commands.
/// (Commands are recomputed within a step, which a real flight never does; events fire on
/// the first pass.)
fn fly_ideally(f: &mut Formation, n: usize, t_end: f64) -> Vec<Vec<Reference>> {
    let mut fixes: Vec<VehicleFix> = f
        .plan()
        .holds
        .iter()
        .map(|&h| VehicleFix {
            position: h,
            velocity: Vector3::zeros(),
        })
        .collect();
    let mut out = Vec::new();
    let mut history = Vec::new();
    let steps = (t_end * 100.0) as usize;
    for k in 0..=steps {
        // Three passes reach the fixed point of the leader → follower 1 → follower 2 chain.
        for _ in 0..3 {
            f.commands(k as f64 * 0.01, &fixes, &mut out);
            assert_eq!(out.len(), n);
            for (fx, c) in fixes.iter_mut().zip(&out) {
                *fx = VehicleFix {
                    position: c.position,
                    velocity: c.velocity,
                };
            }
        }
        history.push(out.clone());
    }
    history
}

#[test]
fn vehicles_in_their_slots_are_commanded_where_they_are() {
    let p = plan(10);
    let t = 9.0;
    let leader = p.path.sample(t);
    let fixes: Vec<_> = (0..10)
        .map(|i| VehicleFix {
            position: leader.position + p.geometry.slot_offset(SlotIndex::of_vehicle(i)),
            velocity: leader.velocity,
        })
        .collect();
    let mut out = Vec::new();
    Formation::new(p).commands(t, &fixes, &mut out);
    for (f, c) in fixes.iter().zip(&out) {
        assert!((f.position - c.position).norm() < 1e-9);
    }
}

#[test]
fn commands_are_invariant_to_a_common_translation() {
    let p = plan(6);
    let shift = Vector3::new(3.0, -7.0, -1.0);
    let fixes: Vec<_> = (0..6)
        .map(|i| VehicleFix {
            position: Vector3::new(i as f64, -(i as f64) * 0.5, -2.0),
            velocity: Vector3::zeros(),
        })
        .collect();
    let moved: Vec<_> = fixes
        .iter()
        .map(|f| VehicleFix {
            position: f.position + shift,
            ..*f
        })
        .collect();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    Formation::new(p.clone()).commands(8.0, &fixes, &mut a);
    Formation::new(p).commands(8.0, &moved, &mut b);
    // followers move with everyone; the leader's path does not. Placement (vehicle 1) is
    // exactly translation-invariant; an Anti-Collision follower discounts the first
    // ANTI_COLLISION_DEADBAND of a neighbour's departure from its command (here the leader's,
    // 7.7 m off its path), so it moves with everyone to within that.
    assert!((b[1].position - a[1].position - shift).norm() < 1e-9);
    for i in 2..6 {
        let miss = (b[i].position - a[i].position - shift).norm();
        assert!(
            miss <= layout::ANTI_COLLISION_DEADBAND + 1e-9,
            "vehicle {i}: {miss} m"
        );
    }
}

#[test]
fn followers_wait_then_join_smoothly_and_never_below_ground() {
    let mut f = Formation::new(plan(3));
    let h = fly_ideally(&mut f, 3, 10.0);
    let holds = f.plan().holds.clone();
    assert_eq!(h[50][1].position, holds[1]); // t = 0.5 s
    assert_eq!(h[150][2].position, holds[2]); // t = 1.5 s
    assert_ne!(h[150][1].position, holds[1]);
    for (k, step) in h.iter().enumerate() {
        assert!(
            step.iter().all(|r| r.position.z <= 1e-12),
            "below ground at t = {}",
            k as f64 * 0.01
        );
    }
    // at the end the triangle has exactly the chapter's separations
    let last = h.last().unwrap();
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let d = (last[a].position - last[b].position).norm();
        assert!((d - 3.0).abs() < 1e-6, "pair {a}-{b}: {d} {:?}", last);
    }
}

fn max_step(h: &[Vec<Reference>]) -> f64 {
    h.windows(2)
        .flat_map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (a.position - b.position).norm())
        })
        .fold(0.0, f64::max)
}

/// `reconfigure`'s changes: follower 2 leads from 6 s, the spacing grows to 4 m at 8 s.
fn reconfigure_events() -> Vec<FormationEvent> {
    vec![
        FormationEvent {
            at: 6.0,
            change: FormationChange::Leader { vehicle: 2 },
        },
        FormationEvent {
            at: 8.0,
            change: FormationChange::Geometry {
                geometry: FormationGeometry {
                    spacing: 4.0,
                    ..FormationGeometry::default()
                },
            },
        },
    ]
}

#[test]
fn a_new_leader_and_a_new_spacing_are_flown_smoothly() {
    let mut p = plan(3);
    p.events = reconfigure_events();
    let mut f = Formation::new(p);
    let h = fly_ideally(&mut f, 3, 15.0);
    // no command jumps more than a 10 m/s vehicle moves in one 10 ms step
    assert!(
        max_step(&h) < 0.1,
        "largest command step {} m",
        max_step(&h)
    );
    assert_eq!(f.layout().members[0], 2);
    let last = h.last().unwrap();
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        assert!(
            ((last[a].position - last[b].position).norm() - 4.0).abs() < 1e-6,
            "pair {a}-{b}"
        );
    }
    // the new leader flies on along the path from the slot it led from (re-anchored there)
    let path = f.plan().path.sample(15.0);
    let anchor = FormationGeometry::default().left_step();
    // (within the 2 cm the leader moves in one 10 ms step: the event fires on the first
    // pass of its step, with the fixes of the step before)
    assert!((last[2].position - path.position - anchor).norm() < 0.03);
}

#[test]
fn a_handover_turns_the_triangle_whole_and_a_change_on_the_way_takes_over_smoothly() {
    // reconfigure's timeline: the handover's turn (longer than 2 s) is still under way when
    // the spacing changes at 8 s.
    let mut p = plan(3);
    p.transition_time = 2.0;
    p.events = reconfigure_events();
    let mut f = Formation::new(p);
    let h = fly_ideally(&mut f, 3, 15.0);
    let separations = |k: usize| {
        [(0, 1), (0, 2), (1, 2)].map(|(a, b)| (h[k][a].position - h[k][b].position).norm())
    };
    // Through the handover every separation stays d: the old leader and follower 1 swing
    // round the new leader instead of cutting across the triangle (a straight-line blend
    // shrank it to 1.4 m). Within the 2 cm a vehicle moves in one 10 ms step: the event
    // fires on the first of a step's three passes, with the fixes of the step before.
    let mut worst: f64 = 0.0;
    for k in 600..800 {
        for d in separations(k) {
            worst = worst.max((d - 3.0).abs());
        }
    }
    assert!(
        worst < 0.025,
        "a separation off 3 m by {worst} m in the handover"
    );
    // The spacing change takes over without a jump in any command's velocity, and the
    // separations go from 3 m to 4 m without leaving that range.
    let max_dv = h
        .windows(2)
        .flat_map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (a.velocity - b.velocity).norm())
        })
        .fold(0.0, f64::max);
    assert!(max_dv < 0.1, "velocity step {max_dv} m/s in 10 ms");
    for k in 800..h.len() {
        for d in separations(k) {
            assert!(
                (3.0 - 0.025..=4.0 + 1e-3).contains(&d),
                "t = {} s: {d} m",
                k as f64 / 100.0
            );
        }
    }
    for d in separations(h.len() - 1) {
        assert!((d - 4.0).abs() < 1e-6, "{d}");
    }
}

#[test]
fn reassignment_takes_the_least_travel_that_keeps_clear_of_the_new_leader() {
    // Vehicle 2 (left follower) becomes leader. The least total travel alone would send the
    // old leader (ahead) to the left-rear slot straight through vehicle 2; the clear choice
    // sends it straight back to the right-rear slot and follower 1 to the left-rear one.
    let mut p = plan(3);
    p.events = vec![FormationEvent {
        at: 6.0,
        change: FormationChange::Leader { vehicle: 2 },
    }];
    let mut f = Formation::new(p);
    fly_ideally(&mut f, 3, 6.5);
    assert_eq!(f.layout().members, vec![2, 0, 1]);
    let g = FormationGeometry::default();
    let lead = g.left_step();
    let (old_leader, old_f1) = (Vector3::zeros(), g.right_step());
    let (right, left) = (lead + g.right_step(), lead + g.left_step());
    let clear = |a: Vector3<f64>, b: Vector3<f64>| {
        let ab = b - a;
        let u = ((lead - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        (a + ab * u - lead).norm()
    };
    assert!(clear(old_leader, right) >= 1.2 && clear(old_f1, left) >= 1.2);
    assert!(
        clear(old_leader, left) < 1e-9,
        "the rejected move really goes through the leader"
    );
}

#[test]
fn a_vehicle_that_leaves_holds_and_one_that_joins_takes_a_slot() {
    let mut p = plan(4);
    p.events = vec![
        FormationEvent {
            at: 7.0,
            change: FormationChange::Leave { vehicle: 3 },
        },
        FormationEvent {
            at: 10.5,
            change: FormationChange::Join { vehicle: 3 },
        },
    ];
    let mut f = Formation::new(p);
    let h = fly_ideally(&mut f, 4, 25.0);
    let at = |t: f64| &h[(t * 100.0) as usize];
    // it parks where it was when it left (its command of the step before)
    let parked = h[699][3].position;
    let gap = (at(10.2)[3].position - parked).norm();
    assert!(gap < 1e-9, "{gap}");
    assert_eq!(f.layout().members.len(), 4);
    // the catch-up is stretched so no command moves faster than 10 m/s ...
    assert!(
        max_step(&h) < 0.1,
        "largest command step {} m",
        max_step(&h)
    );
    // ... and at the end everyone is back in the triangle
    let last = h.last().unwrap();
    let slot =
        (last[3].position - last[0].position - 2.0 * FormationGeometry::default().right_step())
            .norm();
    assert!(slot < 1e-6, "vehicle 3 is {slot} m from its slot");
}

#[test]
fn roles_follow_the_triangle() {
    assert_eq!(Role::of_slot(0), Role::Tracking);
    assert_eq!(Role::of_slot(1), Role::Placement);
    assert_eq!(Role::of_slot(2), Role::AntiCollision);
    assert_eq!(Role::of_slot(3), Role::Placement);
    assert_eq!(Role::of_slot(5), Role::AntiCollision);
}

#[test]
fn path_tangent_slots_turn_with_the_track() {
    let mut p = plan(3);
    p.frame = FrameAlign::PathTangent;
    let t = 7.0;
    let leader = p.path.sample(t);
    let heading = leader.velocity.y.atan2(leader.velocity.x);
    let fixes = vec![
        VehicleFix {
            position: leader.position,
            velocity: leader.velocity
        };
        3
    ];
    let mut out = Vec::new();
    Formation::new(p).commands(t, &fixes, &mut out);
    let back = out[1].position - leader.position;
    // follower 1's slot is behind the leader along its heading
    let along = back.x * heading.cos() + back.y * heading.sin();
    assert!((along + FormationGeometry::default().along_track()).abs() < 1e-9);
}

/// Anti-Collision ignores a neighbour's small tracking error (so errors do not add up down a
/// deep triangle) and still makes room for one that is really off its slot.
#[test]
fn anti_collision_follows_a_neighbour_only_beyond_the_deadband() {
    let p = plan(3);
    let t = 8.0;
    let pass = |fixes: &[VehicleFix]| {
        let mut out = Vec::new();
        Formation::new(p.clone()).commands(t, fixes, &mut out);
        out.iter()
            .map(|r| VehicleFix {
                position: r.position,
                velocity: r.velocity,
            })
            .collect::<Vec<_>>()
    };
    // everyone where the formation wants them: the leader on its path, the slots around it
    let zero = VehicleFix {
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
    };
    let on_slot = pass(&pass(&[zero; 3]));
    let follower_2_moves = |f1_off: Vector3<f64>| {
        let mut fixes = on_slot.clone();
        fixes[1].position += f1_off;
        (pass(&fixes)[2].position - pass(&on_slot)[2].position).norm()
    };
    // follower 1 is 0.2 m off its slot: follower 2 stays put
    assert!(follower_2_moves(Vector3::new(0.0, 0.2, 0.0)) < 1e-9);
    // 1 m off, towards follower 2: follower 2 makes room
    assert!(follower_2_moves(Vector3::new(0.0, 1.0, 0.0)) > 0.3);
}
