//! The jerk-limited position reference, in error-state form.
//!
//! The reference is the raw command plus an offset. A change of the command that the command's
//! own derivative does not explain (a step, a slot switch) is a jump: it goes into the offset,
//! so the reference stays continuous, and the offset then decays to zero through a jerk-limited
//! square-root cascade per axis. A smooth command passes through unchanged (its feed-forward
//! velocity and acceleration included), so smooth paths are tracked without lag.

use super::Setpoint;
use super::shaping::{JerkLimitedAxis, JerkLimits};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Tuning of the position reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionReferenceTuning {
    /// Off: the loops track the raw command.
    pub enabled: bool,
    /// Gains and limits of the offset's decay (m, m/s, m/s², m/s³).
    pub limits: JerkLimits,
    /// A one-tick position change beyond the command's own velocity larger than this is a jump, m.
    pub jump_position: f64,
    /// A one-tick velocity change beyond the command's own acceleration larger than this is a jump, m/s.
    pub jump_velocity: f64,
    /// A one-tick acceleration change larger than this is a jump, m/s².
    pub jump_acceleration: f64,
}

/// The position, velocity, acceleration and jerk the translation loop tracks, world NED.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionReference {
    /// Reference position, m.
    pub position: Vector3<f64>,
    /// Reference velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Reference acceleration, m/s².
    pub acceleration: Vector3<f64>,
    /// Reference jerk, m/s³ (drives the attitude reference's rate feed-forward).
    pub jerk: Vector3<f64>,
}

/// State of the shaper: the offset per axis and the last raw command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionShaper {
    offset: [JerkLimitedAxis; 3],
    last: Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)>,
}

impl Default for PositionShaper {
    fn default() -> Self {
        Self::new()
    }
}

impl PositionShaper {
    /// A shaper that has seen no command yet.
    pub fn new() -> Self {
        PositionShaper {
            offset: [JerkLimitedAxis::default(); 3],
            last: None,
        }
    }

    /// Shapes the raw command `sp` (position, velocity, acceleration) for one tick of `dt`.
    ///
    /// On the first call the offset is set so that the reference starts at the measured
    /// position and velocity (`p_meas`, `v_meas`): a vehicle never starts with a jump.
    pub fn update(
        &mut self,
        t: &PositionReferenceTuning,
        sp: &Setpoint,
        p_meas: Vector3<f64>,
        v_meas: Vector3<f64>,
        dt: f64,
    ) -> PositionReference {
        let (p, v, a) = (sp.position, sp.velocity, sp.acceleration);
        if !t.enabled {
            let jerk = self
                .last
                .map_or(Vector3::zeros(), |(_, _, a0)| (a - a0) / dt);
            self.last = Some((p, v, a));
            return PositionReference {
                position: p,
                velocity: v,
                acceleration: a,
                jerk,
            };
        }
        let mut jerk_cmd = Vector3::zeros();
        match self.last {
            None => {
                for i in 0..3 {
                    self.offset[i] = JerkLimitedAxis {
                        pos: p_meas[i] - p[i],
                        vel: v_meas[i] - v[i],
                        acc: -a[i],
                        jerk: 0.0,
                    };
                }
            }
            Some((p0, v0, a0)) => {
                for i in 0..3 {
                    let dp = p[i] - (p0[i] + 0.5 * (v0[i] + v[i]) * dt);
                    if dp.abs() > t.jump_position {
                        self.offset[i].pos -= dp;
                    }
                    let dv = v[i] - (v0[i] + 0.5 * (a0[i] + a[i]) * dt);
                    if dv.abs() > t.jump_velocity {
                        self.offset[i].vel -= dv;
                    }
                    let da = a[i] - a0[i];
                    if da.abs() > t.jump_acceleration {
                        self.offset[i].acc -= da;
                    } else {
                        jerk_cmd[i] = da / dt;
                    }
                }
            }
        }
        self.last = Some((p, v, a));
        let mut r = PositionReference::default();
        for i in 0..3 {
            let o = &mut self.offset[i];
            o.step(&t.limits, -o.pos, 0.0, dt);
            r.position[i] = p[i] + o.pos;
            r.velocity[i] = v[i] + o.vel;
            r.acceleration[i] = a[i] + o.acc;
            r.jerk[i] = jerk_cmd[i] + o.jerk;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prototype's position reference, the reference these tests were written against.
    fn tuning() -> PositionReferenceTuning {
        crate::control::Tuning::prototype().position_reference
    }

    #[test]
    fn a_step_is_shaped_and_a_smooth_command_passes_through() {
        let t = tuning();
        let dt = 1e-3;
        let mut sh = PositionShaper::new();
        let z = Vector3::zeros();
        // step of 1 m in x at t = 0.1 s
        let mut last = PositionReference::default();
        for k in 0..6000 {
            let p = if k >= 100 { Vector3::x() } else { z };
            let sp = Setpoint {
                position: p,
                ..Default::default()
            };
            let r = sh.update(&t, &sp, z, z, dt);
            assert!(
                (r.position - last.position).norm() < 0.6 * dt + 1e-12,
                "jump at {k}"
            );
            last = r;
        }
        assert!((last.position.x - 1.0).abs() < 1e-4);
        // smooth sinusoid: reference equals command
        let mut sh = PositionShaper::new();
        for k in 0..3000 {
            let tt = k as f64 * dt;
            let p = Vector3::new(tt.sin(), 0.0, 0.0);
            let v = Vector3::new(tt.cos(), 0.0, 0.0);
            let a = Vector3::new(-tt.sin(), 0.0, 0.0);
            let sp = Setpoint {
                position: p,
                velocity: v,
                acceleration: a,
                yaw: 0.0,
            };
            let r = sh.update(&t, &sp, z, Vector3::x(), dt);
            assert!((r.position - p).norm() < 1e-12 && (r.velocity - v).norm() < 1e-12);
        }
    }
}
