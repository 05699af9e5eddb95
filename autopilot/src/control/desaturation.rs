//! Fitting a common part plus a scaled differential into per-rotor bounds.
//!
//! Both the allocator (forces) and the rotor loop (accelerations) face the same question: the
//! four rotors must stay inside their own bounds, and the differential between them (what rolls,
//! pitches or yaws the airframe) matters more than the common part (collective). So the
//! differential is kept whole if any common value fits, and scaled down only as far as needed.

use crate::hal::ROTOR_COUNT;

/// Result of a fit: the values, the scale kept of the differential, whether anything changed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Fitted values, each within its bounds.
    pub values: [f64; ROTOR_COUNT],
    /// Fraction of the differential kept, in [0, 1].
    pub scale: f64,
    /// The common part actually used.
    pub common: f64,
}

/// Fits `common + λ·diff` into `[lo, hi]` per rotor: the largest λ ≤ 1 for which a common value
/// exists, then the common value nearest to `common`. If even λ = 0 cannot fit (one rotor's
/// lower bound above another's upper bound), the values are clipped rotor by rotor.
pub fn fit_common_mode(
    common: f64,
    diff: &[f64; ROTOR_COUNT],
    lo: &[f64; ROTOR_COUNT],
    hi: &[f64; ROTOR_COUNT],
) -> Fit {
    let mut scale: f64 = 1.0;
    let mut feasible = true;
    for i in 0..ROTOR_COUNT {
        for j in 0..ROTOR_COUNT {
            // need lo_i − λ d_i ≤ hi_j − λ d_j, i.e. λ (d_j − d_i) ≤ hi_j − lo_i
            let room = hi[j] - lo[i];
            let slope = diff[j] - diff[i];
            if room < 0.0 {
                feasible = false;
            } else if slope > 0.0 {
                scale = scale.min(room / slope);
            }
        }
    }
    let scale = scale.max(0.0);
    let mut c_lo = f64::NEG_INFINITY;
    let mut c_hi = f64::INFINITY;
    for i in 0..ROTOR_COUNT {
        c_lo = c_lo.max(lo[i] - scale * diff[i]);
        c_hi = c_hi.min(hi[i] - scale * diff[i]);
    }
    let c = if feasible && c_lo <= c_hi {
        common.clamp(c_lo, c_hi)
    } else {
        common
    };
    let values = std::array::from_fn(|i| (c + scale * diff[i]).clamp(lo[i], hi[i]));
    Fit {
        values,
        scale,
        common: c,
    }
}

/// Largest μ in [0, 1] such that `base + μ·extra` stays inside `[lo, hi]` (base assumed inside).
pub fn max_scale(
    base: &[f64; ROTOR_COUNT],
    extra: &[f64; ROTOR_COUNT],
    lo: &[f64; ROTOR_COUNT],
    hi: &[f64; ROTOR_COUNT],
) -> f64 {
    let mut mu: f64 = 1.0;
    for i in 0..ROTOR_COUNT {
        if extra[i] > 0.0 {
            mu = mu.min((hi[i] - base[i]) / extra[i]);
        } else if extra[i] < 0.0 {
            mu = mu.min((lo[i] - base[i]) / extra[i]);
        }
    }
    mu.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_differential_and_shifts_the_common_part() {
        let lo = [0.0; 4];
        let hi = [10.0; 4];
        let f = fit_common_mode(9.0, &[2.0, -2.0, 1.0, -1.0], &lo, &hi);
        assert_eq!(f.scale, 1.0);
        assert_eq!(f.values, [10.0, 6.0, 9.0, 7.0]);
        // a spread wider than the range is scaled to fit exactly
        let f = fit_common_mode(5.0, &[8.0, -8.0, 0.0, 0.0], &lo, &hi);
        assert!((f.scale - 10.0 / 16.0).abs() < 1e-12);
        assert!((f.values[0] - 10.0).abs() < 1e-12 && f.values[1].abs() < 1e-12);
    }

    #[test]
    fn max_scale_stops_at_the_first_bound() {
        let mu = max_scale(&[5.0; 4], &[10.0, -10.0, 2.0, -2.0], &[0.0; 4], &[10.0; 4]);
        assert!((mu - 0.5).abs() < 1e-12);
    }
}
