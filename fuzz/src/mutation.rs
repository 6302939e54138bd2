//! Byte-level mutations, as in AFL's havoc stage and libFuzzer's default mutators (Zalewski,
//! "american fuzzy lop" technical details, 2014; Serebryany, "libFuzzer", LLVM 2015): a case is
//! a corpus entry with a stack of 1–16 random edits (bit flips, byte sets, runs inserted,
//! deleted or duplicated, interesting integers as binary or as text, dictionary tokens, splices
//! from another entry); for PNG input the chunk CRCs are then fixed with probability ½, so the
//! edits reach the decoder behind the checksums.
//!
//! Deterministic: every choice comes from the caller's ChaCha8 generator. Cost: O(stack × L)
//! for an input of L bytes (an insertion moves the tail); the result is capped at `max_len`.

use rand::Rng;
use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;

/// Integers at the edges of the common widths, the values that break length and size
/// arithmetic.
const INTERESTING: [i64; 22] = [
    0,
    1,
    -1,
    2,
    3,
    7,
    8,
    16,
    64,
    100,
    127,
    128,
    255,
    256,
    1024,
    4096,
    32767,
    65535,
    65536,
    i32::MAX as i64,
    u32::MAX as i64,
    i64::MAX,
];

/// Interesting numbers as text: JSON and TOML edges (overflow, subnormals, signs, exponents).
const INTERESTING_TEXT: [&str; 18] = [
    "0",
    "-0",
    "-1",
    "1e308",
    "1e309",
    "-1e309",
    "4.9e-324",
    "1e-400",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "4294967296",
    "100000",
    "100001",
    "0.5",
    "1.0000000000000002",
    "99999999999999999999999999999",
];

/// The PNG signature.
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// Replaces `input` by a mutation of itself, at most `max_len` bytes long.
pub fn mutate(
    rng: &mut ChaCha8Rng,
    input: &mut Vec<u8>,
    corpus: &[Vec<u8>],
    dictionary: &[&str],
    max_len: usize,
) {
    let stack = 1 << rng.random_range(0..5);
    for _ in 0..rng.random_range(1..=stack) {
        mutate_once(rng, input, corpus, dictionary);
    }
    input.truncate(max_len);
    if input.starts_with(&PNG_SIGNATURE) && rng.random_bool(0.5) {
        fix_png_crcs(input);
    }
}

/// A random position in `0..len` (0 when empty).
fn position(rng: &mut ChaCha8Rng, len: usize) -> usize {
    if len == 0 {
        0
    } else {
        rng.random_range(0..len)
    }
}

/// A run length, mostly short: 1–4 half the time, else up to 64, capped at `limit` (≥ 1).
fn run_length(rng: &mut ChaCha8Rng, limit: usize) -> usize {
    let n = if rng.random_bool(0.5) {
        rng.random_range(1..=4)
    } else {
        rng.random_range(1..=64)
    };
    n.min(limit.max(1))
}

fn mutate_once(rng: &mut ChaCha8Rng, input: &mut Vec<u8>, corpus: &[Vec<u8>], dictionary: &[&str]) {
    let len = input.len();
    match rng.random_range(0..11) {
        // A bit flip.
        0 if len > 0 => {
            let i = position(rng, len);
            input[i] ^= 1 << rng.random_range(0..8);
        }
        // A byte set to a random value.
        1 if len > 0 => {
            let i = position(rng, len);
            input[i] = rng.random();
        }
        // A run of random bytes inserted.
        2 => {
            let at = position(rng, len + 1);
            let n = run_length(rng, 64);
            let bytes: Vec<u8> = (0..n).map(|_| rng.random()).collect();
            input.splice(at..at, bytes);
        }
        // A run deleted.
        3 if len > 0 => {
            let at = position(rng, len);
            let n = run_length(rng, len - at);
            input.drain(at..at + n);
        }
        // A run duplicated in place, or a byte repeated.
        4 if len > 0 => {
            let at = position(rng, len);
            let n = run_length(rng, len - at);
            let copies = rng.random_range(1..=4);
            let run = input[at..at + n].repeat(copies);
            input.splice(at..at, run);
        }
        // An interesting integer over 1, 2, 4 or 8 bytes, either endianness.
        5 if len > 0 => {
            let width = 1usize << rng.random_range(0..4);
            let v = *INTERESTING.choose(rng).expect("non-empty");
            let v = if rng.random_bool(0.2) {
                v.wrapping_neg()
            } else {
                v
            };
            let bytes = if rng.random_bool(0.5) {
                v.to_le_bytes()[..width].to_vec()
            } else {
                v.to_be_bytes()[8 - width..].to_vec()
            };
            let at = position(rng, len);
            let end = (at + width).min(len);
            input.splice(at..end, bytes);
        }
        // A run of digits replaced by an interesting number as text.
        6 => {
            let text = INTERESTING_TEXT.choose(rng).expect("non-empty").as_bytes();
            match digit_run(input, position(rng, len)) {
                Some((start, end)) => drop(input.splice(start..end, text.iter().copied())),
                None => drop(input.splice(len..len, text.iter().copied())),
            }
        }
        // A dictionary token inserted or written over.
        7 | 8 if !dictionary.is_empty() => {
            let token = dictionary.choose(rng).expect("non-empty").as_bytes();
            let at = position(rng, len + 1);
            let end = if rng.random_bool(0.5) {
                at
            } else {
                (at + token.len()).min(len)
            };
            input.splice(at..end, token.iter().copied());
        }
        // A run of another corpus entry spliced in, or this entry's head on its tail.
        9 | 10 if !corpus.is_empty() => {
            let other = corpus.choose(rng).expect("non-empty");
            if other.is_empty() {
                return;
            }
            let from = position(rng, other.len());
            if rng.random_bool(0.5) {
                let n = run_length(rng, other.len() - from).max(rng.random_range(1..=8));
                let n = n.min(other.len() - from);
                let at = position(rng, len + 1);
                input.splice(at..at, other[from..from + n].iter().copied());
            } else {
                let cut = position(rng, len + 1);
                input.truncate(cut);
                input.extend_from_slice(&other[from..]);
            }
        }
        // The choice needs a non-empty input, dictionary or corpus: a byte appended instead.
        _ => input.push(rng.random()),
    }
}

/// The run of ASCII digits (with a leading '-') at or after `from`, if any.
fn digit_run(input: &[u8], from: usize) -> Option<(usize, usize)> {
    let start = from + input.get(from..)?.iter().position(u8::is_ascii_digit)?;
    let start = if start > 0 && input[start - 1] == b'-' {
        start - 1
    } else {
        start
    };
    let end = input[start + 1..]
        .iter()
        .position(|b| !b.is_ascii_digit())
        .map_or(input.len(), |n| start + 1 + n);
    Some((start, end))
}

/// Recomputes the CRC of every complete PNG chunk (CRC-32 of the type and data, as the PNG
/// specification, Sec. 5.3, defines it).
pub fn fix_png_crcs(png: &mut [u8]) {
    let mut at = PNG_SIGNATURE.len();
    while at + 12 <= png.len() {
        let data_len = u32::from_be_bytes(png[at..at + 4].try_into().expect("4 bytes")) as usize;
        let Some(crc_at) = (at + 8).checked_add(data_len) else {
            return;
        };
        if crc_at + 4 > png.len() {
            return;
        }
        let crc = crc32fast::hash(&png[at + 4..crc_at]);
        png[crc_at..crc_at + 4].copy_from_slice(&crc.to_be_bytes());
        at = crc_at + 4;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_same_seed_gives_the_same_mutations_and_lengths_stay_capped() {
        let corpus = vec![b"{\"a\": 12, \"b\": [1, 2]}".to_vec(), vec![0u8; 100]];
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..500)
                .map(|i| {
                    let mut input = corpus[i % 2].clone();
                    mutate(&mut rng, &mut input, &corpus, &["null", "\"key\""], 128);
                    input
                })
                .collect::<Vec<_>>()
        };
        let a = run(1);
        assert_eq!(a, run(1));
        assert_ne!(a, run(2));
        assert!(a.iter().all(|m| m.len() <= 128));
        // Most cases differ from their entry.
        let changed = a
            .iter()
            .enumerate()
            .filter(|(i, m)| **m != corpus[i % 2])
            .count();
        assert!(changed > 400, "{changed} of 500 changed");
    }

    #[test]
    fn a_digit_run_takes_its_sign_and_stops_at_the_first_non_digit() {
        assert_eq!(digit_run(b"x: -123, y", 0), Some((3, 7)));
        assert_eq!(digit_run(b"x: -123, y", 8), None);
        assert_eq!(digit_run(b"42", 1), Some((1, 2)));
    }

    #[test]
    fn fixed_crcs_make_a_mutated_png_chunk_valid_again() {
        let image = image::DynamicImage::ImageLuma8(image::GrayImage::new(4, 4));
        let mut png = harness::files::png_bytes(&image).unwrap();
        // IHDR's bit depth 8 → 16 (byte 24): a valid header with a wrong checksum.
        png[24] = 16;
        assert!(image::load_from_memory(&png).is_err());
        fix_png_crcs(&mut png);
        let header = image::ImageReader::new(std::io::Cursor::new(&png))
            .with_guessed_format()
            .unwrap()
            .into_dimensions();
        assert_eq!(header.unwrap(), (4, 4));
    }
}
