//! Content hashes: the sidecar's scene hash, the stored references' and datasets' manifests.

use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::Path;

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// What the scene hash (`scene_sha256` in sidecars, oracle EXRs and dataset items) is, for messages
/// and docs: the file parsed and re-serialized as compact JSON, so it is not `sha256sum FILE`.
pub(crate) const SCENE_HASH_NAME: &str = "SHA-256 of the scene's canonical JSON";

/// SHA-256 of `bytes`, as 64 lowercase hex digits.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// SHA-256 (64 lowercase hex digits) and size in bytes of the file at `path`, read in 64 KiB
/// blocks (large dataset files are never held in memory).
pub fn sha256_file(path: &Path) -> std::io::Result<(String, u64)> {
    let mut file = std::fs::File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut size = 0u64;
    loop {
        let n = file.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
        size += n as u64;
    }
    Ok((hex(&hasher.finalize()), size))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_digests() {
        // FIPS 180-2 test vectors.
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn file_digest_streams_to_the_same_value() {
        let bytes: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
        let path = std::env::temp_dir().join(format!("camsim-digest-{}", std::process::id()));
        std::fs::write(&path, &bytes).unwrap();
        let (hash, size) = sha256_file(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!((hash, size), (sha256_hex(&bytes), 200_000));
    }
}
