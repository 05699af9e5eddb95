//! The formation leader's phases flown end to end without sockets: its sans-IO core drives
//! three vehicles of the SITL world through their GCS links' own translation (see
//! `leader_world`), on the world's clock, so each flight below is the same every run.
//! Engaged from the ground by a ground station, the formation takes off and the followers
//! take their slots around the leader vehicle; FORM_D changed in flight reshapes it; a
//! reassigned leader is put in Hold for its user and the old one follows; when the leader
//! dies, its followers leave OFFBOARD after COM_OF_LOSS_T and hold where they are.

mod leader_world;

use autopilot::formation::{FormationGeometry, SlotIndex};
use autopilot::vehicle::{FlightMode, LandedState};
use leader_world::{LeaderWorld, acks, leader_command, leader_param};
use mavlink::dialects::common::{self as mav, MavMessage};
use nalgebra::Vector3;

/// A ground station's engage, then long enough for take-off and the staggered start.
fn engaged() -> LeaderWorld {
    let mut w = LeaderWorld::new(3, |_| {});
    w.run(1.0, |_| {}); // the estimators settle, the leader sees every vehicle
    w.gcs_says(leader_command(mav::MavCmd::MAV_CMD_USER_1, 0.0));
    assert_eq!(
        acks(&w, mav::MavCmd::MAV_CMD_USER_1),
        [mav::MavResult::MAV_RESULT_ACCEPTED]
    );
    w.run(25.0, |_| {});
    w
}

/// The three distances of a triangle of `geometry` (leader, slot 1, slot 2), sorted.
fn triangle(geometry: &FormationGeometry) -> [f64; 3] {
    let s1 = geometry.slot_offset(SlotIndex::of_vehicle(1));
    let s2 = geometry.slot_offset(SlotIndex::of_vehicle(2));
    let mut d = [s1.norm(), s2.norm(), (s1 - s2).norm()];
    d.sort_by(f64::total_cmp);
    d
}

/// The three pairwise distances of the swarm now, sorted.
fn pairs(w: &LeaderWorld) -> [f64; 3] {
    let mut d = [w.distance(0, 1), w.distance(0, 2), w.distance(1, 2)];
    d.sort_by(f64::total_cmp);
    d
}

/// The largest error of the swarm's pairwise distances against `want` over `seconds`.
fn worst_shape_error(w: &mut LeaderWorld, seconds: f64, want: [f64; 3]) -> f64 {
    let mut worst = 0.0_f64;
    w.run(seconds, |w| {
        let got = pairs(w);
        for k in 0..3 {
            worst = worst.max((got[k] - want[k]).abs());
        }
    });
    eprintln!(
        "shape {:?} m wanted, {:?} m at the end, worst error {worst:.4} m",
        want,
        pairs(w)
    );
    worst
}

#[test]
fn engaged_from_the_ground_the_followers_take_their_slots_around_the_leader_vehicle() {
    let mut w = engaged();
    for i in 0..3 {
        let t = w.tel(i);
        assert!(
            t.armed && t.landed == LandedState::InAir,
            "vehicle {i}: {t:?}"
        );
    }
    // the leader vehicle is its user's to fly (Hold at its take-off altitude); the
    // followers are streamed
    assert_eq!(w.tel(0).mode, FlightMode::Hold);
    assert!(
        (w.tel(0).position.z + 2.5).abs() < 0.2,
        "{}",
        w.tel(0).position
    );
    assert_eq!(w.tel(1).mode, FlightMode::Offboard);
    assert_eq!(w.tel(2).mode, FlightMode::Offboard);
    let worst = worst_shape_error(&mut w, 5.0, triangle(&FormationGeometry::default()));
    assert!(worst < 0.05, "the triangle is off by up to {worst:.3} m");
    assert!(
        w.to_gcs
            .iter()
            .any(|m| matches!(m, MavMessage::STATUSTEXT(s)
            if s.text.to_str().unwrap_or("").starts_with("formation: engaged"))),
        "the ground station is told"
    );
}

#[test]
fn form_d_changed_in_flight_reshapes_the_triangle() {
    let mut w = engaged();
    w.gcs_says(leader_param("FORM_D", 5.0));
    assert!(
        w.to_gcs
            .iter()
            .any(|m| matches!(m, MavMessage::PARAM_VALUE(p)
            if p.param_id.to_str().unwrap_or("") == "FORM_D" && p.param_value == 5.0)),
        "FORM_D echoed"
    );
    w.run(15.0, |_| {});
    let geometry = FormationGeometry {
        spacing: 5.0,
        ..FormationGeometry::default()
    };
    let worst = worst_shape_error(&mut w, 5.0, triangle(&geometry));
    assert!(
        worst < 0.05,
        "the 5 m triangle is off by up to {worst:.3} m"
    );
}

#[test]
fn a_reassigned_leader_is_put_in_hold_and_the_old_leader_follows() {
    let mut w = engaged();
    w.gcs_says(leader_command(mav::MavCmd::MAV_CMD_USER_3, 2.0));
    assert_eq!(
        acks(&w, mav::MavCmd::MAV_CMD_USER_3),
        [mav::MavResult::MAV_RESULT_ACCEPTED]
    );
    w.run(20.0, |_| {});
    assert_eq!(w.tel(1).mode, FlightMode::Hold, "the new leader vehicle");
    assert_eq!(
        w.tel(0).mode,
        FlightMode::Offboard,
        "the old one, now a follower"
    );
    assert_eq!(w.tel(2).mode, FlightMode::Offboard);
    let worst = worst_shape_error(&mut w, 5.0, triangle(&FormationGeometry::default()));
    assert!(worst < 0.05, "the triangle is off by up to {worst:.3} m");
    // nobody flew into anybody on the way
    let mut closest = f64::INFINITY;
    let mut w2 = engaged();
    w2.gcs_says(leader_command(mav::MavCmd::MAV_CMD_USER_3, 2.0));
    w2.run(20.0, |w| {
        closest = closest.min(w.distance(0, 1).min(w.distance(0, 2)).min(w.distance(1, 2)));
    });
    eprintln!("closest approach {closest:.3} m");
    assert!(closest > 1.0, "two vehicles came within {closest:.2} m");
}

#[test]
fn when_the_leader_dies_its_followers_hold_where_they_are() {
    let mut w = engaged();
    let at_loss: Vec<Vector3<f64>> = (0..3).map(|i| w.tel(i).position).collect();
    w.leader_alive = false;
    // COM_OF_LOSS_T is 1 s: the followers leave OFFBOARD then, and hold
    w.run(0.9, |_| {});
    assert_eq!(
        w.tel(1).mode,
        FlightMode::Offboard,
        "not before COM_OF_LOSS_T"
    );
    w.run(0.3, |_| {});
    for i in 1..3 {
        assert_eq!(w.tel(i).mode, FlightMode::Hold, "follower {i}");
    }
    let mut drift = 0.0_f64;
    w.run(10.0, |w| {
        for (i, at) in at_loss.iter().enumerate() {
            drift = drift.max((w.tel(i).position - at).norm());
        }
    });
    eprintln!("largest drift after the leader died {drift:.3} m");
    assert!(
        drift < 0.5,
        "a vehicle drifted {drift:.2} m from where the leader left it"
    );
    for i in 0..3 {
        assert!(w.tel(i).armed && w.tel(i).landed == LandedState::InAir);
    }
}

#[test]
fn the_same_flight_is_the_same_to_the_bit() {
    let fly = || {
        let mut w = engaged();
        w.gcs_says(leader_param("FORM_D", 4.0));
        w.run(3.0, |_| {});
        (0..3).map(|i| w.tel(i).position).collect::<Vec<_>>()
    };
    assert_eq!(fly(), fly());
}
