//! The chapter's cascade: three nested sliding-mode loops, each driven by its SMDO.
//!
//! One tick: shape the references → loop 1 (γ) → thrust-direction reference → loop 2 and inverse
//! dynamics (τ_d) → allocation → loop 3 (motor torques) → close every observer with the control
//! actually realised (measured rotor speeds, the torque actually commanded).

use super::Setpoint;
use super::attitude::AttitudeLoop;
use super::attitude_reference::{AttitudeReference, rate_feed_forward};
use super::chain::{Actuation, Shaping, realised_specific_thrust};
use super::diagnostics::{ControllerDiagnostics, ObserverRotors, ObserverVector};
use super::geometry::thrust_axis;
use super::memo::{Memo, low_pass_gain};
use super::model::AirframeModel;
use super::translation::TranslationLoop;
use super::tuning::Tuning;
use crate::hal::{MotorCommand, SensorFrame};

/// Everything the SMDO cascade carries from tick to tick.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    shaping: Shaping,
    translation: TranslationLoop,
    reference: AttitudeReference,
    attitude: AttitudeLoop,
    actuation: Actuation,
    /// The translation observer's v̂ at the last tick and its low-passed rate (world, m/s³).
    disturbance: DisturbanceRate,
}

/// The rate of the translation observer's estimate v̂, low-passed: the part of γ̇ that the
/// reference's feed-forward would otherwise miss.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct DisturbanceRate {
    last: Option<nalgebra::Vector3<f64>>,
    rate: nalgebra::Vector3<f64>,
    gain: Memo,
}

impl DisturbanceRate {
    fn update(
        &mut self,
        v_hat: nalgebra::Vector3<f64>,
        tau: f64,
        dt: f64,
    ) -> nalgebra::Vector3<f64> {
        let raw = self
            .last
            .map_or_else(nalgebra::Vector3::zeros, |l| (v_hat - l) / dt);
        self.last = Some(v_hat);
        let c = self.gain.get(dt, tau, low_pass_gain);
        self.rate += (raw - self.rate) * c;
        self.rate
    }
}

/// The SMDO flight controller.
#[derive(Debug, Clone, PartialEq)]
pub struct SmdoController {
    model: AirframeModel,
    tuning: Tuning,
    dt: f64,
    state: Option<State>,
    diagnostics: ControllerDiagnostics,
}

impl SmdoController {
    /// A controller for `model` with `tuning`, called every `dt` seconds. Its loops start from the
    /// first sensor frame (observers at s = 0, references at the measured state).
    pub fn new(model: &AirframeModel, tuning: &Tuning, dt: f64) -> Self {
        SmdoController {
            model: *model,
            tuning: *tuning,
            dt,
            state: None,
            diagnostics: ControllerDiagnostics::default(),
        }
    }

    /// What the last tick did inside.
    pub fn diagnostics(&self) -> &ControllerDiagnostics {
        &self.diagnostics
    }

    /// One control tick.
    pub fn update(&mut self, frame: &SensorFrame, sp: &Setpoint) -> MotorCommand {
        let (t, m, dt) = (&self.tuning, &self.model, self.dt);
        let st = self.state.get_or_insert_with(|| State {
            shaping: Shaping::new(frame),
            translation: TranslationLoop::new(&t.translation, &frame.velocity),
            reference: AttitudeReference::at(thrust_axis(&frame.attitude)),
            attitude: AttitudeLoop::new(&t.attitude, m, &frame.gyro),
            actuation: Actuation::new(t, m, frame),
            disturbance: DisturbanceRate::default(),
        });
        let (r, yaw) = st.shaping.update(t, frame, sp, dt);

        // loop 1: translation → γ, collective thrust on the current thrust axis
        let out = st.translation.command(
            &t.translation,
            &r,
            &frame.position,
            &frame.velocity,
            m.gravity,
            dt,
        );
        let gamma = out.gamma;
        let n_cur = thrust_axis(&frame.attitude);
        let thrust = m.mass * gamma.dot(&n_cur).max(t.translation.thrust_floor);

        // thrust-direction reference, with the rate of the feed-forward part of γ
        let ar = &t.attitude_reference;
        let jerk_ff = if ar.disturbance_feed_forward > 0.0 {
            let v_hat = st.translation.observer().v_hat();
            r.jerk
                + st.disturbance
                    .update(v_hat, ar.disturbance_feed_forward_tau, dt)
                    * ar.disturbance_feed_forward
        } else {
            r.jerk
        };
        let w_ff = rate_feed_forward(&gamma, &jerk_ff);
        st.reference
            .step(&t.attitude_reference, &gamma.normalize(), &w_ff, dt);

        // loop 2 and inverse dynamics
        let att = st.attitude.command(
            &t.attitude,
            m,
            &st.reference,
            &yaw,
            &frame.attitude,
            &frame.gyro,
            &frame.rotor_speed,
            dt,
        );

        // allocation and loop 3
        let (alloc, cmd) = st
            .actuation
            .actuate(t, m, thrust, &att.torque, &frame.rotor_speed, dt);

        // close the outer observers with what the measured rotor speeds realise
        let f_real = realised_specific_thrust(m, frame);
        st.translation.advance(&f_real, m.gravity, dt);
        st.attitude.advance(m, &frame.gyro, &frame.rotor_speed, dt);

        let rotor = &st.actuation.rotor;
        self.diagnostics = ControllerDiagnostics {
            torque_command: cmd.torque,
            rotor_speed_command: alloc.speed,
            translation: ObserverVector {
                s: st.translation.observer().s(),
                v_hat: st.translation.observer().v_hat(),
            },
            attitude: ObserverVector {
                s: st.attitude.observer().s(),
                v_hat: st.attitude.observer().v_hat(),
            },
            rotor: ObserverRotors {
                s: rotor.s(),
                v_hat: rotor.v_hat(),
            },
            specific_thrust: gamma,
            thrust,
            torque_demand: att.torque,
            thrust_direction_reference: st.reference.direction,
            attitude_error: att.error,
            rotor_effectiveness: rotor.effectiveness(),
            reference: r,
            yaw_reference: yaw.pos,
            allocation_scale: [alloc.tilt_scale, alloc.yaw_scale],
            slew_limited: rotor.slew_limited(),
        };
        cmd
    }
}

#[cfg(test)]
mod disturbance_rate_tests {
    use super::DisturbanceRate;
    use nalgebra::Vector3;

    /// A v̂ that ramps at 4 m/s³ (a 2 m/s gust over 1.5 s, near its steepest) is reported at
    /// that rate once the low-pass has settled, and the first tick reports no rate at all.
    #[test]
    fn the_rate_of_a_ramp_is_its_slope() {
        let mut d = DisturbanceRate::default();
        let slope = Vector3::new(0.0, 4.0, -1.0);
        let dt = 1e-3;
        assert_eq!(d.update(Vector3::zeros(), 0.03, dt), Vector3::zeros());
        let mut rate = Vector3::zeros();
        for k in 1..=500 {
            rate = d.update(slope * (k as f64 * dt), 0.03, dt);
        }
        assert!((rate - slope).norm() < 1e-3, "rate {rate}");
    }
}
