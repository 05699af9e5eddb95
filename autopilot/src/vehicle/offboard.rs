//! Offboard setpoints: validation, the loss timer, and turning a partial setpoint (position,
//! velocity or acceleration, each optional) into the full command the controller tracks; an
//! attitude setpoint (SET_ATTITUDE_TARGET) is passed on as it is, below the translation loop.

use super::command::OffboardSetpoint;
use crate::control::{AttitudeCommand, ControlTarget, Orientation, Setpoint};
use crate::hal::TimeUs;
use nalgebra::Vector3;

/// The kind of the last offboard setpoint: PX4's offboard follows whichever kind arrived last.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stream {
    /// SET_POSITION_TARGET_*: the full cascade.
    Trajectory(OffboardSetpoint),
    /// SET_ATTITUDE_TARGET: attitude or body rates and thrust.
    Attitude(AttitudeCommand),
}

/// The last offboard setpoint and the state integrated from it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OffboardState {
    /// The last setpoint and when it arrived (for the loss timer, whichever its kind).
    last: Option<(Stream, TimeUs)>,
    /// The instant the last setpoint is for: its stamp, or its arrival (see [`sample_time`]).
    sampled: TimeUs,
    position: Option<Vector3<f64>>,
    velocity: Vector3<f64>,
    yaw: Option<f64>,
    /// Time since the instant the last setpoint is for, s (advanced by
    /// [`OffboardState::command`]).
    age: f64,
    /// Jerk between the last two trajectory samples and how long it may be carried for.
    jerk: JerkEstimate,
}

/// The jerk a stream of full trajectory samples implies: the change of acceleration
/// between the last two samples over the time between the instants they are for. MAVLink's
/// SET_POSITION_TARGET_LOCAL_NED has no jerk field, and an acceleration held between
/// samples is a staircase whose steps, differentiated at the control rate, are jerk
/// spikes in the attitude reference's rate feed-forward (at 100 Hz they cost a
/// formation streamed over MAVLink 0.2 m of separation). Carried for at most one sample
/// interval, so a stream that stops or steps changes the acceleration by no more than
/// its last change.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct JerkEstimate {
    /// m/s³.
    jerk: Vector3<f64>,
    /// The interval between the last two samples, s: the longest the jerk is carried.
    horizon: f64,
}

/// Longest a full position + velocity setpoint is carried forward along its own velocity
/// and acceleration, s (setpoints older than this are being lost anyway).
const MAX_CARRY: f64 = 1.0;

/// Samples closer than this (one control tick), s, are a burst: the jerk is kept.
const MIN_JERK_INTERVAL: f64 = 1e-3;
/// Samples further apart than this, s, are not a stream: no jerk is inferred.
const MAX_JERK_INTERVAL: f64 = 0.1;

/// A stamp further behind the vehicle's clock than this, s, is not taken as one: the sample
/// counts from its arrival. The link keeps stamps only from the formation leader, which
/// stamps in the vehicle's clock, so a stamp this old is a datagram that waited in a starved
/// host's queues, and carrying it along its kinematics is still right; older, the stream
/// is being lost (COM_OF_LOSS_T) and the latest sample is held from its arrival.
const MAX_STAMP_AGE: f64 = 0.5;

/// The instant a setpoint received at `now` is for: its stamp on the vehicle's clock when
/// it has a plausible one (not ahead of `now`, at most [`MAX_STAMP_AGE`] behind), so the
/// time its datagram spent in sockets and queues is carried along its own kinematics
/// instead of being lost; its arrival otherwise.
fn sample_time(sp: &OffboardSetpoint, now: TimeUs) -> TimeUs {
    match sp.sampled_at {
        Some(at) if at <= now && (now - at).as_secs_f64() <= MAX_STAMP_AGE => at,
        _ => now,
    }
}

/// The acceleration of a full trajectory sample (position, velocity and acceleration).
fn trajectory_accel(sp: &OffboardSetpoint) -> Option<Vector3<f64>> {
    sp.position.and(sp.velocity).and(sp.acceleration)
}

/// Names the first field of `sp` that is not a finite number.
pub fn invalid_field(sp: &OffboardSetpoint) -> Option<&'static str> {
    let bad = |v: &Option<Vector3<f64>>| v.is_some_and(|v| !v.iter().all(|x| x.is_finite()));
    if bad(&sp.position) {
        return Some("position");
    }
    if bad(&sp.velocity) {
        return Some("velocity");
    }
    if bad(&sp.acceleration) {
        return Some("acceleration");
    }
    if sp.yaw.is_some_and(|y| !y.is_finite()) {
        return Some("yaw");
    }
    if sp.yaw_rate.is_some_and(|y| !y.is_finite()) {
        return Some("yaw_rate");
    }
    if sp.position.is_none() && sp.velocity.is_none() && sp.acceleration.is_none() {
        return Some("type_mask (nothing to follow)");
    }
    None
}

/// Fastest body rate an offboard setpoint may ask for, rad/s (PX4's MC_ROLLRATE_MAX and
/// MC_PITCHRATE_MAX, 220°/s; the controller shapes within its own, lower, limits).
pub const MAX_BODY_RATE: f64 = 220.0 * std::f64::consts::PI / 180.0;

/// Why an attitude setpoint cannot be flown: a thrust outside PX4's normalised 0..1 or not
/// a number, a body rate not a number or beyond [`MAX_BODY_RATE`] (the quaternion is a
/// unit quaternion by its type; the link checks the one it received).
pub fn invalid_attitude(cmd: &AttitudeCommand) -> Option<String> {
    if !cmd.thrust.is_finite() {
        return Some("thrust is not a number".into());
    }
    if !(0.0..=1.0).contains(&cmd.thrust) {
        return Some(format!("thrust {} is outside 0..1", cmd.thrust));
    }
    match cmd.orientation {
        Orientation::Rates(w) if !w.iter().all(|x| x.is_finite()) => {
            Some("body rate is not a number".into())
        }
        Orientation::Rates(w) if w.amax() > MAX_BODY_RATE => Some(format!(
            "body rate {:.0} deg/s beyond {:.0} deg/s",
            w.amax().to_degrees(),
            MAX_BODY_RATE.to_degrees()
        )),
        Orientation::Attitude(q) if !q.coords.iter().all(|x| x.is_finite()) => {
            Some("attitude is not a number".into())
        }
        _ => None,
    }
}

impl OffboardState {
    /// Stores a validated attitude setpoint received at `now`: the trajectory state is
    /// dropped, so a later position or velocity setpoint starts from where the vehicle is.
    pub fn receive_attitude(&mut self, cmd: AttitudeCommand, now: TimeUs) {
        *self = OffboardState {
            last: Some((Stream::Attitude(cmd), now)),
            ..OffboardState::default()
        };
    }

    /// The last attitude setpoint, if the stream is one of attitudes.
    pub fn last_attitude(&self) -> Option<&AttitudeCommand> {
        match &self.last {
            Some((Stream::Attitude(c), _)) => Some(c),
            _ => None,
        }
    }

    /// What the controller tracks this tick of `dt` s (see [`OffboardState::command`] for a
    /// trajectory stream; an attitude stream's last setpoint is held as it is).
    pub fn target(&mut self, here: Vector3<f64>, yaw: f64, dt: f64) -> Option<ControlTarget> {
        match self.last? {
            (Stream::Attitude(c), _) => Some(ControlTarget::Attitude(c)),
            (Stream::Trajectory(_), _) => {
                self.command(here, yaw, dt).map(ControlTarget::Trajectory)
            }
        }
    }

    /// Stores a validated setpoint (world NED) received at `now`.
    pub fn receive(&mut self, sp: OffboardSetpoint, now: TimeUs) {
        if let Some(p) = sp.position {
            self.position = Some(p);
        }
        if let Some(y) = sp.yaw {
            self.yaw = Some(y);
        }
        let sampled = sample_time(&sp, now);
        self.jerk = self.jerk_to(&sp, sampled);
        self.last = Some((Stream::Trajectory(sp), now));
        self.sampled = sampled;
        self.age = (now - sampled).as_secs_f64();
    }

    /// The jerk from the last sample to `sp`, which is for instant `sampled`: zero unless
    /// both are full trajectory samples (position, velocity and acceleration); two samples
    /// within one millisecond (one control tick) keep the estimate they found.
    fn jerk_to(&self, sp: &OffboardSetpoint, sampled: TimeUs) -> JerkEstimate {
        let Some(last) = self.last() else {
            return JerkEstimate::default();
        };
        let (Some(a0), Some(a1)) = (trajectory_accel(last), trajectory_accel(sp)) else {
            return JerkEstimate::default();
        };
        let interval = (sampled - self.sampled).as_secs_f64();
        if interval < MIN_JERK_INTERVAL {
            return self.jerk;
        }
        if interval > MAX_JERK_INTERVAL {
            return JerkEstimate::default();
        }
        JerkEstimate {
            jerk: (a1 - a0) / interval,
            horizon: interval,
        }
    }

    /// Whether a setpoint arrived within `timeout` seconds of `now`.
    pub fn fresh(&self, now: TimeUs, timeout: f64) -> bool {
        self.last
            .is_some_and(|(_, t)| (now - t).as_secs_f64() <= timeout)
    }

    /// Whether setpoints had been arriving and stopped for longer than `timeout`.
    pub fn lost(&self, now: TimeUs, timeout: f64) -> bool {
        self.last
            .is_some_and(|(_, t)| (now - t).as_secs_f64() > timeout)
    }

    /// The last trajectory setpoint as received (none once attitudes are streamed).
    pub fn last(&self) -> Option<&OffboardSetpoint> {
        match &self.last {
            Some((Stream::Trajectory(s), _)) => Some(s),
            _ => None,
        }
    }

    /// Forgets everything (offboard ended).
    pub fn reset(&mut self) {
        *self = OffboardState::default();
    }

    /// The command for this tick of `dt` s: given parts are used as they are, missing
    /// position (and velocity) are integrated from the given rates starting at `here`;
    /// a missing heading keeps `yaw`. A setpoint with both position and velocity is a
    /// trajectory sample (a formation leader streams them): between samples it is carried
    /// forward along its own velocity and acceleration, so the command stays continuous at
    /// the control rate instead of stepping at the stream rate, which the controller's
    /// position reference would otherwise shape as a train of small jumps.
    pub fn command(&mut self, here: Vector3<f64>, yaw: f64, dt: f64) -> Option<Setpoint> {
        let sp = *self.last()?;
        let a0 = sp.acceleration.unwrap_or_else(Vector3::zeros);
        let carry = self.age.min(MAX_CARRY);
        self.age += dt;
        // Acceleration ramps along the jerk for one sample interval, then holds:
        // a(c) = a0 + j·min(c, h), and velocity and position are its integrals.
        let JerkEstimate { jerk: j, horizon } = self.jerk;
        let (ramp, held) = (carry.min(horizon), carry - carry.min(horizon));
        let a = a0 + j * ramp;
        let v = match sp.velocity {
            Some(v0) if sp.position.is_some() => {
                v0 + a0 * carry + j * (0.5 * ramp * ramp + ramp * held)
            }
            Some(v) => v,
            None if sp.position.is_some() => Vector3::zeros(),
            None => self.velocity + a * dt,
        };
        self.velocity = v;
        let p = match (sp.position, sp.velocity) {
            (Some(p), Some(v0)) => {
                p + v0 * carry
                    + 0.5 * a0 * carry * carry
                    + j * (ramp.powi(3) / 6.0 + 0.5 * ramp * ramp * held + 0.5 * ramp * held * held)
            }
            (Some(p), None) => p,
            (None, _) => self.position.unwrap_or(here) + v * dt,
        };
        self.position = Some(p);
        let heading = match (sp.yaw, sp.yaw_rate) {
            (Some(y), _) => y,
            (None, Some(r)) => self.yaw.unwrap_or(yaw) + r * dt,
            (None, None) => self.yaw.unwrap_or(yaw),
        };
        self.yaw = Some(heading);
        Some(Setpoint {
            position: p,
            velocity: v,
            acceleration: a,
            yaw: heading,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_setpoints_integrate_and_nan_is_named() {
        let mut o = OffboardState::default();
        let sp = OffboardSetpoint {
            velocity: Some(Vector3::new(1.0, 0.0, 0.0)),
            ..Default::default()
        };
        assert_eq!(invalid_field(&sp), None);
        o.receive(sp, TimeUs(0));
        let mut last = None;
        for _ in 0..1000 {
            last = o.command(Vector3::zeros(), 0.3, 1e-3);
        }
        let c = last.unwrap();
        assert!((c.position.x - 1.0).abs() < 1e-9 && c.yaw == 0.3);
        assert!(o.fresh(TimeUs(900_000), 1.0) && o.lost(TimeUs(1_100_000), 1.0));
        let bad = OffboardSetpoint {
            position: Some(Vector3::new(f64::NAN, 0.0, 0.0)),
            ..Default::default()
        };
        assert_eq!(invalid_field(&bad), Some("position"));
    }

    #[test]
    fn a_trajectory_sample_is_carried_along_its_velocity_until_the_next() {
        let mut o = OffboardState::default();
        o.receive(
            OffboardSetpoint {
                position: Some(Vector3::new(1.0, 0.0, -2.0)),
                velocity: Some(Vector3::new(2.0, 0.0, 0.0)),
                acceleration: Some(Vector3::new(0.0, 1.0, 0.0)),
                ..Default::default()
            },
            TimeUs(0),
        );
        let first = o.command(Vector3::zeros(), 0.0, 1e-3).unwrap();
        assert_eq!(first.position, Vector3::new(1.0, 0.0, -2.0));
        let mut c = first;
        for _ in 0..10 {
            c = o.command(Vector3::zeros(), 0.0, 1e-3).unwrap();
        }
        // 10 ms on: 2 cm along x, ½·1·0.01² along y, velocity grown by a·t
        assert!((c.position - Vector3::new(1.02, 0.5e-4, -2.0)).norm() < 1e-12);
        assert!((c.velocity - Vector3::new(2.0, 0.01, 0.0)).norm() < 1e-12);
    }

    /// A full trajectory sample of the path p(t) = j·t³/6 (constant jerk `j`) at time `t`.
    fn cubic(j: Vector3<f64>, t: f64) -> OffboardSetpoint {
        OffboardSetpoint {
            position: Some(j * t.powi(3) / 6.0),
            velocity: Some(j * t * t / 2.0),
            acceleration: Some(j * t),
            ..Default::default()
        }
    }

    #[test]
    fn samples_streamed_at_100_hz_are_carried_along_their_jerk_without_steps() {
        let j = Vector3::new(3.0, 0.0, -1.0);
        let mut o = OffboardState::default();
        let mut worst = (0.0_f64, 0.0_f64); // (tracking error, acceleration step at a sample)
        let mut before: Option<Setpoint> = None;
        for tick in 0..100_u64 {
            if tick % 10 == 0 {
                o.receive(cubic(j, tick as f64 * 1e-3), TimeUs(tick * 1000));
            }
            let c = o.command(Vector3::zeros(), 0.0, 1e-3).unwrap();
            let exact = cubic(j, tick as f64 * 1e-3);
            if tick >= 10 {
                // from the second sample on the jerk is known: the command is the path
                let e = (c.position - exact.position.unwrap()).norm()
                    + (c.velocity - exact.velocity.unwrap()).norm()
                    + (c.acceleration - exact.acceleration.unwrap()).norm();
                worst.0 = worst.0.max(e);
                if tick % 10 == 0 && tick >= 20 {
                    let step = (c.acceleration - before.unwrap().acceleration).norm();
                    worst.1 = worst.1.max(step);
                }
            }
            before = Some(c);
        }
        assert!(worst.0 < 1e-12, "command off the path by {}", worst.0);
        // one tick's worth of jerk (|j|·1 ms), not a sample interval's ten times that
        assert!(
            worst.1 < j.norm() * 1e-3 * 1.000_001,
            "acceleration step {}",
            worst.1
        );
    }

    #[test]
    fn the_jerk_is_carried_one_sample_interval_and_only_between_trajectory_samples() {
        let mut o = OffboardState::default();
        let sample = |a: f64| OffboardSetpoint {
            position: Some(Vector3::zeros()),
            velocity: Some(Vector3::zeros()),
            acceleration: Some(Vector3::new(a, 0.0, 0.0)),
            ..Default::default()
        };
        o.receive(sample(0.0), TimeUs(0));
        o.receive(sample(1.0), TimeUs(20_000)); // a step of 1 m/s² over 20 ms
        let mut a = Vec::new();
        for _ in 0..200 {
            a.push(
                o.command(Vector3::zeros(), 0.0, 1e-3)
                    .unwrap()
                    .acceleration
                    .x,
            );
        }
        // 50 m/s³ for 20 ms, then held: the stream stopped, the ramp does not run on
        assert!((a[10] - 1.5).abs() < 1e-12, "{}", a[10]);
        assert!(
            a[20..].iter().all(|&x| (x - 2.0).abs() < 1e-12),
            "{:?}",
            &a[18..24]
        );
        // a sample without an acceleration ends the ramp; so does a gap over 100 ms
        o.receive(
            OffboardSetpoint {
                acceleration: None,
                ..sample(0.0)
            },
            TimeUs(30_000),
        );
        assert_eq!(
            o.command(Vector3::zeros(), 0.0, 0.05)
                .unwrap()
                .acceleration
                .x,
            0.0
        );
        assert_eq!(
            o.command(Vector3::zeros(), 0.0, 1e-3)
                .unwrap()
                .acceleration
                .x,
            0.0
        );
        o.receive(sample(1.0), TimeUs(40_000));
        o.receive(sample(3.0), TimeUs(200_000));
        o.command(Vector3::zeros(), 0.0, 0.01);
        assert_eq!(
            o.command(Vector3::zeros(), 0.0, 1e-3)
                .unwrap()
                .acceleration
                .x,
            3.0
        );
    }

    #[test]
    fn two_samples_in_one_tick_keep_the_jerk_they_found() {
        let j = Vector3::new(0.0, 2.0, 0.0);
        let mut o = OffboardState::default();
        o.receive(cubic(j, 0.0), TimeUs(0));
        o.receive(cubic(j, 0.01), TimeUs(10_000));
        o.receive(cubic(j, 0.01), TimeUs(10_400)); // the same sample again, 0.4 ms later
        for _ in 0..5 {
            o.command(Vector3::zeros(), 0.0, 1e-3);
        }
        let c = o.command(Vector3::zeros(), 0.0, 1e-3).unwrap();
        assert!(
            (c.acceleration - j * 0.015).norm() < 1e-12,
            "{}",
            c.acceleration
        );
    }

    #[test]
    fn stamped_samples_give_the_same_commands_however_late_each_arrives() {
        // the cubic path streamed at 100 Hz, each sample delivered 0-7 ms late (a different
        // lateness each). Stamped with the instant it is for, the commands stay on the path
        // (within a micrometre: past its own interval a sample holds its acceleration);
        // unstamped, each counts from its arrival and the commands lag by a tenth of a
        // millimetre at this low speed, in proportion to speed at any other
        let j = Vector3::new(3.0, 0.0, -1.0);
        let lateness = [3_u64, 0, 7, 1, 5, 2, 6, 0, 4, 7];
        let off_path = |stamped: bool| {
            let mut o = OffboardState::default();
            let mut worst = 0.0_f64;
            let mut pending: Vec<(u64, OffboardSetpoint)> = Vec::new();
            for tick in 0..100_u64 {
                if tick % 10 == 0 {
                    let sample = OffboardSetpoint {
                        sampled_at: stamped.then_some(TimeUs(tick * 1000)),
                        ..cubic(j, tick as f64 * 1e-3)
                    };
                    pending.push((tick + lateness[(tick / 10) as usize], sample));
                }
                let due: Vec<_> = pending.iter().filter(|(at, _)| *at == tick).collect();
                for (_, sample) in due {
                    o.receive(*sample, TimeUs(tick * 1000));
                }
                pending.retain(|(at, _)| *at != tick);
                let Some(c) = o.command(Vector3::zeros(), 0.0, 1e-3) else {
                    continue;
                };
                if tick >= 20 {
                    let exact = cubic(j, tick as f64 * 1e-3);
                    worst = worst.max((c.position - exact.position.unwrap()).norm());
                }
            }
            worst
        };
        let (stamped, unstamped) = (off_path(true), off_path(false));
        assert!(
            stamped < 1e-6,
            "stamped: command off the path by {stamped} m"
        );
        assert!(unstamped > 5e-5, "unstamped: off by only {unstamped} m");
        // a stamp from another clock (beyond MAX_STAMP_AGE behind, or ahead) counts from
        // the arrival
        for stamp in [TimeUs(0), TimeUs(1_400_000)] {
            let mut o = OffboardState::default();
            let sp = OffboardSetpoint {
                sampled_at: Some(stamp),
                ..cubic(j, 0.5)
            };
            o.receive(sp, TimeUs(1_000_000));
            let c = o.command(Vector3::zeros(), 0.0, 1e-3).unwrap();
            assert_eq!(c.position, sp.position.unwrap(), "stamp {stamp:?}");
        }
    }
}
