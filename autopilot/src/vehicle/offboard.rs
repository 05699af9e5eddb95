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
    /// a missing heading keeps `yaw`.
    pub fn command(&mut self, here: Vector3<f64>, yaw: f64, dt: f64) -> Option<Setpoint> {
        let (sp, _) = self.last?;
        let a = sp.acceleration.unwrap_or_else(Vector3::zeros);
        let v = match sp.velocity {
            Some(v) => v,
            None if sp.position.is_some() => Vector3::zeros(),
            None => self.velocity + a * dt,
        };
        self.velocity = v;
        let p = match sp.position {
            Some(p) => p,
            None => self.position.unwrap_or(here) + v * dt,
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
}
