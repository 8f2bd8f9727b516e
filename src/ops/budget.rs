//! Budgets: requests refused before anything is allocated, because the ranges of their fields
//! alone (16384 × 16384 px at 2²⁰ spp) would allow hours of work or more memory than a machine
//! has. Peak memory was measured with `/usr/bin/time -v` (README, "Limits").

use super::ParamError;

/// The most camera samples (width × height × spp) a render takes without `allow_large`: 2³²,
/// minutes on a few cores.
pub const MAX_CAMERA_SAMPLES: u64 = 1 << 32;
/// The most pixels a render holds without `allow_large`: 2²⁶ (8192 × 8192). A render peaks at
/// about 110 bytes a pixel (measured: 450 MB at 2048 × 2048), so about 7.4 GB here.
pub const MAX_RENDER_PIXELS: u64 = 1 << 26;
/// The most pixels an oracle image (and so a judged image) holds without `allow_large`: 2²⁴
/// (4096 × 4096). The oracle peaks at about 300 bytes a pixel (measured: 1.25 GB at
/// 2048 × 2048 on `oracle_occlusion`), so about 5 GB here.
pub const MAX_ORACLE_PIXELS: u64 = 1 << 24;
/// The most exact pinhole pixels (width × height × passes or frames) `post accumulate` and
/// `post taa` compute without `allow_large`: 2³⁰. One takes about 2 µs (measured: 8 × 6 px ×
/// 16 385 passes in 1.7 s), so about 40 CPU-minutes here; before, 65 536 passes of a 16384² scene
/// were accepted (2⁴⁴ pixels, months).
pub const MAX_EXACT_FRAME_PIXELS: u64 = 1 << 30;

/// Refuse a render of `width × height` px at `spp` over [`MAX_CAMERA_SAMPLES`] or
/// [`MAX_RENDER_PIXELS`], unless `allow_large`.
pub fn check_render_budget(
    width: u32,
    height: u32,
    spp: u32,
    allow_large: bool,
) -> Result<(), ParamError> {
    let pixels = u64::from(width) * u64::from(height);
    let samples = pixels * u64::from(spp);
    if allow_large {
        return Ok(());
    }
    if pixels > MAX_RENDER_PIXELS {
        return Err(over(
            format!("{MAX_RENDER_PIXELS} px (MAX_RENDER_PIXELS, ~110 B of memory a pixel)"),
            format!("{width} x {height} = {pixels} px"),
        ));
    }
    if samples > MAX_CAMERA_SAMPLES {
        return Err(over(
            format!("{MAX_CAMERA_SAMPLES} camera samples (MAX_CAMERA_SAMPLES)"),
            format!("{width} x {height} px x {spp} spp = {samples} camera samples"),
        ));
    }
    Ok(())
}

/// Refuse an oracle image of `width × height` px over [`MAX_ORACLE_PIXELS`], unless
/// `allow_large`.
pub fn check_oracle_budget(width: u32, height: u32, allow_large: bool) -> Result<(), ParamError> {
    let pixels = u64::from(width) * u64::from(height);
    if allow_large || pixels <= MAX_ORACLE_PIXELS {
        return Ok(());
    }
    Err(over(
        format!("{MAX_ORACLE_PIXELS} px (MAX_ORACLE_PIXELS, ~300 B of oracle memory a pixel)"),
        format!("{width} x {height} = {pixels} px"),
    ))
}

/// Refuse `frames` exact pinhole frames of `width × height` px (`post accumulate`, `post taa`)
/// over [`MAX_ORACLE_PIXELS`] a frame or [`MAX_EXACT_FRAME_PIXELS`] in all, unless `allow_large`.
pub fn check_exact_frames_budget(
    width: u32,
    height: u32,
    frames: u32,
    allow_large: bool,
) -> Result<(), ParamError> {
    let pixels = u64::from(width) * u64::from(height);
    let total = pixels * u64::from(frames);
    if allow_large {
        return Ok(());
    }
    check_oracle_budget(width, height, false)?;
    if total <= MAX_EXACT_FRAME_PIXELS {
        return Ok(());
    }
    Err(ParamError::new(
        "allow_large",
        format!(
            "set to go over {MAX_EXACT_FRAME_PIXELS} exact pixels (MAX_EXACT_FRAME_PIXELS); \
             or lower the resolution or the passes or frames"
        ),
        format!("{width} x {height} px x {frames} = {total} exact pixels"),
    ))
}

fn over(limit: String, got: String) -> ParamError {
    ParamError::new(
        "allow_large",
        format!("set to go over {limit}; or lower the resolution or spp"),
        got,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_refuse_just_over_the_limit_and_allow_large_lifts_them() {
        assert!(check_render_budget(8192, 8192, 64, false).is_ok());
        let e = check_render_budget(8192, 8193, 1, false).unwrap_err();
        assert_eq!(e.field, "allow_large");
        assert!(e.flag_message().contains("MAX_RENDER_PIXELS"), "{e}");
        let e = check_render_budget(4096, 4096, 257, false).unwrap_err();
        assert!(e.to_string().contains("MAX_CAMERA_SAMPLES"), "{e}");
        assert!(check_render_budget(4096, 4096, 256, false).is_ok());
        assert!(check_render_budget(16384, 16384, 1 << 20, true).is_ok());
        assert!(check_oracle_budget(4096, 4096, false).is_ok());
        assert!(check_oracle_budget(4097, 4096, false).is_err());
        assert!(check_oracle_budget(16384, 16384, true).is_ok());
        assert!(check_exact_frames_budget(1024, 1024, 1024, false).is_ok());
        let e = check_exact_frames_budget(1024, 1024, 1025, false).unwrap_err();
        assert!(e.flag_message().contains("MAX_EXACT_FRAME_PIXELS"), "{e}");
        let e = check_exact_frames_budget(4097, 4096, 1, false).unwrap_err();
        assert!(e.flag_message().contains("MAX_ORACLE_PIXELS"), "{e}");
        assert!(check_exact_frames_budget(16384, 16384, 65536, true).is_ok());
    }
}
