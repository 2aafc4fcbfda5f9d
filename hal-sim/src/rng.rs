//! The one seeded generator of the simulators: SplitMix64 (Steele, Lea and
//! Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014),
//! `z ← z + 0x9E3779B97F4A7C15`, output `mix(z)`. Any seed, zero included,
//! gives a full-period stream, and [`Rng::stream`] derives independent
//! streams from one seed, so turning one kind of fault on does not change
//! the pattern of another.

/// Golden-ratio increment of SplitMix64.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// A seeded SplitMix64 generator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rng {
    state: u64,
}

/// SplitMix64's output function (Stafford's "Mix13" variant).
const fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator seeded with `seed`.
    #[must_use]
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// Stream number `stream` of `seed`: a generator whose outputs are
    /// unrelated to those of [`Rng::new`]`(seed)` and of the other streams.
    #[must_use]
    pub const fn stream(seed: u64, stream: u64) -> Self {
        Self {
            state: mix(seed ^ mix(stream.wrapping_add(1).wrapping_mul(GAMMA))),
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        mix(self.state)
    }

    /// Uniform in `[0, 1)`, 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `true` with probability `p` (never for `p ≤ 0` or NaN, always for
    /// `p ≥ 1`); draws nothing when `p ≤ 0`, so a fault that is off leaves
    /// the stream alone.
    pub fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && self.uniform() < p
    }

    /// Uniform in `0..n` (`0` for `n = 0`, without drawing).
    pub fn below(&mut self, n: u64) -> u64 {
        if n == 0 {
            0
        } else {
            // Lemire's multiply-shift: unbiased enough for fault patterns.
            ((u128::from(self.next_u64()) * u128::from(n)) >> 64) as u64
        }
    }

    /// Uniform in `[−a, a)`.
    pub fn symmetric(&mut self, a: f64) -> f64 {
        a * (2.0 * self.uniform() - 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_splitmix64() {
        // The first outputs for seed 1234567 of Vigna's splitmix64.c
        // (prng.di.unimi.it), as a Python transcription of it prints them.
        let mut r = Rng::new(1_234_567);
        assert_eq!(r.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(r.next_u64(), 3_203_168_211_198_807_973);
    }

    #[test]
    fn draws_are_in_range_and_streams_differ() {
        let mut r = Rng::new(0);
        for _ in 0..1000 {
            assert!((0.0..1.0).contains(&r.uniform()));
            assert!(r.below(7) < 7);
            assert!((-2.0..2.0).contains(&r.symmetric(2.0)));
        }
        assert_eq!(r.below(0), 0);
        let (mut a, mut b) = (Rng::stream(5, 0), Rng::stream(5, 1));
        assert_ne!(a.next_u64(), b.next_u64());
        assert_ne!(Rng::stream(5, 0), Rng::new(5));
    }

    #[test]
    fn chance_is_exact_at_the_ends_and_draws_only_when_on() {
        let mut r = Rng::new(9);
        let before = r;
        assert!(!r.chance(0.0));
        assert!(!r.chance(f64::NAN));
        assert_eq!(r, before, "an off fault draws nothing");
        assert!((0..100).all(|_| r.chance(1.0)));
        let hits = (0..10_000).filter(|_| r.chance(0.25)).count();
        assert!((2300..2700).contains(&hits), "{hits}");
    }
}
