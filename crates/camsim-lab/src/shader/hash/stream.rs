//! The byte stream a third-party battery (Debian's `dieharder`, `-g 200` raw input) reads.
//!
//! Order: the way film grain consumes a hash, raster over a `width × height` frame (x fastest),
//! then the next frame. Each key contributes the 24 bits that reach the float, as three bytes,
//! most significant first: the same treatment for integer and float hashes, since a shader never
//! sees more than those bits. `dieharder` reads the bytes as a stream of 32-bit words.

use super::quality::UnitField;
use std::io::{self, Write};

/// Key order of the stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamLayout {
    /// Pixels per row, ≥ 1.
    pub width: u32,
    /// Rows per frame, ≥ 1.
    pub height: u32,
    /// First frame.
    pub first_frame: u32,
}

impl Default for StreamLayout {
    /// A 1920 × 1080 frame sequence from frame 0.
    fn default() -> Self {
        Self {
            width: 1920,
            height: 1080,
            first_frame: 0,
        }
    }
}

/// The 3-byte big-endian encoding of key `i`'s 24 output bits.
#[must_use]
pub fn key_bytes(f: &dyn UnitField, layout: StreamLayout, i: u64) -> [u8; 3] {
    let per_frame = u64::from(layout.width) * u64::from(layout.height);
    let frame = layout.first_frame.wrapping_add((i / per_frame) as u32);
    let rem = i % per_frame;
    let x = (rem % u64::from(layout.width)) as u32;
    let y = (rem / u64::from(layout.width)) as u32;
    let b = (f.unit([x, y, frame]) * 16_777_216.0) as u32;
    [(b >> 16) as u8, (b >> 8) as u8, b as u8]
}

/// Write the stream for keys `0..` until `max_bytes` bytes (rounded down to whole keys; `None` =
/// until the reader closes the pipe). A broken pipe ends the stream without error.
pub fn write_stream(
    f: &dyn UnitField,
    layout: StreamLayout,
    max_bytes: Option<u64>,
    out: &mut dyn Write,
) -> io::Result<u64> {
    const CHUNK_KEYS: u64 = 1 << 16;
    let limit_keys = max_bytes.map(|b| b / 3);
    let mut buf = Vec::with_capacity(3 * CHUNK_KEYS as usize);
    let mut key = 0u64;
    loop {
        let end = limit_keys.map_or(key + CHUNK_KEYS, |l| l.min(key + CHUNK_KEYS));
        if end <= key {
            break;
        }
        buf.clear();
        for i in key..end {
            buf.extend_from_slice(&key_bytes(f, layout, i));
        }
        match out.write_all(&buf) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => return Ok(key * 3),
            Err(e) => return Err(e),
        }
        key = end;
    }
    out.flush()?;
    Ok(key * 3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::hash::HashKind;

    #[test]
    fn stream_is_the_24_bit_outputs_in_raster_then_frame_order() {
        let layout = StreamLayout {
            width: 3,
            height: 2,
            first_frame: 7,
        };
        let mut out = Vec::new();
        let n = write_stream(&HashKind::Pcg3d, layout, Some(3 * 8), &mut out).unwrap();
        assert_eq!(n, 24);
        assert_eq!(out.len(), 24);
        // Key 4 = (x 1, y 1, frame 7); key 6 = (0, 0, frame 8).
        let b = |x: u32, y: u32, f: u32| {
            let v = HashKind::Pcg3d.bits24([x, y, f]);
            [(v >> 16) as u8, (v >> 8) as u8, v as u8]
        };
        assert_eq!(out[12..15], b(1, 1, 7));
        assert_eq!(out[18..21], b(0, 0, 8));
    }
}
