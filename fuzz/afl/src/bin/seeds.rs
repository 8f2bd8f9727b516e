//! Writes the EXR seed corpus (not a fuzz target): three small files as camsim, a Mitsuba-style
//! writer and an f16 writer make them, the same set `tests/fuzz_parsers.rs` mutates.
//!
//!     seeds OUT_DIR

use camsim::io::{ExrHeader, SampleType, write_exr_channels_as};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).ok_or("usage: seeds OUT_DIR")?);
    std::fs::create_dir_all(&out)?;
    let (w, h) = (8usize, 5usize);
    let plane = |s: f32| (0..w * h).map(|i| s * i as f32).collect::<Vec<f32>>();
    let sets: [(&str, &[&str], SampleType); 3] = [
        (
            "camsim",
            &["R", "G", "B", "Z", "forward.u", "forward.v", "coc.px"],
            SampleType::F32,
        ),
        ("mitsuba", &["R", "G", "B", "A"], SampleType::F32),
        ("half", &["R", "G", "B"], SampleType::F16),
    ];
    for (name, channels, ty) in sets {
        let planes = channels
            .iter()
            .enumerate()
            .map(|(k, c)| (*c, plane(k as f32 + 0.5)))
            .collect();
        let path = out.join(format!("{name}.exr"));
        write_exr_channels_as(&path, w, h, planes, &ExrHeader::default(), ty)?;
    }
    Ok(())
}
