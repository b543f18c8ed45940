//! A seeded pseudo-random sequence for tests that sweep inputs: Marsaglia's xorshift64
//! (shifts 13, 7, 17), the same numbers on every run and machine, so that an input that
//! fails once fails again.

/// The generator's state (never zero, or the sequence is all zeros).
pub(crate) struct Xorshift64(u64);

impl Xorshift64 {
    /// A sequence starting from `seed`, which must not be zero.
    pub(crate) fn new(seed: u64) -> Self {
        assert_ne!(seed, 0, "xorshift64 needs a seed other than 0");
        Self(seed)
    }

    /// The next 64 bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        let mut s = self.0;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        self.0 = s;
        s
    }

    /// The next value in [0, 1), from the top 24 bits (every value exact in `f32`).
    pub(crate) fn next_unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}
