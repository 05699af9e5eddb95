//! Offboard setpoints: validation, the loss timer, and turning a partial setpoint (position,
//! velocity or acceleration, each optional) into the full command the controller tracks.

use super::command::OffboardSetpoint;
use crate::control::Setpoint;
use crate::hal::TimeUs;
use nalgebra::Vector3;

/// The last offboard setpoint and the state integrated from it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OffboardState {
    last: Option<(OffboardSetpoint, TimeUs)>,
    position: Option<Vector3<f64>>,
    velocity: Vector3<f64>,
    yaw: Option<f64>,
    /// Time since the last setpoint arrived, s (advanced by [`OffboardState::command`]).
    age: f64,
}

/// Longest a full position + velocity setpoint is carried forward along its own velocity
/// and acceleration, s (setpoints older than this are being lost anyway).
const MAX_CARRY: f64 = 1.0;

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

impl OffboardState {
    /// Stores a validated setpoint (world NED) received at `now`.
    pub fn receive(&mut self, sp: OffboardSetpoint, now: TimeUs) {
        if let Some(p) = sp.position {
            self.position = Some(p);
        }
        if let Some(y) = sp.yaw {
            self.yaw = Some(y);
        }
        self.last = Some((sp, now));
        self.age = 0.0;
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

    /// The last setpoint as received.
    pub fn last(&self) -> Option<&OffboardSetpoint> {
        self.last.as_ref().map(|(s, _)| s)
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
        let (sp, _) = self.last?;
        let a = sp.acceleration.unwrap_or_else(Vector3::zeros);
        let carry = self.age.min(MAX_CARRY);
        self.age += dt;
        let v = match sp.velocity {
            Some(v) if sp.position.is_some() => v + a * carry,
            Some(v) => v,
            None if sp.position.is_some() => Vector3::zeros(),
            None => self.velocity + a * dt,
        };
        self.velocity = v;
        let p = match (sp.position, sp.velocity) {
            (Some(p), Some(v0)) => p + v0 * carry + 0.5 * a * carry * carry,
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
}
