//! Acro: the sticks are body rates, through PX4's super-expo curve (`math::superexpo`:
//! MC_ACRO_EXPO / MC_ACRO_EXPO_Y the cubic share, MC_ACRO_SUPEXPO / MC_ACRO_SUPEXPOY how
//! much gentler the centre is still), scaled to MC_ACRO_R_MAX, _P_MAX and _Y_MAX. Centred
//! sticks ask for no rotation: the vehicle keeps the attitude it reached.

use super::Sticks;
use super::shaping::expo;
use nalgebra::Vector3;

/// PX4's super-expo of `x`: the expo curve of weight `e`, made gentler still around the
/// centre by `g` (0 none, up to 0.99), full deflection staying 1.
pub fn superexpo(x: f64, e: f64, g: f64) -> f64 {
    let x = x.clamp(-1.0, 1.0);
    let g = g.clamp(0.0, 0.99);
    expo(x, e) * (1.0 - g) / (1.0 - x.abs() * g)
}

/// The Acro parameters, read from the vehicle's settings each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcroRates {
    /// MC_ACRO_R_MAX, MC_ACRO_P_MAX, MC_ACRO_Y_MAX: body rates of a full stick, rad/s.
    pub max: Vector3<f64>,
    /// MC_ACRO_EXPO (roll and pitch) and MC_ACRO_EXPO_Y.
    pub expo: f64,
    /// See `expo`.
    pub expo_yaw: f64,
    /// MC_ACRO_SUPEXPO (roll and pitch) and MC_ACRO_SUPEXPOY.
    pub superexpo: f64,
    /// See `superexpo`.
    pub superexpo_yaw: f64,
}

impl AcroRates {
    /// The body rates (roll, pitch, yaw; FRD) sticks `s` ask for, rad/s: roll right and
    /// yaw clockwise positive, a forward pitch stick pitching the nose down.
    pub fn rates(&self, s: &Sticks) -> Vector3<f64> {
        Vector3::new(
            superexpo(s.roll, self.expo, self.superexpo) * self.max.x,
            superexpo(-s.pitch, self.expo, self.superexpo) * self.max.y,
            superexpo(s.yaw, self.expo_yaw, self.superexpo_yaw) * self.max.z,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn px4_superexpo_keeps_the_ends_and_softens_the_centre() {
        assert_eq!(superexpo(1.0, 0.69, 0.7), 1.0);
        assert_eq!(superexpo(-1.0, 0.69, 0.7), -1.0);
        assert_eq!(superexpo(0.0, 0.69, 0.7), 0.0);
        // half a stick: expo 0.31·0.5 + 0.69·0.125 = 0.24125, times 0.3 / 0.65
        assert!((superexpo(0.5, 0.69, 0.7) - 0.111_346).abs() < 1e-6);
        assert_eq!(superexpo(0.5, 0.0, 0.0), 0.5);
    }

    #[test]
    fn sticks_are_body_rates_up_to_the_maxima() {
        let a = AcroRates {
            max: Vector3::new(1.0, 2.0, 0.5),
            expo: 0.0,
            expo_yaw: 0.0,
            superexpo: 0.0,
            superexpo_yaw: 0.0,
        };
        let s = Sticks {
            roll: 0.5,
            pitch: 1.0,
            yaw: -1.0,
            throttle: 0.0,
        };
        assert_eq!(a.rates(&s), Vector3::new(0.5, -2.0, -0.5));
        assert_eq!(a.rates(&Sticks::CENTRED), Vector3::zeros());
    }
}
