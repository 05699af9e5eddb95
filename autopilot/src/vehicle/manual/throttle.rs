//! PX4's manual throttle: what the throttle stick is as a collective thrust in the modes
//! without altitude control. Stabilized and Manual pass it through PX4's throttle curve
//! (`MulticopterAttitudeControl::throttle_curve`): MPC_THR_CURVE 0, the default, maps the
//! bottom, the centre and the top to MPC_MANTHR_MIN, MPC_THR_HOVER and MPC_THR_MAX, so a
//! centred stick hovers; MPC_THR_CURVE 1 maps the stick linearly from MPC_MANTHR_MIN to
//! MPC_THR_MAX. Acro passes the stick straight to the mixer, 0 at the bottom and 1 at the
//! top, as PX4's rate controller does.

/// The throttle parameters, read from the vehicle's settings each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrottleCurve {
    /// MPC_THR_CURVE: 1 is linear, anything else rescales the centre to the hover thrust.
    pub curve: i64,
    /// MPC_MANTHR_MIN, normalised thrust.
    pub min: f64,
    /// MPC_THR_HOVER, normalised thrust.
    pub hover: f64,
    /// MPC_THR_MAX, normalised thrust.
    pub max: f64,
}

impl ThrottleCurve {
    /// The normalised collective of throttle stick `t` (-1 bottom .. 1 top) in Stabilized
    /// and Manual.
    pub fn stabilized(&self, t: f64) -> f64 {
        let t = t.clamp(-1.0, 1.0);
        if self.curve == 1 {
            return self.min + (self.max - self.min) * (t + 1.0) / 2.0;
        }
        if t <= 0.0 {
            self.hover + (self.hover - self.min) * t
        } else {
            self.hover + (self.max - self.hover) * t
        }
    }

    /// The normalised collective of throttle stick `t` in Acro: the stick itself.
    pub fn acro(t: f64) -> f64 {
        (t.clamp(-1.0, 1.0) + 1.0) / 2.0
    }

    /// Whether collective `thrust` is low enough for PX4's land detector to call the
    /// vehicle landed: within 30 % (LNDMC_LOW_T_THR) of the range between MPC_MANTHR_MIN
    /// and the hover thrust.
    pub fn low(&self, thrust: f64) -> bool {
        thrust <= self.min + LOW_THRUST_SHARE * (self.hover - self.min)
    }
}

/// PX4's LNDMC_LOW_T_THR: the share of the range from minimum to hover thrust below which
/// the thrust counts as low.
const LOW_THRUST_SHARE: f64 = 0.3;

#[cfg(test)]
mod tests {
    use super::*;

    const PX4: ThrottleCurve = ThrottleCurve {
        curve: 0,
        min: 0.08,
        hover: 0.441,
        max: 1.0,
    };

    #[test]
    fn the_default_curve_hovers_at_the_centre_and_spans_manthr_min_to_thr_max() {
        assert!((PX4.stabilized(0.0) - 0.441).abs() < 1e-12);
        assert!((PX4.stabilized(-1.0) - 0.08).abs() < 1e-12);
        assert!((PX4.stabilized(1.0) - 1.0).abs() < 1e-12);
        // halfway down is halfway between MPC_MANTHR_MIN and hover, halfway up likewise
        assert!((PX4.stabilized(-0.5) - 0.2605).abs() < 1e-12);
        assert!((PX4.stabilized(0.5) - 0.7205).abs() < 1e-12);
        assert_eq!(PX4.stabilized(3.0), 1.0);
        let linear = ThrottleCurve { curve: 1, ..PX4 };
        assert!((linear.stabilized(0.0) - 0.54).abs() < 1e-12);
        assert!((linear.stabilized(-1.0) - 0.08).abs() < 1e-12);
    }

    #[test]
    fn acro_passes_the_stick_through_and_low_thrust_is_near_the_bottom() {
        assert_eq!(ThrottleCurve::acro(-1.0), 0.0);
        assert_eq!(ThrottleCurve::acro(0.0), 0.5);
        assert_eq!(ThrottleCurve::acro(1.0), 1.0);
        assert!(PX4.low(0.08) && PX4.low(0.18));
        assert!(!PX4.low(0.2) && !PX4.low(0.441));
    }
}
