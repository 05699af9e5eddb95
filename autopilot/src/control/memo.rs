//! A value derived from two numbers, kept until they change.
//!
//! The loops take their tuning and `dt` on every tick, but both are fixed for a controller's
//! life (a tuning change builds a new controller). What they derive from them with libm — the
//! observers' low-pass gains 1 − e^(−dt/τ), the tilt cone's tangent — was recomputed at 1 kHz
//! per channel. A [`Memo`] computes it once and returns the same bits afterwards, so the
//! result is bit-for-bit what recomputing gives, for a comparison of two `u64`s.

/// A cached `f(a, b)`, recomputed whenever `a` or `b` differ (bitwise) from the last call.
///
/// It is not state: two memos always compare equal, and serialising a loop skips it.
#[derive(Debug, Clone, Copy, Default)]
pub struct Memo {
    key: Option<(u64, u64)>,
    value: f64,
}

impl Memo {
    /// `f(a, b)`, from the cache when `a` and `b` are those of the last call.
    #[inline]
    pub fn get(&mut self, a: f64, b: f64, f: impl FnOnce(f64, f64) -> f64) -> f64 {
        if self.key != Some((a.to_bits(), b.to_bits())) {
            self.refill(a, b, f);
        }
        self.value
    }

    /// The miss, out of line: the optimiser would otherwise hoist the (pure) libm call out
    /// of the caller's loops and compute it on every tick anyway.
    #[cold]
    #[inline(never)]
    fn refill(&mut self, a: f64, b: f64, f: impl FnOnce(f64, f64) -> f64) {
        self.value = f(a, b);
        self.key = Some((a.to_bits(), b.to_bits()));
    }
}

impl PartialEq for Memo {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The gain of a first-order low-pass with time constant `tau` over a step `dt`:
/// 1 − e^(−dt/τ), or 1 (no filtering) for τ ≤ 0.
pub fn low_pass_gain(dt: f64, tau: f64) -> f64 {
    if tau > 0.0 {
        1.0 - (-dt / tau).exp()
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recomputes_only_when_an_input_changes() {
        let mut m = Memo::default();
        let calls = std::cell::Cell::new(0);
        let mut get = |dt: f64, tau: f64| {
            m.get(dt, tau, |dt, tau| {
                calls.set(calls.get() + 1);
                low_pass_gain(dt, tau)
            })
        };
        let a = get(1e-3, 0.01);
        assert_eq!(a, 1.0 - (-0.1f64).exp());
        assert_eq!(get(1e-3, 0.01), a);
        assert_eq!(get(2e-3, 0.01), 1.0 - (-0.2f64).exp());
        assert_eq!(get(2e-3, 0.0), 1.0);
        assert_eq!(calls.get(), 3);
    }
}
