//! COCO's run-length encoding of a mask (the `segmentation` of an annotation with `counts` and
//! `size`): runs of alternating background and garment pixels, background first, over the
//! pixels in column-major order (down each column, the columns left to right). `counts` is
//! either the runs themselves (uncompressed RLE, as foldbench writes it) or COCO's compressed
//! string, as `pycocotools.mask.encode` writes it (`rleToString` in its `maskApi.c`): each run,
//! from the fourth on as the difference to the run two before, in little-endian groups of five
//! bits, `0x20` marking that a group follows and `0x10` the sign of the last one, each group
//! offset by 48 into printable ASCII.
//!
//! Cost: O(width × height) to expand, O(length of the string) to decode.

/// Why a run-length encoding is not a mask.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RleError {
    #[error("has character {character:?} at position {position}, outside COCO's alphabet")]
    BadCharacter { character: char, position: usize },
    #[error("has a run of more than 60 bits at position {position}")]
    RunTooLong { position: usize },
    #[error("ends inside a run at position {position}")]
    Truncated { position: usize },
    #[error("has run {index} of {run} pixels, outside 0 to 4294967295")]
    RunOutOfRange { index: usize, run: i64 },
    #[error("covers {covered} pixels, its size [{height}, {width}] has {pixels}")]
    Length {
        covered: u64,
        pixels: u64,
        height: u32,
        width: u32,
    },
}

/// The runs of COCO's compressed string.
pub fn decode_string(counts: &str) -> Result<Vec<u32>, RleError> {
    let bytes = counts.as_bytes();
    let mut runs: Vec<u32> = Vec::new();
    let mut p = 0;
    while p < bytes.len() {
        let (mut x, mut k) = (0i64, 0u32);
        loop {
            if k == 12 {
                return Err(RleError::RunTooLong { position: p });
            }
            let Some(&byte) = bytes.get(p) else {
                return Err(RleError::Truncated { position: p });
            };
            if !(48..48 + 64).contains(&byte) {
                return Err(RleError::BadCharacter {
                    character: char::from(byte),
                    position: p,
                });
            }
            let c = i64::from(byte - 48);
            x |= (c & 0x1f) << (5 * k);
            p += 1;
            k += 1;
            if c & 0x20 == 0 {
                if c & 0x10 != 0 {
                    x |= -1i64 << (5 * k);
                }
                break;
            }
        }
        // Each run is checked as it is decoded, so the next delta (at most 60 bits) adds to a
        // value below 2³² and the sum cannot overflow.
        if runs.len() > 2 {
            x += i64::from(runs[runs.len() - 2]);
        }
        let index = runs.len();
        runs.push(u32::try_from(x).map_err(|_| RleError::RunOutOfRange { index, run: x })?);
    }
    Ok(runs)
}

/// The row-major mask (`true` on the garment) of `runs` over an image of `[height, width]`.
pub fn expand(runs: &[u32], [height, width]: [u32; 2]) -> Result<Vec<bool>, RleError> {
    let pixels = u64::from(height) * u64::from(width);
    let covered: u64 = runs.iter().map(|&r| u64::from(r)).sum();
    if covered != pixels {
        return Err(RleError::Length {
            covered,
            pixels,
            height,
            width,
        });
    }
    let (w, h) = (width as usize, height as usize);
    let mut mask = vec![false; w * h];
    let mut k = 0usize;
    for (i, &run) in runs.iter().enumerate() {
        let garment = i % 2 == 1;
        for _ in 0..run {
            if garment {
                let (x, y) = (k / h, k % h);
                mask[y * w + x] = true;
            }
            k += 1;
        }
    }
    Ok(mask)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// COCO's `rleToString`, for the round trip.
    pub(crate) fn encode_string(runs: &[u32]) -> String {
        let mut s = String::new();
        for (i, &run) in runs.iter().enumerate() {
            let mut x = i64::from(run);
            if i > 2 {
                x -= i64::from(runs[i - 2]);
            }
            loop {
                let mut c = x & 0x1f;
                x >>= 5;
                let more = if c & 0x10 != 0 { x != -1 } else { x != 0 };
                if more {
                    c |= 0x20;
                }
                s.push(char::from(u8::try_from(c + 48).unwrap()));
                if !more {
                    break;
                }
            }
        }
        s
    }

    #[test]
    fn a_hand_encoded_string_decodes_to_its_runs() {
        // Runs 3, 40, 5: '3' (48 + 3); 40 = 0b01000 + 1·32 → groups 8 | 0x20 → 'X', 1 → '1';
        // the third run is absolute (deltas start at the fourth): 5 → '5'.
        assert_eq!(decode_string("3X15").unwrap(), vec![3, 40, 5]);
        // A fourth run of 2 after 40 is the delta −38: groups 26 (0b11010) | 0x20 → 'j',
        // then −2 as 0b11110 with the sign bit → 'N'.
        assert_eq!(decode_string("3X15jN").unwrap(), vec![3, 40, 5, 2]);
    }

    #[test]
    fn decoding_inverts_cocos_encoder_on_long_and_falling_runs() {
        let runs = vec![0, 1, 70_000, 3, 2, 900, 899, 5, 0, 12];
        assert_eq!(decode_string(&encode_string(&runs)).unwrap(), runs);
    }

    #[test]
    fn runs_expand_column_major_with_the_background_first() {
        // 2 rows × 3 columns: column 0 background, column 1 garment, column 2 top pixel only.
        let mask = expand(&[2, 3, 1], [2, 3]).unwrap();
        assert_eq!(mask, vec![false, true, true, false, true, false]);
    }

    #[test]
    fn bad_strings_and_runs_of_the_wrong_length_are_errors() {
        assert!(matches!(
            decode_string("3 4"),
            Err(RleError::BadCharacter { position: 1, .. })
        ));
        assert!(matches!(
            decode_string("3X"),
            Err(RleError::Truncated { .. })
        ));
        // A fourth run 2⁵⁴ − 1 above the second (ten full groups, then 15 << 50), and a
        // fourth run of 40 − 41 = −1 (−41 in groups 0b10111 | 0x20 → 'g', 0b11110 → 'N'): out
        // of range.
        let big = format!("3X15{}?", "o".repeat(10));
        assert!(matches!(
            decode_string(&big),
            Err(RleError::RunOutOfRange { index: 3, .. })
        ));
        assert!(matches!(
            decode_string("3X15gN"),
            Err(RleError::RunOutOfRange { index: 3, run: -1 })
        ));
        let e = expand(&[2, 3], [2, 3]).unwrap_err();
        assert_eq!(e.to_string(), "covers 5 pixels, its size [2, 3] has 6");
    }
}
