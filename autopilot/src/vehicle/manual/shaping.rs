//! PX4's stick curves (its `math::expo`, `math::deadzone` and `math::expo_deadzone`): a
//! deadzone MPC_HOLD_DZ around the centre, in which the vehicle holds, then a cubic curve
//! (MPC_XY_MAN_EXPO, MPC_Z_MAN_EXPO, MPC_YAW_EXPO) that makes small deflections gentle.
//! With PX4's defaults (0.1 and 0.6) half a stick asks for 23 % of the full rate, not half:
//! a test that wants a linear stick sets the curve and the deadzone to 0.

/// `x` through the cubic curve of weight `e`: (1 − e)·x + e·x³, both clamped as PX4 does.
pub fn expo(x: f64, e: f64) -> f64 {
    let x = x.clamp(-1.0, 1.0);
    let e = e.clamp(0.0, 1.0);
    (1.0 - e) * x + e * x * x * x
}

/// `x` with a deadzone of half-width `dz` at the centre, the rest stretched back to -1..1.
pub fn deadzone(x: f64, dz: f64) -> f64 {
    let x = x.clamp(-1.0, 1.0);
    let dz = dz.clamp(0.0, 0.99);
    if x.abs() <= dz {
        0.0
    } else {
        (x - dz * x.signum()) / (1.0 - dz)
    }
}

/// The deadzone, then the curve: what PX4's flight tasks read from each stick.
pub fn expo_deadzone(x: f64, e: f64, dz: f64) -> f64 {
    expo(deadzone(x, dz), e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn px4_defaults_make_half_a_stick_a_quarter_rate_and_linear_sticks_half() {
        // deadzone 0.1: (0.5 - 0.1) / 0.9 = 0.444; expo 0.6: 0.4·0.444 + 0.6·0.444³ = 0.230
        assert!((expo_deadzone(0.5, 0.6, 0.1) - 0.2304).abs() < 1e-4);
        assert_eq!(expo_deadzone(0.5, 0.0, 0.0), 0.5);
        assert_eq!(expo_deadzone(-1.0, 0.6, 0.1), -1.0);
        assert_eq!(expo_deadzone(0.09, 0.0, 0.1), 0.0);
        assert_eq!(deadzone(2.0, 0.1), 1.0);
        assert_eq!(expo(0.5, 1.0), 0.125);
        assert!(expo_deadzone(f64::NAN, 0.6, 0.1).is_nan());
    }
}
