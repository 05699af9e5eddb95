//! The quintic smoothstep: the C² ramp used for take-off, speed ramps and slot entry.

/// Value, first and second derivative of the quintic smoothstep `10u³ − 15u⁴ + 6u⁵` over a
/// ramp of `duration` seconds.
///
/// It starts and ends with zero velocity and zero acceleration, so a command built from it
/// has a bounded jerk: what a rotor-slew-limited vehicle can follow without tumbling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quintic {
    /// Fraction done, 0 to 1.
    pub value: f64,
    /// Its rate, 1/s.
    pub rate: f64,
    /// Its acceleration, 1/s².
    pub accel: f64,
}

impl Quintic {
    /// The ramp at time `t` after its start; before the start it is 0, after the end 1.
    pub fn at(t: f64, duration: f64) -> Quintic {
        if duration <= 0.0 || t >= duration {
            return Quintic {
                value: if t >= 0.0 { 1.0 } else { 0.0 },
                rate: 0.0,
                accel: 0.0,
            };
        }
        if t <= 0.0 {
            return Quintic {
                value: 0.0,
                rate: 0.0,
                accel: 0.0,
            };
        }
        let u = t / duration;
        let (u2, u3) = (u * u, u * u * u);
        Quintic {
            value: u3 * (10.0 - 15.0 * u + 6.0 * u2),
            rate: 30.0 * u2 * (1.0 - u) * (1.0 - u) / duration,
            accel: 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration),
        }
    }

    /// The integral of the ramp's value from its start to `t`, in seconds: the distance
    /// covered at unit final speed by a vehicle whose speed follows the ramp.
    pub fn integral(t: f64, duration: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        if duration <= 0.0 {
            return t;
        }
        if t >= duration {
            return duration * 0.5 + (t - duration);
        }
        let u = t / duration;
        duration * u.powi(4) * (2.5 - 3.0 * u + u * u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let (t, h, d) = (0.7, 1e-6, 2.0);
        let q = Quintic::at(t, d);
        let rate = (Quintic::at(t + h, d).value - Quintic::at(t - h, d).value) / (2.0 * h);
        let accel = (Quintic::at(t + h, d).rate - Quintic::at(t - h, d).rate) / (2.0 * h);
        assert!((q.rate - rate).abs() < 1e-8);
        assert!((q.accel - accel).abs() < 1e-6);
        let area = (Quintic::integral(t + h, d) - Quintic::integral(t - h, d)) / (2.0 * h);
        assert!((q.value - area).abs() < 1e-8);
    }

    #[test]
    fn ramp_is_continuous_at_both_ends() {
        assert_eq!(Quintic::at(0.0, 2.0).value, 0.0);
        assert!((Quintic::at(2.0 - 1e-9, 2.0).value - 1.0).abs() < 1e-9);
        // half the final speed's distance is lost to the ramp: x = 2t − 2 for V = 2, T = 2
        assert!((2.0 * Quintic::integral(5.0, 2.0) - (2.0 * 5.0 - 2.0)).abs() < 1e-12);
    }
}
