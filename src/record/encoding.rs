//! The bytes of a step line: the recorder writes them, `--verify` compares them with the
//! recorded line. Both go through a [`StepEncoder`], which remembers how recent floats were
//! written: a run repeats few of them (τ, rewards, Pr_c ½, probabilities 0, ½, 1, learnt Q
//! values), and formatting them was most of an encoding's cost.

use crate::session::StepOutcome;
use serde::Serialize;
use serde_json::ser::{CompactFormatter, Formatter};
use std::io;

/// A step event by reference: the same bytes as `encode(&Event::Step(*out))`, no copy.
#[derive(Serialize)]
#[serde(tag = "event", rename_all = "kebab-case")]
enum StepRef<'a> {
    Step(&'a StepOutcome),
}

/// Encodes step lines as serde_json does, faster. Its cache changes only the speed, never a
/// byte; each recorder and each verification holds its own.
pub struct StepEncoder {
    floats: Box<[Float; SLOTS]>,
    /// The encoding [`StepEncoder::is_encoding_of`] compares, kept for its allocation.
    encoded: Vec<u8>,
}

impl std::fmt::Debug for StepEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepEncoder").finish_non_exhaustive()
    }
}

impl Default for StepEncoder {
    fn default() -> Self {
        StepEncoder {
            floats: Box::new([Float::EMPTY; SLOTS]),
            encoded: Vec::new(),
        }
    }
}

impl StepEncoder {
    /// Append a step event as one line to `buf` (the hot path of recording).
    pub fn encode(&mut self, out: &StepOutcome, buf: &mut Vec<u8>) {
        write(&mut self.floats, &mut *buf, out).expect("steps serialize to JSON");
        buf.push(b'\n');
    }

    /// Whether `line` (without its newline) is the bytes [`StepEncoder::encode`] writes for
    /// `out`: the hot path of verification. The encoding is written whole, then compared: a
    /// comparison of each of its hundred pieces as it is produced costs more.
    pub fn is_encoding_of(&mut self, out: &StepOutcome, line: &[u8]) -> bool {
        self.encoded.clear();
        write(&mut self.floats, &mut self.encoded, out).is_ok() && self.encoded == line
    }
}

/// serde_json's compact encoding of a step event, its floats through the cache.
fn write(
    floats: &mut [Float; SLOTS],
    writer: &mut Vec<u8>,
    out: &StepOutcome,
) -> serde_json::Result<()> {
    StepRef::Step(out).serialize(&mut serde_json::Serializer::with_formatter(
        writer,
        CachedFloats { floats },
    ))
}

/// Slots in the float cache: a power of two. A run's distinct floats at a time are a few dozen.
const SLOTS: usize = 256;

/// Room for zmij's longest float, `-2.2250738585072014e-308`.
const TEXT: usize = 24;

/// One float as serde_json writes it (`len` 0: the slot is empty).
#[derive(Clone, Copy)]
struct Float {
    bits: u64,
    len: u8,
    text: [u8; TEXT],
}

impl Float {
    const EMPTY: Float = Float {
        bits: 0,
        len: 0,
        text: [0; TEXT],
    };
}

/// serde_json's compact format, with each float written from the cache: a slot is filled by
/// `CompactFormatter`'s own `write_f64`, so the bytes are its bytes.
struct CachedFloats<'a> {
    floats: &'a mut [Float; SLOTS],
}

impl Formatter for CachedFloats<'_> {
    #[inline]
    fn write_f64<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f64) -> io::Result<()> {
        let bits = value.to_bits();
        // Fibonacci hashing: the top bits of the product mix every bit of the float.
        let slot =
            (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - SLOTS.trailing_zeros())) as usize;
        let f = &mut self.floats[slot];
        if f.bits != bits || f.len == 0 {
            let mut text = &mut f.text[..];
            if CompactFormatter.write_f64(&mut text, value).is_err() {
                // Longer than a slot (not zmij's output): written as it comes, not kept.
                f.len = 0;
                return CompactFormatter.write_f64(writer, value);
            }
            let len = TEXT - text.len();
            f.bits = bits;
            f.len = len as u8;
        }
        writer.write_all(&f.text[..usize::from(f.len)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{Event, encode};
    use proptest::prelude::*;

    /// serde_json's own bytes for a float.
    fn plain(value: f64) -> Vec<u8> {
        serde_json::to_vec(&value).unwrap()
    }

    fn cached(floats: &mut [Float; SLOTS], value: f64) -> Vec<u8> {
        let mut out = Vec::new();
        value
            .serialize(&mut serde_json::Serializer::with_formatter(
                &mut out,
                CachedFloats { floats },
            ))
            .unwrap();
        out
    }

    #[test]
    fn floats_are_written_as_serde_json_writes_them_hit_or_miss() {
        let mut floats = Box::new([Float::EMPTY; SLOTS]);
        let values = [
            0.0,
            -0.0,
            0.5,
            -1.0,
            0.1 + 0.2,
            1.0 / 3.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE / 3.0,
            5e-324,
            f64::MAX,
            -f64::MAX,
            1e21,
            123_456_789.0,
            -2.2250738585072014e-308,
        ];
        // Twice: the second round reads every value from the cache.
        for _ in 0..2 {
            for v in values {
                assert_eq!(cached(&mut floats, v), plain(v), "{v:e}");
            }
        }
        // NaN and the infinities are `null`, as in serde_json.
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(cached(&mut floats, v), b"null");
        }
    }

    proptest! {
        /// Random floats (every bit pattern: subnormals, huge, both zeros), many sharing a
        /// slot, each written twice and after its neighbours.
        #[test]
        fn any_float_is_written_as_serde_json_writes_it(
            bits in prop::collection::vec(any::<u64>(), 1..600),
        ) {
            let mut floats = Box::new([Float::EMPTY; SLOTS]);
            for (i, &b) in bits.iter().enumerate() {
                for v in [f64::from_bits(b), f64::from_bits(bits[i / 2])] {
                    prop_assert_eq!(cached(&mut floats, v), plain(v), "{:e}", v);
                }
            }
        }
    }

    #[test]
    fn a_step_encodes_as_its_event_and_only_its_encoding_matches() {
        use crate::learner::Algorithm;
        use crate::profile::Profile;
        use crate::session::{Session, SessionConfig};
        for (profile, algorithm) in [
            (Profile::paper(), Algorithm::BestAction),
            (Profile::paper(), Algorithm::Similarity),
            (Profile::seed_code(), Algorithm::Similarity),
            (Profile::seed_code(), Algorithm::QLearning),
        ] {
            let mut config = SessionConfig::new(profile, algorithm);
            config.episodes = 20;
            let mut s = Session::new(config).unwrap();
            let mut encoder = StepEncoder::default();
            while let Some(out) = s.step().copied() {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                encode(&Event::Step(out), &mut a);
                encoder.encode(&out, &mut b);
                assert_eq!(a, b);
                let line = &a[..a.len() - 1];
                assert!(encoder.is_encoding_of(&out, line));
                // One byte off, one byte short, one byte more: not the encoding.
                let mut changed = line.to_vec();
                changed[line.len() / 2] ^= 1;
                assert!(!encoder.is_encoding_of(&out, &changed));
                assert!(!encoder.is_encoding_of(&out, &line[..line.len() - 1]));
                assert!(!encoder.is_encoding_of(&out, &a));
            }
        }
    }
}
