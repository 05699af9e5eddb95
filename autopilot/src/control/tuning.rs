//! Every tuning value of the flight controller in one serde-able struct, with its default.
//!
//! Presets: the round-2 tuning of the throw-away prototype the cascade was first made to fly in
//! ([`Tuning::recipe_round2`]), replicated, and the tunings this project's own search
//! (`sitl-plant/examples/tuning_search/`) found from it, scored on every nominal single-vehicle
//! threshold (hover, steps, gusts, the rotor fault) and a robustness subset with sensor noise at
//! once, the later ones on the formation's figures too; the default is [`Tuning::dryden_search`].
//! Units are SI and stated per field in the loops' own tuning types. No scenario carries gains
//! of its own.

use super::allocation::AllocationTuning;
use super::attitude::AttitudeTuning;
use super::attitude_reference::AttitudeReferenceTuning;
use super::integrator::IntegratorLimits;
use super::pid::PidTuning;
use super::poles::PolePattern;
use super::position_reference::PositionReferenceTuning;
use super::rotor::RotorTuning;
use super::shaping::JerkLimits;
use super::smdo::SmdoParams;
use super::translation::TranslationTuning;
use serde::{Deserialize, Serialize};

/// The whole tuning: shaping, the three SMDO loops, the shared allocation and rotor loop, the PID.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tuning {
    /// Jerk-limited position reference (both controllers track it).
    pub position_reference: PositionReferenceTuning,
    /// Jerk-limited yaw reference (rad, rad/s, rad/s², rad/s³; both controllers).
    pub yaw_reference: JerkLimits,
    /// SMDO loop 1.
    pub translation: TranslationTuning,
    /// Thrust-direction reference between loops 1 and 2.
    pub attitude_reference: AttitudeReferenceTuning,
    /// SMDO loop 2.
    pub attitude: AttitudeTuning,
    /// Allocation (shared).
    pub allocation: AllocationTuning,
    /// SMDO loop 3, the rotor-speed loop (shared: the PID baseline flies on it too).
    pub rotor: RotorTuning,
    /// The PID baseline's position, velocity, attitude and rate loops.
    pub pid: PidTuning,
}

impl Tuning {
    /// The prototype's round-2 tuning, replicated value for value; values the prototype did
    /// not have (the yaw reference, the acceleration-jump threshold) are marked.
    pub fn recipe_round2() -> Self {
        Tuning {
            position_reference: PositionReferenceTuning {
                enabled: true,
                limits: JerkLimits {
                    k: 3.09,
                    k_v: 5.01,
                    speed: 0.538,
                    accel: 0.869,
                    jerk: 15.3,
                },
                jump_position: 0.005,
                jump_velocity: 0.02,
                // not in the prototype: a smooth command changes its acceleration by
                // ≲ 0.02 m/s² per ms
                jump_acceleration: 0.1,
            },
            // not in the prototype (its yaw command was always 0): a 90° turn in about 4 s
            yaw_reference: JerkLimits {
                k: 1.5,
                k_v: 3.0,
                speed: 0.6,
                accel: 0.6,
                jerk: 3.0,
            },
            translation: TranslationTuning {
                pattern: PolePattern::TriangleLeft,
                omega_xy: 0.814,
                omega_z: 1.092,
                observer_xy: SmdoParams {
                    rho: 6.57,
                    beta: 94.4,
                    tau: 0.0085,
                },
                observer_z: SmdoParams {
                    rho: 6.57,
                    beta: 94.4,
                    tau: 0.0085,
                },
                integral: IntegratorLimits {
                    zone: 0.41,
                    clamp: 0.33,
                },
                tilt_max: 24.5_f64.to_radians(),
                up_min: 2.943, // 0.3 g
                specific_thrust_max: 20.0,
                thrust_floor: 0.981, // 0.1 g
            },
            attitude_reference: AttitudeReferenceTuning {
                k_r: 7.12,
                k_w: 13.7,
                rate_max: 3.62,
                accel_max: 8.48,
                jerk_max: 354.0,
                rate_feed_forward: true,
                disturbance_feed_forward: 0.0,
                disturbance_feed_forward_tau: 0.0,
            },
            attitude: AttitudeTuning {
                pattern: PolePattern::Butterworth3,
                omega_tilt: 2.19,
                omega_yaw: 2.14,
                observer_tilt: SmdoParams {
                    rho: 15.1,
                    beta: 22.3,
                    tau: 0.005,
                },
                observer_yaw: SmdoParams {
                    rho: 10.0,
                    beta: 40.0,
                    tau: 0.010,
                },
                alpha_max: 170.0,
                integral: IntegratorLimits {
                    zone: 0.1,
                    clamp: 0.02,
                },
            },
            allocation: AllocationTuning {
                speed_min: 150.0,
                speed_max: 1350.0,
                yaw_give: 0.0,
            },
            rotor: RotorTuning {
                pattern: PolePattern::DoubleReal,
                omega: 13.6,
                observer: SmdoParams {
                    rho: 1350.0,
                    beta: 300.0,
                    tau: 0.003,
                },
                integral_clamp: 0.5,
                slew_priority: true,
                learn_effectiveness: true,
                effectiveness_time_constant: 0.1,
                effectiveness_min: 0.2,
                effectiveness_max: 1.2,
                effectiveness_torque_min: 0.02,
                effectiveness_speed_bound: true,
                speed_feed_forward: 0.0,
                speed_feed_forward_tau: 0.0,
            },
            pid: PidTuning::px4_defaults(),
        }
    }

    /// The search's tuning (`sitl-plant/examples/tuning_search/`: seed 1, 40 rounds of 8 from
    /// [`Tuning::recipe_round2`], then seed 3, 15 rounds of 8 from that with the light
    /// anisotropic cases in the score), rounded to four significant digits. Compared with round 2
    /// it has a faster, stiffer thrust-direction reference (k_r 24.8, k_w 41.8 s⁻¹, J 786 rad/s³),
    /// a slower horizontal translation loop with a faster observer (β 133 s⁻¹, τ 4.2 ms), a slow
    /// attitude observer (β 2.3 s⁻¹) and an even slower rotor loop (ω 7.2 rad/s): the observers
    /// do most of the work. Extreme, like the prototype's.
    pub fn searched() -> Self {
        let mut t = Self::recipe_round2();
        let tr = &mut t.translation;
        tr.omega_xy = 0.5728;
        tr.omega_z = 1.351;
        tr.observer_xy = SmdoParams {
            rho: 6.067,
            beta: 133.3,
            tau: 0.004_17,
        };
        tr.observer_z = tr.observer_xy;
        tr.tilt_max = 0.3793;
        t.attitude_reference = AttitudeReferenceTuning {
            k_r: 24.84,
            k_w: 41.80,
            rate_max: 1.931,
            accel_max: 11.59,
            jerk_max: 785.9,
            rate_feed_forward: true,
            disturbance_feed_forward: 0.0,
            disturbance_feed_forward_tau: 0.0,
        };
        let a = &mut t.attitude;
        a.omega_tilt = 3.148;
        a.omega_yaw = 1.917;
        a.observer_tilt = SmdoParams {
            rho: 10.30,
            beta: 2.275,
            tau: 0.002_09,
        };
        a.alpha_max = 71.52;
        t.rotor.omega = 7.207;
        t.rotor.observer = SmdoParams {
            rho: 1594.0,
            beta: 201.9,
            tau: 0.009_52,
        };
        t.position_reference.limits = JerkLimits {
            k: 2.951,
            k_v: 5.827,
            speed: 1.017,
            accel: 1.107,
            jerk: 32.06,
        };
        t
    }
}

impl Tuning {
    /// The second search (`tuning_search` from [`Tuning::searched`], seeds 11–15), scored on
    /// the single-vehicle figures and the formation's at once: the `paper` flight with and
    /// without the fault, mass and inertia ±20 %, Dryden seeds, and with the two
    /// feed-forwards it added (Ω̇_d in the rotor loop, dv̂/dt in the thrust-direction
    /// reference). Compared with [`Tuning::searched`] the thrust-direction reference is slow
    /// (k_r 5 s⁻¹) but jerk-limited at what the rotors can slew (≈ 190 rad/s³), and follows
    /// a gust the translation observer has estimated through the dv̂/dt feed-forward instead:
    /// that is what lets the vehicles ride out take-off through the surface layer with
    /// turbulence, and a lighter airframe, without a tumble. Rounded to four digits; the ∫ε zone
    /// (not searched) narrowed by hand.
    pub fn formation_search() -> Self {
        let mut t = Self::searched();
        let tr = &mut t.translation;
        tr.omega_xy = 0.6603;
        tr.omega_z = 1.014;
        tr.observer_xy = SmdoParams {
            rho: 9.037,
            beta: 115.8,
            tau: 0.002_39,
        };
        tr.observer_z = tr.observer_xy;
        tr.tilt_max = 0.4449;
        // the observer already removes steady disturbances: an ∫ε that only integrates the last
        // 5 cm does not wind up on the way to a step and leave a slow tail after it
        tr.integral.zone = 0.05;
        t.attitude_reference = AttitudeReferenceTuning {
            k_r: 5.094,
            k_w: 16.22,
            rate_max: 2.024,
            accel_max: 8.14,
            jerk_max: 192.8,
            rate_feed_forward: true,
            disturbance_feed_forward: 0.478,
            disturbance_feed_forward_tau: 0.024_63,
        };
        let a = &mut t.attitude;
        a.omega_tilt = 5.772;
        a.omega_yaw = 1.053;
        a.observer_tilt = SmdoParams {
            rho: 84.27,
            beta: 4.002,
            tau: 0.004_16,
        };
        a.alpha_max = 18.71;
        let r = &mut t.rotor;
        r.omega = 9.889;
        r.observer = SmdoParams {
            rho: 1585.0,
            beta: 385.8,
            tau: 0.012_46,
        };
        r.effectiveness_time_constant = 0.7363;
        r.speed_feed_forward = 0.1792;
        r.speed_feed_forward_tau = 0.013_31;
        t.position_reference.limits = JerkLimits {
            k: 3.87,
            k_v: 5.778,
            speed: 3.051,
            accel: 2.257,
            jerk: 60.23,
        };
        // Up to about one rotor's hover reaction torque of yaw may give way to keep the
        // collective when a rotor is at its (learned) bound: the chapter's faulted follower,
        // its rotor 1 left 1.24× hover thrust, then rides out the down gust on the other
        // diagonal (paper: follower 1 0.104 → 0.067 m RMS, the fault's effect +0.062 →
        // +0.026 m) and flies nothing else differently (the single-vehicle figures are unchanged).
        t.allocation.yaw_give = 0.08;
        t
    }
}

impl Tuning {
    /// A third search (`tuning_search --dryden 20`, seed 22, from
    /// [`Tuning::formation_search`] with the 3 s take-off climb and the 0.08 N·m yaw give),
    /// scored on the single-vehicle figures and on the formation's with all 20 Dryden seeds of
    /// `x4 sim paper --seeds 20`, then η's forgetting time set to 1.2 s by hand (the search's
    /// 2.3 s let the faulted follower sag 0.16 m). Judged on fresh Dryden seeds too: 2 and 4
    /// of seeds 20–39 and 40–59 lose the formation, against 5 and 4 (with a tumble each) for
    /// `formation_search`, so it is more robust, not just fitted to the seeds it was scored
    /// on. A slower translation loop (ω 0.47 / 0.93) behind a position reference that brakes
    /// harder (jerk 85 m/s³, accel 2.55 m/s²) and a faster thrust-direction reference (jerk
    /// 485 rad/s³). Values as the search printed them: in light turbulence a flight is
    /// chaotic enough that rounding to four digits flips which seeds keep the formation.
    pub fn dryden_search() -> Self {
        // Only what the search moved; the rest (the yaw give, the thrust-direction
        // reference's acceleration bound and dv̂/dt share, the attitude observer's τ) is
        // formation_search's.
        let mut t = Self::formation_search();
        let tr = &mut t.translation;
        tr.omega_xy = 0.47167;
        tr.omega_z = 0.9323;
        tr.observer_xy = SmdoParams {
            rho: 8.27183,
            beta: 100.14954,
            tau: 0.00234,
        };
        tr.observer_z = tr.observer_xy;
        tr.tilt_max = 0.47286;
        let ar = &mut t.attitude_reference;
        ar.k_r = 4.70164;
        ar.k_w = 20.14756;
        ar.rate_max = 1.81639;
        ar.jerk_max = 484.77263;
        ar.disturbance_feed_forward_tau = 0.02485;
        let a = &mut t.attitude;
        a.omega_tilt = 3.41739;
        a.omega_yaw = 1.2815;
        a.observer_tilt.rho = 68.52053;
        a.observer_tilt.beta = 3.42706;
        a.alpha_max = 27.33223;
        let r = &mut t.rotor;
        r.omega = 8.76706;
        r.observer = SmdoParams {
            rho: 1159.69599,
            beta: 243.24053,
            tau: 0.02153,
        };
        r.effectiveness_time_constant = 1.2;
        r.speed_feed_forward = 0.12867;
        r.speed_feed_forward_tau = 0.00814;
        t.position_reference.limits = JerkLimits {
            k: 3.0921,
            k_v: 5.57772,
            speed: 2.57806,
            accel: 2.55481,
            jerk: 85.06036,
        };
        t
    }
}

impl Default for Tuning {
    /// [`Tuning::dryden_search`]: the one tuning every scenario flies.
    fn default() -> Self {
        Self::dryden_search()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_tuning_round_trips_through_json() {
        let t = Tuning::default();
        let s = serde_json::to_string(&t).unwrap();
        let back: Tuning = serde_json::from_str(&s).unwrap();
        assert_eq!(t, back);
        // a partial file keeps the defaults for everything it does not name
        let partial: Tuning =
            serde_json::from_str(r#"{"allocation":{"speed_min":100.0,"speed_max":1300.0}}"#)
                .unwrap();
        assert_eq!(partial.allocation.speed_min, 100.0);
        assert_eq!(partial.rotor, t.rotor);
    }
}
