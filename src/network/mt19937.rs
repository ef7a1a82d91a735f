//! MT19937 with the behaviour of numpy's *legacy* `np.random.RandomState`.
//!
//! The authors drew their networks with `np.random.seed(2)` and the module-level legacy functions
//! (`uniform`, `randn`, `choice`). To regenerate the same matrices every draw has to match numpy
//! bit for bit, so this follows numpy's legacy code paths exactly:
//! - seeding from an integer is Matsumoto–Nishimura `init_genrand`;
//! - `random_sample` builds a 53-bit double from two outputs, `(a >> 5, b >> 6)`;
//! - `standard_normal` is the polar Box–Muller that returns the second value of each pair and
//!   caches the first (`legacy_gauss`); the cache survives calls to other methods, exactly as in
//!   numpy, because the authors' `randn(45)` calls leave a value behind for the next call;
//! - `choice01` is `choice([0, 1], p=[1 - p1, p1])`: cumulative probabilities, one
//!   `random_sample` per draw, `searchsorted(side='right')`.

use std::convert::Infallible;

use rand::rand_core::utils;
use rand::{SeedableRng, TryRng};

const STATE_LEN: usize = 624;
const SHIFT_M: usize = 397;
const MATRIX_A: u32 = 0x9908_b0df;
const UPPER_MASK: u32 = 0x8000_0000;
const LOWER_MASK: u32 = 0x7fff_ffff;

/// The MT19937 state plus numpy's cached Box–Muller value.
#[derive(Clone, Debug)]
pub struct Mt19937 {
    key: [u32; STATE_LEN],
    /// Next index into `key`; `STATE_LEN` means "regenerate before the next output".
    pos: usize,
    /// numpy `has_gauss` / `gauss`: the first value of the last polar pair, not yet returned.
    /// The second value of the last polar pair, as (r², x₁): its value is f(r²)·x₁.
    cached_gauss: Option<(f64, f64)>,
}

impl Mt19937 {
    /// Same state as numpy `RandomState(seed)` for an integer seed (`init_genrand`).
    pub fn new(seed: u32) -> Self {
        let mut key = [0u32; STATE_LEN];
        let mut s = seed;
        for (pos, k) in key.iter_mut().enumerate() {
            *k = s;
            // Knuth's multiplier from init_genrand; pos + 1 keeps successive words distinct.
            s = 1_812_433_253u32
                .wrapping_mul(s ^ (s >> 30))
                .wrapping_add(pos as u32 + 1);
        }
        Mt19937 {
            key,
            pos: STATE_LEN,
            cached_gauss: None,
        }
    }

    /// Same state as numpy `RandomState(list_of_u32)` (`init_by_array`).
    pub fn from_key_array(init_key: &[u32]) -> Self {
        let mut rng = Mt19937::new(19_650_218);
        let mt = &mut rng.key;
        let key_len = init_key.len().max(1);
        let mut i = 1usize;
        let mut j = 0usize;
        for _ in 0..STATE_LEN.max(init_key.len()) {
            let prev = mt[i - 1] ^ (mt[i - 1] >> 30);
            let word = init_key.get(j).copied().unwrap_or(0);
            mt[i] = (mt[i] ^ prev.wrapping_mul(1_664_525))
                .wrapping_add(word)
                .wrapping_add(j as u32);
            i += 1;
            j += 1;
            if i >= STATE_LEN {
                mt[0] = mt[STATE_LEN - 1];
                i = 1;
            }
            if j >= key_len {
                j = 0;
            }
        }
        for _ in 0..STATE_LEN - 1 {
            let prev = mt[i - 1] ^ (mt[i - 1] >> 30);
            mt[i] = (mt[i] ^ prev.wrapping_mul(1_566_083_941)).wrapping_sub(i as u32);
            i += 1;
            if i >= STATE_LEN {
                mt[0] = mt[STATE_LEN - 1];
                i = 1;
            }
        }
        // Guarantees a non-zero state whatever the key.
        mt[0] = 0x8000_0000;
        rng
    }

    /// Regenerates all 624 words (the "twist"): word i becomes a function of the old words i and
    /// i + 1 and of word i + 397 (mod 624), which for i ≥ 227 is already new. The three ranges
    /// without wrap-around are the same updates in the same order as one loop taken mod 624, and
    /// the first, whose words are independent, vectorises.
    fn twist(&mut self) {
        #[inline(always)]
        fn word(i0: u32, i1: u32, m: u32) -> u32 {
            let y = (i0 & UPPER_MASK) | (i1 & LOWER_MASK);
            m ^ (y >> 1) ^ ((y & 1).wrapping_neg() & MATRIX_A)
        }
        let mt = &mut self.key;
        const HEAD: usize = STATE_LEN - SHIFT_M;
        for i in 0..HEAD {
            mt[i] = word(mt[i], mt[i + 1], mt[i + SHIFT_M]);
        }
        for i in HEAD..STATE_LEN - 1 {
            mt[i] = word(mt[i], mt[i + 1], mt[i - HEAD]);
        }
        mt[STATE_LEN - 1] = word(mt[STATE_LEN - 1], mt[0], mt[SHIFT_M - 1]);
        self.pos = 0;
    }

    /// `out.len()` consecutive outputs of [`Self::next_u32`], tempered a block at a time (the
    /// tempering of independent words vectorises): the same values and the same state after.
    pub fn fill_u32(&mut self, out: &mut [u32]) {
        #[inline(always)]
        fn temper(mut y: u32) -> u32 {
            y ^= y >> 11;
            y ^= (y << 7) & 0x9d2c_5680;
            y ^= (y << 15) & 0xefc6_0000;
            y ^ (y >> 18)
        }
        let mut done = 0;
        while done < out.len() {
            if self.pos >= STATE_LEN {
                self.twist();
            }
            let take = (STATE_LEN - self.pos).min(out.len() - done);
            for (o, &k) in out[done..done + take]
                .iter_mut()
                .zip(&self.key[self.pos..self.pos + take])
            {
                *o = temper(k);
            }
            self.pos += take;
            done += take;
        }
    }

    /// The next tempered 32-bit output (`genrand_int32`).
    pub fn next_u32(&mut self) -> u32 {
        if self.pos >= STATE_LEN {
            self.twist();
        }
        let mut y = self.key[self.pos];
        self.pos += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^= y >> 18;
        y
    }

    /// numpy `random_sample()`: uniform on [0, 1) with 53 random bits from two outputs.
    pub fn random_sample(&mut self) -> f64 {
        let a = (self.next_u32() >> 5) as f64;
        let b = (self.next_u32() >> 6) as f64;
        (a * 67_108_864.0 + b) / 9_007_199_254_740_992.0
    }

    /// numpy legacy `uniform(low, high)`: `low + (high - low) * random_sample()`.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let range = high - low;
        low + range * self.random_sample()
    }

    /// numpy legacy `standard_normal()` / `randn()` (polar Box–Muller with a one-value cache).
    pub fn standard_normal(&mut self) -> f64 {
        let (r2, x) = self.standard_normal_parts();
        polar_value(r2, x)
    }

    /// [`Self::standard_normal`] without its logarithm: the accepted (r², x) of the polar method,
    /// whose value is [`polar_value`]`(r², x)`. The draws and the cache are the same, so the
    /// expensive part can be computed later, elsewhere (the generator does it in parallel).
    pub fn standard_normal_parts(&mut self) -> (f64, f64) {
        if let Some(g) = self.cached_gauss.take() {
            return g;
        }
        loop {
            let x1 = 2.0 * self.random_sample() - 1.0;
            let x2 = 2.0 * self.random_sample() - 1.0;
            let r2 = x1 * x1 + x2 * x2;
            if r2 < 1.0 && r2 != 0.0 {
                self.cached_gauss = Some((r2, x1));
                return (r2, x2);
            }
        }
    }

    /// The positions of the ones of [`Self::choice01`]`(p1, n)`, appended to `out`: the same draws,
    /// compared in integers. `random_sample` is k / 2⁵³ for the integer k = (a ≫ 5)·2²⁶ + (b ≫ 6),
    /// so `u ≥ cdf0` holds exactly when k ≥ ⌈cdf0 · 2⁵³⌉ (a power-of-two scaling, exact).
    pub fn choice01_ones(&mut self, p1: f64, n: usize, out: &mut Vec<u32>) -> anyhow::Result<()> {
        if !(0.0..=1.0).contains(&p1) {
            anyhow::bail!("choice01: probability of 1 must lie in [0, 1], got {p1}");
        }
        let p0 = 1.0 - p1;
        let cdf0 = p0 / (p0 + p1);
        let threshold = (cdf0 * 9_007_199_254_740_992.0).ceil() as u64;
        // Two outputs per draw, a block of draws at a time.
        const DRAWS: usize = 2048;
        let mut buf = [0u32; 2 * DRAWS];
        let mut j = 0;
        while j < n {
            let m = DRAWS.min(n - j);
            self.fill_u32(&mut buf[..2 * m]);
            for (k, pair) in buf[..2 * m].chunks_exact(2).enumerate() {
                let (a, b) = ((pair[0] >> 5) as u64, (pair[1] >> 6) as u64);
                if (a << 26) + b >= threshold {
                    out.push((j + k) as u32);
                }
            }
            j += m;
        }
        Ok(())
    }

    /// numpy legacy `choice([0, 1], size=n, p=[1 - p1, p1])`, one `random_sample` per draw.
    ///
    /// numpy forms cdf = cumsum(p) / sum and picks `searchsorted(cdf, u, side='right')`, so an
    /// entry is 1 iff `u >= cdf[0]`, with `cdf[0] = (1 - p1) / ((1 - p1) + p1)` in f64.
    pub fn choice01(&mut self, p1: f64, n: usize) -> anyhow::Result<Vec<u8>> {
        if !(0.0..=1.0).contains(&p1) {
            anyhow::bail!("choice01: probability of 1 must lie in [0, 1], got {p1}");
        }
        let p0 = 1.0 - p1;
        let cdf0 = p0 / (p0 + p1);
        Ok((0..n)
            .map(|_| u8::from(self.random_sample() >= cdf0))
            .collect())
    }
}

/// rand's core trait, so the generator plugs into generic code. `next_u64` is two `next_u32`
/// in rand's little-endian convention (first output = low word).
impl TryRng for Mt19937 {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(Mt19937::next_u32(self))
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        utils::next_u64_via_u32(self)
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        utils::fill_bytes_via_next_word(dst, || self.try_next_u32())
    }
}

/// `from_seed` reads a little-endian u32 and seeds as `RandomState(int)`. `seed_from_u64` is
/// overridden so that it also matches numpy: `RandomState(n)` for n < 2³², and
/// `RandomState([lo, hi])` (init_by_array) above, instead of rand's default PCG expansion.
impl SeedableRng for Mt19937 {
    type Seed = [u8; 4];

    fn from_seed(seed: [u8; 4]) -> Self {
        Mt19937::new(u32::from_le_bytes(seed))
    }

    fn seed_from_u64(state: u64) -> Self {
        match u32::try_from(state) {
            Ok(s) => Mt19937::new(s),
            Err(_) => Mt19937::from_key_array(&[state as u32, (state >> 32) as u32]),
        }
    }
}

/// The polar method's normal from its accepted (r², x): f·x with f = √(−2 ln r² / r²), in numpy's
/// expression order (so the rounding is identical).
#[inline]
pub fn polar_value(r2: f64, x: f64) -> f64 {
    let f = (-2.0 * r2.ln() / r2).sqrt();
    f * x
}

#[cfg(test)]
mod tests {
    #[test]
    fn choice01_ones_are_the_ones_of_choice01() {
        for (seed, p) in [
            (2u32, 0.035),
            (7, 0.5),
            (11, 1e-9),
            (3, 1.0),
            (5, 0.0),
            (9, 0.999999),
        ] {
            let mut a = Mt19937::new(seed);
            let mut b = Mt19937::new(seed);
            let row = a.choice01(p, 5000).unwrap();
            let mut ones = Vec::new();
            b.choice01_ones(p, 5000, &mut ones).unwrap();
            let want: Vec<u32> = (0..5000u32).filter(|&j| row[j as usize] == 1).collect();
            assert_eq!(ones, want, "seed {seed} p {p}");
            assert_eq!(a.next_u32(), b.next_u32(), "the same draws were consumed");
        }
    }

    use super::*;

    /// First outputs of mt19937ar.c after init_genrand(5489), the reference implementation's
    /// default seed (published with the algorithm).
    #[test]
    fn reference_outputs_default_seed() {
        let mut rng = Mt19937::new(5489);
        let first = [
            3_499_211_612u32,
            581_869_302,
            3_890_346_734,
            3_586_334_585,
            545_404_204,
        ];
        for &want in &first {
            assert_eq!(rng.next_u32(), want);
        }
    }

    /// The 10000th output for seed 5489 (the C++11 `std::mt19937` conformance value).
    #[test]
    fn reference_10000th_output() {
        let mut rng = Mt19937::new(5489);
        let mut last = 0;
        for _ in 0..10_000 {
            last = rng.next_u32();
        }
        assert_eq!(last, 4_123_659_995);
    }

    /// mt19937ar.out: init_by_array({0x123, 0x234, 0x345, 0x456}), first outputs.
    #[test]
    fn reference_outputs_init_by_array() {
        let mut rng = Mt19937::from_key_array(&[0x123, 0x234, 0x345, 0x456]);
        let first = [
            1_067_595_299u32,
            955_945_823,
            477_289_528,
            4_107_218_783,
            4_228_976_476,
        ];
        for &want in &first {
            assert_eq!(rng.next_u32(), want);
        }
    }

    #[test]
    fn seedable_matches_integer_seeding() {
        let mut a = Mt19937::seed_from_u64(5489);
        let mut b = Mt19937::from_seed(5489u32.to_le_bytes());
        let mut c = Mt19937::new(5489);
        for _ in 0..1000 {
            let x = c.next_u32();
            assert_eq!(Mt19937::next_u32(&mut a), x);
            assert_eq!(Mt19937::next_u32(&mut b), x);
        }
    }

    #[test]
    fn rand_trait_words_come_from_the_stream() {
        let mut via_trait = Mt19937::new(1);
        let mut direct = Mt19937::new(1);
        let lo = direct.next_u32() as u64;
        let hi = direct.next_u32() as u64;
        assert_eq!(rand::Rng::next_u64(&mut via_trait), (hi << 32) | lo);
        let mut buf = [0u8; 6];
        rand::Rng::fill_bytes(&mut via_trait, &mut buf);
        let w0 = direct.next_u32().to_le_bytes();
        let w1 = direct.next_u32().to_le_bytes();
        assert_eq!(buf, [w0[0], w0[1], w0[2], w0[3], w1[0], w1[1]]);
    }

    /// random_sample is (a>>5)·2⁻²⁶ + (b>>6)·2⁻⁵³ of two consecutive outputs.
    #[test]
    fn random_sample_uses_two_words() {
        let mut rng = Mt19937::new(5489);
        let mut raw = Mt19937::new(5489);
        for _ in 0..100 {
            let a = raw.next_u32() >> 5;
            let b = raw.next_u32() >> 6;
            let want = ((a as u64) << 26 | b as u64) as f64 / (1u64 << 53) as f64;
            let u = rng.random_sample();
            assert_eq!(u, want);
            assert!((0.0..1.0).contains(&u));
        }
    }

    /// The polar method returns f·x2, then the cached f·x1, from one pair of uniforms.
    #[test]
    fn gauss_pairs_and_cache() {
        let mut rng = Mt19937::new(7);
        let mut raw = Mt19937::new(7);
        for _ in 0..200 {
            let (x1, x2, r2) = loop {
                let x1 = 2.0 * raw.random_sample() - 1.0;
                let x2 = 2.0 * raw.random_sample() - 1.0;
                let r2 = x1 * x1 + x2 * x2;
                if r2 < 1.0 && r2 != 0.0 {
                    break (x1, x2, r2);
                }
            };
            let f = (-2.0 * r2.ln() / r2).sqrt();
            assert_eq!(rng.standard_normal(), f * x2);
            // A uniform in between must not disturb the cached value (as in numpy).
            assert_eq!(rng.uniform(-1.0, 1.0), raw.uniform(-1.0, 1.0));
            assert_eq!(rng.standard_normal(), f * x1);
        }
    }

    #[test]
    fn choice01_threshold_and_errors() {
        let mut rng = Mt19937::new(3);
        let mut raw = Mt19937::new(3);
        let draws = rng.choice01(0.25, 1000).unwrap();
        for d in draws {
            assert_eq!(d, u8::from(raw.random_sample() >= 0.75));
        }
        assert!(rng.choice01(1.5, 3).is_err());
        assert!(rng.choice01(f64::NAN, 3).is_err());
        assert_eq!(rng.choice01(0.0, 50).unwrap(), vec![0; 50]);
        assert_eq!(rng.choice01(1.0, 50).unwrap(), vec![1; 50]);
    }
}
