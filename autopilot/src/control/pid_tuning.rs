//! Tuning of the PX4-style PID baseline, with its two presets.

use serde::{Deserialize, Serialize};

/// How the rate loop's output becomes a body torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RateOutput {
    /// PX4's normalised torque: ±1 is the full differential authority of the mixer (each rotor
    /// ± half its thrust range), so PX4's default gains keep their meaning on this airframe.
    MixerAuthority,
    /// Gains in rad/s² per rad/s: τ = I·u (for gains placed by pole placement).
    AngularAcceleration,
}

/// Gains and limits of the PX4 cascade: P position, PID velocity, quaternion attitude P, PID rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidTuning {
    /// Position P, horizontal (MPC_XY_P), s⁻¹.
    pub position_p_xy: f64,
    /// Position P, vertical (MPC_Z_P), s⁻¹.
    pub position_p_z: f64,
    /// Velocity P, I, D horizontal (MPC_XY_VEL_*): m/s² per m/s, per m, per m/s².
    pub velocity_pid_xy: [f64; 3],
    /// Velocity P, I, D vertical (MPC_Z_VEL_*).
    pub velocity_pid_z: [f64; 3],
    /// Time constant of the velocity-derivative low-pass, s.
    pub velocity_derivative_tau: f64,
    /// Largest tilt of the thrust vector (MPC_TILTMAX_AIR), rad.
    pub tilt_max: f64,
    /// Smallest collective specific thrust, m/s² (MPC_THR_MIN equivalent).
    pub thrust_min: f64,
    /// Attitude P (MC_ROLL_P, MC_PITCH_P, MC_YAW_P), rad/s per rad.
    pub attitude_p: [f64; 3],
    /// Weight of yaw in the reduced attitude error (MC_YAW_WEIGHT).
    pub yaw_weight: f64,
    /// Body-rate limits (MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX), rad/s.
    pub rate_max: [f64; 3],
    /// Rate P per axis (MC_*RATE_P), output units per rad/s.
    pub rate_p: [f64; 3],
    /// Rate I per axis (MC_*RATE_I), output units per rad.
    pub rate_i: [f64; 3],
    /// Rate D per axis (MC_*RATE_D), output units per rad/s².
    pub rate_d: [f64; 3],
    /// Rate integrator limit per axis (MC_*R_INT_LIM), output units.
    pub rate_i_limit: [f64; 3],
    /// Time constant of the rate-derivative low-pass, s (PX4 filters the D term at ~30 Hz).
    pub rate_derivative_tau: f64,
    /// Meaning of the rate loop's output.
    pub rate_output: RateOutput,
}

impl PidTuning {
    /// PX4's default gains (v1.14 parameter defaults), physically scaled through the mixer's
    /// authority on this airframe ([`RateOutput::MixerAuthority`]).
    pub fn px4_defaults() -> Self {
        PidTuning {
            position_p_xy: 0.95,
            position_p_z: 1.0,
            velocity_pid_xy: [1.8, 0.4, 0.2],
            velocity_pid_z: [4.0, 2.0, 0.0],
            velocity_derivative_tau: 0.02,
            tilt_max: 45_f64.to_radians(),
            thrust_min: 0.12 * 9.81,
            attitude_p: [6.5, 6.5, 2.8],
            yaw_weight: 0.4,
            rate_max: [
                220_f64.to_radians(),
                220_f64.to_radians(),
                200_f64.to_radians(),
            ],
            rate_p: [0.15, 0.15, 0.2],
            rate_i: [0.2, 0.2, 0.1],
            rate_d: [0.003, 0.003, 0.0],
            rate_i_limit: [0.3, 0.3, 0.3],
            rate_derivative_tau: 1.0 / (2.0 * std::f64::consts::PI * 30.0),
            rate_output: RateOutput::MixerAuthority,
        }
    }

    /// Gains placed on the SMDO loops' nominal dominant poles: translation at the triangle's
    /// complex pair −ω_t(1 ± j/2), attitude and yaw at the Butterworth pair −ω(1/2 ± j√3/2).
    ///
    /// A P→PID cascade cannot place three arbitrary poles (its cubic needs c₁² ≥ 4c₂c₀, which none
    /// of the SMDO patterns satisfy), so only the dominant pair is matched: for the pair
    /// s² + 2ζω s + ω², the inner P is 2ζω and the outer P is ω/(2ζ); the inner I is a tenth of
    /// the outer loop's ω², which keeps the third pole slow and the pair in place.
    pub fn bandwidth_matched(
        omega_t_xy: f64,
        omega_t_z: f64,
        omega_tilt: f64,
        omega_yaw: f64,
    ) -> Self {
        // triangle-left pair: s² + 2ω s + 1.25 ω² → natural frequency 1.118 ω, 2ζω_n = 2ω
        let pair = |w: f64| (2.0 * w, 1.25 * w * w / (2.0 * w));
        let (vp_xy, pp_xy) = pair(omega_t_xy);
        let (vp_z, pp_z) = pair(omega_t_z);
        // Butterworth pair: s² + ω s + ω²
        let att = |w: f64| (w, w);
        let (rp_t, ap_t) = att(omega_tilt);
        let (rp_y, ap_y) = att(omega_yaw);
        PidTuning {
            position_p_xy: pp_xy,
            position_p_z: pp_z,
            velocity_pid_xy: [vp_xy, 0.1 * pp_xy * vp_xy, 0.0],
            velocity_pid_z: [vp_z, 0.1 * pp_z * vp_z, 0.0],
            attitude_p: [ap_t, ap_t, ap_y],
            rate_p: [rp_t, rp_t, rp_y],
            rate_i: [0.1 * rp_t * ap_t, 0.1 * rp_t * ap_t, 0.1 * rp_y * ap_y],
            rate_d: [0.0; 3],
            rate_i_limit: [20.0, 20.0, 5.0],
            rate_output: RateOutput::AngularAcceleration,
            ..Self::px4_defaults()
        }
    }
}

impl Default for PidTuning {
    fn default() -> Self {
        Self::px4_defaults()
    }
}
