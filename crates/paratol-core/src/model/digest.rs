//! SHA-256 (FIPS 180-4, the `sha2` crate), for the input hash of a design and the id of a batch (one
//! digest for both, [`crate::model::design::DesignSpec::input_hash`] and the batch rows): a
//! content hash that is the same on every machine and every run, so `--resume` and
//! `merge` can compare what they find with what they would compute.

use sha2::{Digest, Sha256};

/// 32 digest bytes as 64 lowercase hex digits.
fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut s = String::with_capacity(2 * bytes.len());
    for b in bytes {
        s.push(DIGITS[usize::from(b >> 4)] as char);
        s.push(DIGITS[usize::from(b & 15)] as char);
    }
    s
}

/// The SHA-256 digest of `data`, as 64 lowercase hex digits.
pub fn sha256_hex(data: &[u8]) -> String {
    hex(&Sha256::digest(data))
}

/// Hash of several parts, each length-prefixed so that no two different lists give the
/// same byte stream.
pub fn hash_parts(parts: &[&[u8]]) -> String {
    let mut h = Parts::default();
    for p in parts {
        h.part(p);
    }
    h.hex()
}

/// [`hash_parts`] fed one part at a time (a batch id over 100 000 designs is hashed
/// without holding every part).
#[derive(Default)]
pub struct Parts(Sha256);

impl Parts {
    /// Append one length-prefixed part.
    pub fn part(&mut self, p: &[u8]) {
        self.0.update((p.len() as u64).to_le_bytes());
        self.0.update(p);
    }

    /// The digest of the parts so far, as 64 lowercase hex digits.
    pub fn hex(self) -> String {
        hex(&self.0.finalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fips_test_vectors() {
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        // Two blocks (56 bytes: the length no longer fits in the first).
        assert_eq!(
            sha256_hex(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
        assert_ne!(hash_parts(&[b"ab", b"c"]), hash_parts(&[b"a", b"bc"]));
        // The length prefixes, little-endian u64, then the bytes.
        let mut stream = Vec::new();
        for p in [&b"ab"[..], b"c"] {
            stream.extend_from_slice(&(p.len() as u64).to_le_bytes());
            stream.extend_from_slice(p);
        }
        assert_eq!(hash_parts(&[b"ab", b"c"]), sha256_hex(&stream));
    }
}
