//! The bit-exact primitives that `cinet-lda` and `cinet-nn` both need and
//! neither may take from the other: one SplitMix64 step (seed expansion and
//! seed derivation) and FNV-1a 64 (file checksums). Written out, not taken
//! from a crate, so that a dependency's change can never alter a seeded
//! result or a stored checksum. Beside them, [`save`]: the one atomic file
//! writer every save of every crate goes through. Nothing else belongs here.
#![deny(missing_docs)]

pub mod save;

/// One SplitMix64 step (Steele, Lea and Flood 2014): advances `state` and
/// returns the next 64 bits. The standard way to expand a seed, and a good
/// hash for deriving independent seeds.
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// FNV-1a, 64 bits, over `bytes`: enough to catch truncation and bit rot,
/// not an adversary.
pub fn fnv1a<'a>(bytes: impl IntoIterator<Item = &'a u8>) -> u64 {
    bytes
        .into_iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, &x| (h ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // FNV-1a 64 of "" and "a", from the reference tables.
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        // SplitMix64 from state 0: the first output of the reference implementation.
        let mut s = 0;
        assert_eq!(splitmix64(&mut s), 0xe220_a839_7b1d_cdaf);
    }
}
