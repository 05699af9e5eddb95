//! Integration tests of the x4-formation workspace; the test files live in `tests/tests/`.

/// xorshift64*: the fuzz harnesses' seeded generator, so every failure replays from its seed.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits (an endless stream: not an `Iterator`, whose `next` may end).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A number below `n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// Whether an event of `percent` % chance happens.
    pub fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }

    /// `n` random bytes.
    pub fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }

    /// Up to `max` − 1 random bytes.
    pub fn noise(&mut self, max: usize) -> Vec<u8> {
        let n = self.below(max);
        self.bytes(n)
    }

    /// Between 1 and `max` random bytes.
    pub fn noise_at_least_one(&mut self, max: usize) -> Vec<u8> {
        let n = 1 + self.below(max);
        self.bytes(n)
    }
}

/// The fuzz harnesses' budget: X4_FUZZ_CASES, else 20,000 cases (what `cargo test` runs).
pub fn fuzz_cases() -> usize {
    std::env::var("X4_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000)
}

/// The fuzz harnesses' seed: X4_FUZZ_SEED, else `default`.
pub fn fuzz_seed(default: u64) -> u64 {
    std::env::var("X4_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A scratch folder of a test, removed with everything in it when the test ends (also
/// when it fails).
pub struct ScratchDir(pub std::path::PathBuf);

impl ScratchDir {
    /// `x4-<name>-<pid>` in the temporary directory, empty.
    pub fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("x4-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        ScratchDir(p)
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
