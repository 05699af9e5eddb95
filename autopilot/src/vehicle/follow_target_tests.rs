//! The target estimator, the follow point from FLW_TGT_DST / FA / HT, the course dead zone,
//! the climb before the follow, and a stale target, each on a follow whose vehicle sits
//! exactly on its reference.

use super::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn t(s: f64) -> TimeUs {
    TimeUs::from_secs_f64(s)
}

fn cfg(distance: f64, height: f64, angle_deg: f64) -> FollowConfig {
    FollowConfig {
        distance,
        height,
        angle: angle_deg.to_radians(),
        altitude: FollowAltitude::Home,
        max_tangential: 5.0,
        responsiveness: 0.1,
    }
}

fn lim() -> FollowLimits {
    FollowLimits {
        speed_xy: 5.0,
        speed_up: 3.0,
        speed_down: 1.5,
        accel_xy: 3.0,
        accel_z: 3.0,
        jerk: 4.0,
    }
}

/// A target walking from `start` at `vel` (NED, m/s) on flat ground at home's height.
fn walker(start: Vector3<f64>, vel: Vector3<f64>) -> impl Fn(f64) -> TargetFix {
    move |s| TargetFix {
        position: start + vel * s,
        velocity: Some(vel),
    }
}

/// Flies `f` for `secs` s from `t0` in 10 ms steps with a fix every `every` s (None: no
/// fixes), the vehicle exactly on its reference; calls `each` with the time and setpoint.
fn fly(
    f: &mut FollowTarget,
    c: &FollowConfig,
    target: &dyn Fn(f64) -> TargetFix,
    t0: f64,
    secs: f64,
    every: Option<f64>,
    mut each: impl FnMut(f64, &Setpoint),
) -> Setpoint {
    let dt = 0.01;
    let mut vehicle = f.pos;
    let mut last = None;
    let mut next_fix = t0;
    for k in 1..=(secs / dt).round() as u64 {
        let s = t0 + k as f64 * dt;
        if let Some(e) = every
            && s >= next_fix
        {
            f.fix(&target(s), c, t(s));
            next_fix += e;
        }
        let sp = f.sample(t(s), vehicle, 0.0, c, &lim());
        vehicle = sp.position;
        each(s, &sp);
        last = Some(sp);
    }
    last.expect("at least one step")
}

#[test]
fn the_estimator_gains_are_px4s_for_its_default_responsiveness() {
    let (gp, hp, kp, gv, hv) = gains(0.1);
    assert!((gp - 0.9).abs() < 1e-12, "G_p {gp}");
    assert!((hp - 0.6310).abs() < 1e-3, "H_p {hp}");
    assert!((kp - 0.0770).abs() < 1e-3, "K_p {kp}");
    assert!((gv - 0.8255).abs() < 1e-3, "G_v {gv}");
    assert!((hv - 0.3384).abs() < 1e-3, "H_v {hv}");
    // PX4 clamps FLW_TGT_RS to 0.1 … 1
    assert_eq!(gains(0.0), gains(0.1));
}

#[test]
fn the_estimator_tracks_a_walking_target_from_positions_alone() {
    let mut e = TargetEstimator::default();
    assert!(e.estimate().is_none() && e.stale(t(0.0)));
    let vel = Vector3::new(1.0, 0.0, 0.0);
    for k in 0..30 {
        let s = f64::from(k);
        let fix = TargetFix {
            position: vel * s,
            velocity: None,
        };
        e.fuse(&fix, 0.1, t(s));
    }
    // between fixes the estimate moves on with the target
    e.predict(t(29.5));
    let (p, v) = e.estimate().unwrap();
    assert!((p - vel * 29.5).norm() < 0.05, "position {p}");
    assert!((v - vel).norm() < 0.05, "velocity {v}");
    assert!(!e.stale(t(29.5)));
}

#[test]
fn fixes_closer_than_half_a_second_are_fused_once() {
    let mut e = TargetEstimator::default();
    let at = |x: f64| TargetFix {
        position: Vector3::new(x, 0.0, 0.0),
        velocity: None,
    };
    e.fuse(&at(0.0), 0.1, t(0.0));
    // a jump 0.2 s later is not fused yet: the estimate stays
    e.fuse(&at(10.0), 0.1, t(0.2));
    assert_eq!(e.estimate().unwrap().0.x, 0.0);
    e.fuse(&at(10.0), 0.1, t(0.6));
    assert!(e.estimate().unwrap().0.x > 8.0);
}

#[test]
fn a_stale_target_keeps_its_last_estimate_and_stops_moving() {
    let mut e = TargetEstimator::default();
    let go = walker(Vector3::zeros(), Vector3::new(0.0, 2.0, 0.0));
    for k in 0..=10 {
        e.fuse(&go(f64::from(k)), 0.1, t(f64::from(k)));
    }
    e.predict(t(12.9));
    assert!(!e.stale(t(12.9)), "2.9 s after the last fix");
    let moving = e.estimate().unwrap();
    assert!(moving.1.y > 1.9, "still moving on: {}", moving.1);
    e.predict(t(13.0));
    assert!(e.stale(t(13.0)));
    let stopped = e.estimate().unwrap();
    assert_eq!(stopped.1, Vector3::zeros());
    e.predict(t(20.0));
    assert_eq!(
        e.estimate().unwrap().0,
        stopped.0,
        "the last position is kept"
    );
}

#[test]
fn the_follow_point_is_flw_tgt_dst_away_at_the_course_plus_flw_tgt_fa_and_flw_tgt_ht_up() {
    // 2 m/s east: its right (FLW_TGT_FA 90) is south
    let vel = Vector3::new(0.0, 2.0, 0.0);
    let go = walker(Vector3::new(10.0, 0.0, 0.0), vel);
    let c = cfg(8.0, 10.0, 90.0);
    let mut f = FollowTarget::start(Vector3::new(0.0, 0.0, -10.0), Vector3::zeros(), 0.0, t(0.0));
    let (mut worst_d, mut worst_a) = (0.0_f64, 0.0_f64);
    let sp = fly(&mut f, &c, &go, 0.0, 60.0, Some(0.2), |s, sp| {
        if s > 30.0 {
            let target = go(s).position;
            let off = sp.position.xy() - target.xy();
            worst_d = worst_d.max((off.norm() - 8.0).abs());
            let bearing = off.y.atan2(off.x);
            worst_a = worst_a.max(wrap_pi(bearing - PI).abs());
            assert!((sp.position.z + 10.0).abs() < 1e-6, "z {}", sp.position.z);
        }
    });
    assert!(worst_d < 0.1, "distance off by {worst_d} m");
    assert!(
        worst_a.to_degrees() < 1.0,
        "angle off by {} deg",
        worst_a.to_degrees()
    );
    assert!(
        (sp.velocity.xy() - vel.xy()).norm() < 0.05,
        "{}",
        sp.velocity
    );
    // facing the target: north from south of it
    assert!(sp.yaw.abs() < 0.02, "yaw {}", sp.yaw);
    let st = f.status(t(60.0));
    assert!((st.course - FRAC_PI_2).abs() < 0.01, "course {}", st.course);
    assert!(!st.stale);
}

#[test]
fn a_target_slower_than_1_m_s_keeps_the_last_course() {
    // 0.5 m/s east: the course stays north (PX4's start), so FLW_TGT_FA 180 is south
    let go = walker(Vector3::zeros(), Vector3::new(0.0, 0.5, 0.0));
    let c = cfg(8.0, 10.0, 180.0);
    let mut f = FollowTarget::start(
        Vector3::new(-8.0, 0.0, -10.0),
        Vector3::zeros(),
        0.0,
        t(0.0),
    );
    let sp = fly(&mut f, &c, &go, 0.0, 40.0, Some(0.5), |_, _| {});
    assert_eq!(f.status(t(40.0)).course, 0.0);
    let off = sp.position.xy() - go(40.0).position.xy();
    assert!((off - Vector2::new(-8.0, 0.0)).norm() < 0.1, "offset {off}");
}

#[test]
fn off_the_follow_height_the_vehicle_climbs_first_then_closes_in() {
    // at 2.5 m (a default take-off), FLW_TGT_HT 10: 7.5 m below the follow height
    let go = walker(Vector3::new(30.0, 0.0, 0.0), Vector3::zeros());
    let c = cfg(8.0, 10.0, 180.0);
    let mut f = FollowTarget::start(Vector3::new(0.0, 0.0, -2.5), Vector3::zeros(), 0.0, t(0.0));
    let mut moved_low = 0.0_f64;
    fly(&mut f, &c, &go, 0.0, 30.0, Some(1.0), |_, sp| {
        if sp.position.z > -7.0 {
            moved_low = moved_low.max(sp.position.xy().norm());
        }
    });
    assert!(moved_low < 1e-9, "moved {moved_low} m before reaching 7 m");
    // a target at rest: the vehicle ends on the side it came from, 8 m off
    let p = f.pos;
    assert!((p - Vector3::new(22.0, 0.0, -10.0)).norm() < 0.05, "{p}");
}

#[test]
fn without_a_fix_the_follow_holds_and_a_new_angle_swings_it_round_the_target() {
    let c = cfg(8.0, 10.0, 180.0);
    let mut f = FollowTarget::start(
        Vector3::new(0.0, 0.0, -10.0),
        Vector3::new(1.0, 0.0, 0.0),
        0.3,
        t(0.0),
    );
    let none = |_: f64| unreachable!("no fixes");
    let held = fly(&mut f, &c, &none, 0.0, 5.0, None, |_, _| {});
    assert!(
        held.velocity.norm() < 1e-3,
        "still moving at {}",
        held.velocity
    );
    assert_eq!(held.yaw, 0.3, "heading kept");
    // behind a target walking north at 2 m/s, then FLW_TGT_FA 0: in front of it, reached
    // round the circle at FLW_TGT_MAX_VEL, never across the target
    let vel = Vector3::new(2.0, 0.0, 0.0);
    let north = walker(Vector3::new(8.0, 0.0, 0.0), vel);
    fly(&mut f, &c, &north, 5.0, 20.0, Some(0.2), |_, _| {});
    let ahead = cfg(8.0, 10.0, 0.0);
    let (mut closest, mut fastest) = (f64::MAX, 0.0_f64);
    let sp = fly(&mut f, &ahead, &north, 25.0, 30.0, Some(0.2), |s, sp| {
        closest = closest.min((sp.position.xy() - north(s).position.xy()).norm());
        fastest = fastest.max((sp.velocity - vel).xy().norm());
    });
    assert!(closest > 7.0, "came within {closest} m of the target");
    // FLW_TGT_MAX_VEL round the target, and the reference closing its lag on top
    assert!(fastest < 5.5, "{fastest} m/s round the target");
    let off = sp.position.xy() - north(55.0).position.xy();
    assert!((off - Vector2::new(8.0, 0.0)).norm() < 0.1, "offset {off}");
    assert!(wrap_pi(f.status(t(55.0)).orbit_angle).abs() < 0.01);
}
