//! Seeded, named random streams. Each run owns one generator per purpose, derived from the
//! master seed, the run index and the stream's name, so a stream's draws never depend on how
//! often another stream was used, on thread scheduling, or on the machine.

use rand::Rng;
use rand_pcg::Pcg64Mcg;

/// The purposes that draw random numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Sampling the action, or breaking argmax ties.
    Policy = 1,
    /// The AMPS explore/exploit coin.
    Coin = 2,
    /// The `seed-code` ε draw.
    Explore = 3,
    /// The noisy oracle's flips.
    Teacher = 4,
    /// Per-step attention schedules.
    Attention = 5,
    /// Simulated arm faults.
    Faults = 6,
    /// Bootstrap resamples in the statistics.
    Bootstrap = 7,
    /// The simulated human teacher: what it labels, its delays, its lapses.
    Human = 8,
    /// A simulated study participant's distractor tasks: their numbers, answer times and
    /// mistakes (`study simulate`).
    Distractor = 9,
}

/// SplitMix64: a fixed, well-mixed map from (seed, run, stream) to generator state.
fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The 64-bit seed of one stream of one run.
pub fn stream_seed(seed: u64, run: u64, stream: Stream) -> u64 {
    splitmix(splitmix(splitmix(seed) ^ run) ^ stream as u64)
}

/// One named stream.
#[derive(Debug, Clone)]
pub struct StreamRng(Pcg64Mcg);

impl StreamRng {
    pub fn new(seed: u64, run: u64, stream: Stream) -> Self {
        let s = stream_seed(seed, run, stream);
        let state =
            (u128::from(splitmix(s)) << 64) | u128::from(splitmix(s ^ 0xA5A5_A5A5_A5A5_A5A5));
        StreamRng(Pcg64Mcg::new(state))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        to_uniform(self.next_u64())
    }

    /// The next four draws, without taking them: [`StreamRng::take`] then takes as many as
    /// were used. The generator is a multiplicative congruential one, so the `k`-th state
    /// ahead is the state times the multiplier's `k`-th power, and the draws come from four
    /// independent products rather than a chain of them (a simulated human makes four draws
    /// a labelled step; docs/performance.md row 21 gives what that saved, which is small).
    #[inline]
    pub fn ahead(&self) -> Ahead {
        let state = self.0.state();
        let states = PCG_POWERS.map(|power| state.wrapping_mul(power));
        Ahead {
            draws: states.map(pcg_output),
            states,
        }
    }

    /// Take the first `used` (0 to 4) of the draws [`StreamRng::ahead`] looked at, as if each
    /// had been drawn.
    #[inline]
    pub fn take(&mut self, ahead: &Ahead, used: usize) {
        if let Some(k) = used.checked_sub(1) {
            self.0 = Pcg64Mcg::new(ahead.states[k]);
        }
    }

    /// A fair coin.
    pub fn coin(&mut self) -> bool {
        self.next_u64() >> 63 == 1
    }

    /// Uniform in `0..n` (multiply-shift: the bias is below n·2⁻⁶⁴).
    pub fn below(&mut self, n: u32) -> u32 {
        ((u128::from(self.next_u64()) * u128::from(n)) >> 64) as u32
    }
}

/// [`StreamRng::uniform`]'s map from a draw.
#[inline]
fn to_uniform(draw: u64) -> f64 {
    (draw >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The `t` for which a draw's uniform is below `p` (in [0, 1]) exactly when `draw >> 11 < t`,
/// so a test that runs at every step needs no conversion: the uniform is the top 53 bits
/// times 2⁻⁵³, exactly, so it is below `p` when those bits are below `p·2⁵³` (exact too, a
/// power of two's multiple), that is below its ceiling.
pub fn uniform_threshold(p: f64) -> u64 {
    (p * (1u64 << 53) as f64).ceil() as u64
}

/// A stream's next four draws, looked at ahead ([`StreamRng::ahead`]).
#[derive(Debug, Clone, Copy)]
pub struct Ahead {
    pub draws: [u64; 4],
    /// The stream's state after each draw.
    states: [u128; 4],
}

/// PCG64-MCG's multiplier (`Mcg128Xsl64`, O'Neill's 128-bit MCG multiplier) and its first
/// four powers: the generator's `k`-th state ahead is its state times `PCG_POWERS[k − 1]`.
const PCG_MULTIPLIER: u128 = 0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645;
const PCG_POWERS: [u128; 4] = {
    let m = PCG_MULTIPLIER;
    let m2 = m.wrapping_mul(m);
    [m, m2, m2.wrapping_mul(m), m2.wrapping_mul(m2)]
};

/// PCG's XSL RR output of a 128-bit state, as `Mcg128Xsl64` gives it.
#[inline]
fn pcg_output(state: u128) -> u64 {
    let rot = (state >> 122) as u32;
    (((state >> 64) as u64) ^ (state as u64)).rotate_right(rot)
}

/// The streams one learning run owns.
#[derive(Debug, Clone)]
pub struct RunStreams {
    pub policy: StreamRng,
    pub coin: StreamRng,
    pub explore: StreamRng,
    pub teacher: StreamRng,
    pub attention: StreamRng,
}

impl RunStreams {
    pub fn new(seed: u64, run: u64) -> Self {
        RunStreams {
            policy: StreamRng::new(seed, run, Stream::Policy),
            coin: StreamRng::new(seed, run, Stream::Coin),
            explore: StreamRng::new(seed, run, Stream::Explore),
            teacher: StreamRng::new(seed, run, Stream::Teacher),
            attention: StreamRng::new(seed, run, Stream::Attention),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PINNED_DRAWS: [u64; 2] = [7_561_954_754_091_690_188, 6_291_157_548_019_977_793];
    const PINNED_SEED: u64 = 668_567_293_345_086_073;

    #[test]
    fn streams_are_reproducible_and_independent() {
        let mut a = StreamRng::new(7, 0, Stream::Policy);
        let mut b = StreamRng::new(7, 0, Stream::Policy);
        let mut c = StreamRng::new(7, 0, Stream::Coin);
        let mut d = StreamRng::new(7, 1, Stream::Policy);
        let xa: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..4).map(|_| b.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa[0], c.next_u64());
        assert_ne!(xa[0], d.next_u64());
    }

    /// Pin the generator: a session recorded by an older build must still verify, so the
    /// seeding and the draws may never change silently.
    #[test]
    fn first_draws_are_pinned() {
        let mut r = StreamRng::new(0, 0, Stream::Policy);
        let draws = [r.next_u64(), r.next_u64()];
        assert_eq!(draws, PINNED_DRAWS);
        assert_eq!(stream_seed(7, 3, Stream::Coin), PINNED_SEED);
    }

    #[test]
    fn draws_looked_at_ahead_are_the_streams_next_draws() {
        // Against the crate's own generator stepped one draw at a time, taking 0 to 4 of
        // them: recorded runs' bytes depend on every draw.
        for used in 0..=4 {
            let mut looked = StreamRng::new(5, 2, Stream::Human);
            looked.next_u64();
            let mut stepped = looked.clone();
            let ahead = looked.ahead();
            let draws: [u64; 4] = std::array::from_fn({
                let mut s = stepped.clone();
                move |_| s.next_u64()
            });
            assert_eq!(ahead.draws, draws);
            looked.take(&ahead, used);
            for _ in 0..used {
                stepped.next_u64();
            }
            let after: [u64; 3] = std::array::from_fn(|_| looked.next_u64());
            let expected: [u64; 3] = std::array::from_fn(|_| stepped.next_u64());
            assert_eq!(after, expected, "after taking {used}");
        }
    }

    #[test]
    fn a_threshold_on_the_draw_tests_as_the_uniform_does() {
        // At the probabilities people set, at the edges, and at the draws either side of
        // each threshold, where a rounding would show.
        let mut rng = StreamRng::new(11, 0, Stream::Human);
        let (third, under_one, tiny) = (1.0 / 3.0, 1.0 - f64::EPSILON / 2.0, f64::from_bits(1));
        for p in [0.0, 1.0, 0.5, 0.6, 0.9, 0.1, third, under_one, tiny] {
            let t = uniform_threshold(p);
            let mut draws: Vec<u64> = (0..10_000).map(|_| rng.next_u64()).collect();
            for edge in [t.saturating_sub(1), t, t + 1] {
                let base = edge.min((1 << 53) - 1) << 11;
                draws.extend([base, base | 0x7ff]);
            }
            for d in draws {
                assert_eq!(to_uniform(d) < p, d >> 11 < t, "p {p}, draw {d:#x}");
            }
        }
        assert_eq!(uniform_threshold(1.0), 1 << 53, "every draw is below 1");
        assert_eq!(uniform_threshold(0.0), 0, "none is below 0");
    }

    #[test]
    fn below_covers_its_range_evenly() {
        let mut r = StreamRng::new(3, 0, Stream::Policy);
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            counts[r.below(3) as usize] += 1;
        }
        assert!(
            counts.iter().all(|&c| (9_500..10_500).contains(&c)),
            "{counts:?}"
        );
    }
}
