//! The SMDO tuning as MAVLink parameters, so a ground station can retune a flying vehicle.
//!
//! Per loop (horizontal and vertical translation, tilt, yaw, rotor speed) five values:
//! `_TS` the 2 % settling time (s), `_K` the reaching gain of σ̇ = −Kσ (1/s), and the
//! observer's `_RHO` (switching gain), `_BETA` (boundary-layer slope, 1/s) and `_TAU`
//! (low-pass, s). `_TS` and `_K` are two views of the loop's one pole scale ω
//! (ω = settling factor / t_s, K ∝ ω for the loop's pole pattern): setting either moves the
//! other, and both are broadcast.

use crate::control::{PolePattern, Tuning};

/// Which quantity of a loop a parameter is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    SettlingTime,
    ReachingGain,
    Rho,
    Beta,
    Tau,
}

/// Which loop a parameter belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Loop {
    Xy,
    Z,
    Tilt,
    Yaw,
    Rotor,
}

const LOOPS: [(Loop, &str); 5] = [
    (Loop::Xy, "XY"),
    (Loop::Z, "Z"),
    (Loop::Tilt, "TILT"),
    (Loop::Yaw, "YAW"),
    (Loop::Rotor, "ROT"),
];
const QUANTITIES: [(Quantity, &str); 5] = [
    (Quantity::SettlingTime, "TS"),
    (Quantity::ReachingGain, "K"),
    (Quantity::Rho, "RHO"),
    (Quantity::Beta, "BETA"),
    (Quantity::Tau, "TAU"),
];

/// Names of every tuning parameter, in list order (`SMDO_<loop>_<quantity>`).
pub fn tuning_param_names() -> Vec<String> {
    LOOPS
        .iter()
        .flat_map(|(_, l)| QUANTITIES.iter().map(move |(_, q)| format!("SMDO_{l}_{q}")))
        .collect()
}

/// Number of tuning parameters.
pub const TUNING_PARAM_COUNT: usize = LOOPS.len() * QUANTITIES.len();

fn decode(index: usize) -> Option<(Loop, Quantity)> {
    (index < TUNING_PARAM_COUNT).then(|| {
        (
            LOOPS[index / QUANTITIES.len()].0,
            QUANTITIES[index % QUANTITIES.len()].0,
        )
    })
}

/// The pole pattern and a mutable handle on the pole scale and observer of `lp`.
fn parts(
    t: &mut Tuning,
    lp: Loop,
) -> (PolePattern, &mut f64, &mut crate::control::smdo::SmdoParams) {
    match lp {
        Loop::Xy => (
            t.translation.pattern,
            &mut t.translation.omega_xy,
            &mut t.translation.observer_xy,
        ),
        Loop::Z => (
            t.translation.pattern,
            &mut t.translation.omega_z,
            &mut t.translation.observer_z,
        ),
        Loop::Tilt => (
            t.attitude.pattern,
            &mut t.attitude.omega_tilt,
            &mut t.attitude.observer_tilt,
        ),
        Loop::Yaw => (
            t.attitude.pattern,
            &mut t.attitude.omega_yaw,
            &mut t.attitude.observer_yaw,
        ),
        Loop::Rotor => (t.rotor.pattern, &mut t.rotor.omega, &mut t.rotor.observer),
    }
}

/// The value of tuning parameter `index` in `tuning`.
pub fn tuning_value(tuning: &Tuning, index: usize) -> Option<f64> {
    let (lp, q) = decode(index)?;
    let mut t = *tuning;
    let (pattern, omega, obs) = parts(&mut t, lp);
    Some(match q {
        Quantity::SettlingTime => pattern.settling_factor() / *omega,
        Quantity::ReachingGain => pattern.gains(*omega).k,
        Quantity::Rho => obs.rho,
        Quantity::Beta => obs.beta,
        Quantity::Tau => obs.tau,
    })
}

/// The declared range of tuning parameter `index`: wide enough for any tuning that flies, narrow
/// enough that a garbage PARAM_SET (1e9, f32::MAX) is refused instead of restarting the
/// controller on gains no airframe survives.
pub fn tuning_range(index: usize) -> Option<(f64, f64)> {
    let (_, q) = decode(index)?;
    Some(match q {
        Quantity::SettlingTime => (1e-3, 100.0),
        Quantity::ReachingGain => (1e-3, 1e5),
        Quantity::Rho => (1e-9, 1e5),
        Quantity::Beta => (1e-9, 1e6),
        Quantity::Tau => (0.0, 10.0),
    })
}

/// Sets tuning parameter `index` to `value`, or says why the value cannot be flown.
pub fn set_tuning_value(tuning: &mut Tuning, index: usize, value: f64) -> Result<(), String> {
    let (lp, q) = decode(index).ok_or_else(|| "no such tuning parameter".to_string())?;
    if !value.is_finite() {
        return Err(format!("{value} is not a finite number"));
    }
    if let Some((lo, hi)) = tuning_range(index)
        && !(lo..=hi).contains(&value)
    {
        return Err(format!("{value} is outside [{lo}, {hi}]"));
    }
    let (pattern, omega, obs) = parts(tuning, lp);
    let positive = |v: f64, what: &str| {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(format!("{what} must be positive, got {v}"))
        }
    };
    match q {
        Quantity::SettlingTime => {
            *omega = pattern.settling_factor() / positive(value, "settling time")?
        }
        Quantity::ReachingGain => {
            *omega = positive(value, "reaching gain")? / pattern.gains(1.0).k;
        }
        Quantity::Rho => obs.rho = positive(value, "rho")?,
        // β = ∞ (the bare sign switch) is not a finite parameter value: bound it instead
        Quantity::Beta => obs.beta = positive(value, "beta")?,
        Quantity::Tau => {
            if value < 0.0 {
                return Err(format!("tau must not be negative, got {value}"));
            }
            obs.tau = value;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_short_and_settling_time_moves_the_gain() {
        let names = tuning_param_names();
        assert_eq!(names.len(), TUNING_PARAM_COUNT);
        assert!(names.iter().all(|n| n.len() <= 16));
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
        let mut t = Tuning::default();
        let ts = names.iter().position(|n| n == "SMDO_XY_TS").unwrap();
        let k0 = tuning_value(&t, ts + 1).unwrap();
        let ts0 = tuning_value(&t, ts).unwrap();
        set_tuning_value(&mut t, ts, ts0 / 2.0).unwrap();
        assert!((tuning_value(&t, ts + 1).unwrap() - 2.0 * k0).abs() < 1e-9);
        set_tuning_value(&mut t, ts + 1, k0).unwrap();
        assert!((tuning_value(&t, ts).unwrap() - ts0).abs() < 1e-9);
        assert!(set_tuning_value(&mut t, ts, -1.0).is_err());
        assert!(set_tuning_value(&mut t, ts, f64::NAN).is_err());
        assert!(set_tuning_value(&mut t, ts, 1e9).is_err());
    }

    #[test]
    fn the_default_tuning_lies_inside_the_declared_ranges() {
        let t = Tuning::default();
        for (i, name) in tuning_param_names().iter().enumerate() {
            let v = tuning_value(&t, i).unwrap();
            let (lo, hi) = tuning_range(i).unwrap();
            assert!((lo..=hi).contains(&v), "{name} = {v} outside [{lo}, {hi}]");
        }
    }
}
