//! Every tuning value of the flight controller in one serde-able struct, with its default.
//!
//! [`Tuning::default()`] is the one tuning every scenario flies, every value written out in one
//! place. [`Tuning::prototype()`] is the hand tuning the cascade first flew the chapter's
//! `paper` flight with; it stays because the rotor loop's and the position reference's unit
//! tests were written against it, and `sitl-plant/examples/tuning_search/` can start from it.
//! Units are SI and stated per field in the loops' own tuning types. No scenario carries gains
//! of its own: a `[controller.<loop>]` table in a scenario file replaces one loop's whole tuning.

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

impl Default for Tuning {
    /// The tuning every scenario flies.
    ///
    /// Found by `sitl-plant/examples/tuning_search/` scored on the single-vehicle figures
    /// (hover, steps, gust hover, the rotor fault, a robustness subset with sensor noise) and
    /// the formation's (`paper` with and without the fault, mass and inertia ±20 %, all 20
    /// Dryden seeds of `x4 sim paper --seeds 20`) at once, and judged on 40 fresh Dryden seeds
    /// too (2 of seeds 20–39 and 4 of 40–59 lose the formation, none tumbles), so it is robust
    /// rather than fitted to the seeds it was scored on. The searched values are kept as the
    /// search printed them: in light turbulence a flight is chaotic enough that rounding them
    /// to four digits flips which seeds keep the formation. Values no search moved are
    /// the prototype's ([`Tuning::prototype`]) unless said otherwise.
    fn default() -> Self {
        Tuning {
            // Up to 2.6 m/s, braking hard (acceleration 2.55 m/s², jerk 85 m/s³) in front of
            // the slow translation loop: with it, what keeps the formation in turbulence, as
            // the search found. A one-tick change beyond
            // 5 mm, 2 cm/s or 0.1 m/s² is a step to be shaped: a smooth command changes its
            // acceleration by ≲ 0.02 m/s² per ms and passes through.
            position_reference: PositionReferenceTuning {
                enabled: true,
                limits: JerkLimits {
                    k: 3.0921,
                    k_v: 5.57772,
                    speed: 2.57806,
                    accel: 2.55481,
                    jerk: 85.06036,
                },
                jump_position: 0.005,
                jump_velocity: 0.02,
                jump_acceleration: 0.1,
            },
            // Set by hand (the chapter's yaw command is always 0): a 90° turn in about 4 s,
            // well inside the yaw authority, which is 28× weaker than roll's and pitch's.
            yaw_reference: JerkLimits {
                k: 1.5,
                k_v: 3.0,
                speed: 0.6,
                accel: 0.6,
                jerk: 3.0,
            },
            // Loop 1 on the chapter's triangle: slow poles (ω 0.47 / 0.93 rad/s) behind a fast
            // observer (β 100 s⁻¹, τ 2.3 ms) that does most of the work. The observer already
            // removes steady disturbances, so ∫ε only integrates the last 5 cm (set by hand):
            // it does not wind up on the way to a step and leave a slow tail after it. Tilt up
            // to 27°; γ keeps at least 0.3 g upwards, at most 20 m/s² (about the rotors'
            // authority per unit mass), and the collective never drops below 0.1 g.
            translation: TranslationTuning {
                pattern: PolePattern::TriangleLeft,
                omega_xy: 0.47167,
                omega_z: 0.9323,
                observer_xy: SmdoParams {
                    rho: 8.27183,
                    beta: 100.14954,
                    tau: 0.00234,
                },
                observer_z: SmdoParams {
                    rho: 8.27183,
                    beta: 100.14954,
                    tau: 0.00234,
                },
                integral: IntegratorLimits {
                    zone: 0.05,
                    clamp: 0.33,
                },
                tilt_max: 0.47286,
                up_min: 2.943, // 0.3 g
                specific_thrust_max: 20.0,
                thrust_floor: 0.981, // 0.1 g
            },
            // Slow (k_r 4.7 s⁻¹) but jerk-limited at 485 rad/s³, and following a gust the
            // translation observer has estimated through the dv̂/dt feed-forward (48 %, low-passed
            // at 25 ms against the velocity noise the observer's β amplifies): that is what lets
            // the vehicles ride out take-off through the surface layer with turbulence, and a
            // lighter airframe, without a tumble. The rate feed-forward stays on (without it the
            // prototype lagged 9 cm RMS behind the chapter's sinusoid with no wind).
            attitude_reference: AttitudeReferenceTuning {
                k_r: 4.70164,
                k_w: 20.14756,
                rate_max: 1.81639,
                accel_max: 8.14,
                jerk_max: 484.77263,
                rate_feed_forward: true,
                disturbance_feed_forward: 0.478,
                disturbance_feed_forward_tau: 0.02485,
            },
            // Loop 2 on the chapter's Butterworth-3, yaw several times slower than tilt (its
            // authority is 28× weaker), behind a slow tilt observer (β 3.4 s⁻¹) and an angular
            // acceleration clamp of 27 rad/s². The yaw observer and the ∫e limits are the
            // prototype's.
            attitude: AttitudeTuning {
                pattern: PolePattern::Butterworth3,
                omega_tilt: 3.41739,
                omega_yaw: 1.2815,
                observer_tilt: SmdoParams {
                    rho: 68.52053,
                    beta: 3.42706,
                    tau: 0.00416,
                },
                observer_yaw: SmdoParams {
                    rho: 10.0,
                    beta: 40.0,
                    tau: 0.01,
                },
                alpha_max: 27.33223,
                integral: IntegratorLimits {
                    zone: 0.1,
                    clamp: 0.02,
                },
            },
            // Rotors between 150 rad/s (every rotor keeps spinning) and 1350 rad/s (below the
            // torque-limited 1420). Up to 0.08 N·m of yaw, about one rotor's hover reaction
            // torque, may give way to keep the collective when a rotor is at its learned bound:
            // the chapter's faulted follower, its rotor 1 left 1.24× hover thrust, then rides
            // out the down gust on the other diagonal (it sank 0.24 m without it), and no other
            // flight changes.
            allocation: AllocationTuning {
                speed_min: 150.0,
                speed_max: 1350.0,
                yaw_give: 0.08,
            },
            // Loop 3 on a double real pole at 8.8 rad/s behind its observer, shared by both
            // controllers. Slew priority keeps the rotors' differential acceleration (attitude)
            // before their common part. Each rotor's effectiveness η is learned between 0.2 and
            // 1.2, with a forgetting time of 1.2 s set by hand (the search's 2.3 s let the
            // faulted follower sag 0.16 m), and a weak rotor's speed bound lowered to what it
            // can hold. 13 % of Ω̇_d is fed forward (low-passed at 8 ms) in the modes whose
            // reaction torques cancel.
            rotor: RotorTuning {
                pattern: PolePattern::DoubleReal,
                omega: 8.76706,
                observer: SmdoParams {
                    rho: 1159.69599,
                    beta: 243.24053,
                    tau: 0.02153,
                },
                integral_clamp: 0.5,
                slew_priority: true,
                learn_effectiveness: true,
                effectiveness_time_constant: 1.2,
                effectiveness_min: 0.2,
                effectiveness_max: 1.2,
                effectiveness_torque_min: 0.02,
                effectiveness_speed_bound: true,
                speed_feed_forward: 0.12867,
                speed_feed_forward_tau: 0.00814,
            },
            // The baseline the SMDO is compared with flies PX4's own default gains.
            pid: PidTuning::px4_defaults(),
        }
    }
}

impl Tuning {
    /// The hand tuning the cascade first flew the chapter's `paper` flight with, in a
    /// throw-away prototype, replicated value for value. Values the prototype did not have are
    /// marked (the yaw reference, the acceleration-jump threshold) or off (the two
    /// feed-forwards, the yaw give). Kept because the rotor loop's and the position
    /// reference's unit tests were written against it, and `tuning_search --prototype` starts
    /// a search from it.
    pub fn prototype() -> Self {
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
