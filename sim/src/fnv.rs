//! FNV-1a, 64 bits (Fowler, Noll, Vo; the parameters of the IETF draft
//! `draft-eastlake-fnv`): a fast, stable hash that names data (a seed's stream, a parameter set,
//! a file), not a security hash. It is written here because its whole definition is two
//! constants and a fold, and every user needs the same bytes to give the same value on every
//! platform and Rust version, which `std`'s hashers do not promise.
//!
//! Cost: O(n) in the bytes.

const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0100_0000_01b3;

/// FNV-1a of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(OFFSET_BASIS, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_test_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
