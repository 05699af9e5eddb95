//! A conditional, clamped integrator: the ∫ε inside every sliding variable.
//!
//! K·k_i is large in these loops, so an integrator that kept running while the loop is limited
//! would wind up and overshoot. This one integrates only inside a zone around zero error and when
//! the caller says the control is not limited in the direction of the error, and its value is
//! clamped.

use serde::{Deserialize, Serialize};

/// Zone and clamp of one integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorLimits {
    /// Integrate only while |error| is below this (error units).
    pub zone: f64,
    /// |∫error| never exceeds this (error units × s).
    pub clamp: f64,
}

/// The integrator state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionalIntegrator {
    /// Current value of ∫error, error units × s.
    pub value: f64,
}

impl ConditionalIntegrator {
    /// Integrates `error` over `dt` unless outside the zone or `frozen` (the control was limited
    /// in the direction this error would push it).
    pub fn step(&mut self, l: &IntegratorLimits, error: f64, frozen: bool, dt: f64) {
        if !frozen && error.abs() < l.zone {
            self.value = (self.value + error * dt).clamp(-l.clamp, l.clamp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn does_not_wind_up() {
        let l = IntegratorLimits {
            zone: 0.5,
            clamp: 0.1,
        };
        let mut i = ConditionalIntegrator::default();
        for _ in 0..1000 {
            i.step(&l, 1.0, false, 0.01);
        }
        assert_eq!(i.value, 0.0, "outside the zone");
        for _ in 0..1000 {
            i.step(&l, 0.4, false, 0.01);
        }
        assert_eq!(i.value, 0.1, "clamped");
        i.step(&l, -0.4, true, 0.01);
        assert_eq!(i.value, 0.1, "frozen");
    }
}
