//! The three files a render leaves (`camsim render`, `camsim bench`): the EXR, its PNG preview and
//! the JSON sidecar, byte for byte what [`write_exr`](super::write_exr),
//! [`write_png_preview`](super::write_png_preview) and [`write_sidecar`](super::write_sidecar)
//! write one after another. The two images are encoded at once (the PNG on a thread of its own
//! beside the EXR's compressor threads), then the files are written atomically in that order, so
//! a refused or failed write leaves the later ones untouched, as when they were written one by one.

use super::IoError;
use super::atomic::write_bytes_atomic;
use super::exr_io::exr_bytes;
use super::png_io::png_preview_bytes;
use super::sidecar::{Sidecar, write_sidecar};
use crate::image::Image;
use std::path::Path;

/// Where a render's three files go.
#[derive(Debug, Clone, Copy)]
pub struct RenderOutputs<'a> {
    /// The OpenEXR image.
    pub exr: &'a Path,
    /// The 8-bit sRGB preview.
    pub png: &'a Path,
    /// The JSON sidecar.
    pub sidecar: &'a Path,
}

/// Write `image` to `to.exr` and `to.png` and `sidecar` to `to.sidecar`: byte for byte what
/// [`write_exr`](super::write_exr), [`write_png_preview`](super::write_png_preview) and
/// [`write_sidecar`] write, the two images encoded at once, then the three files written
/// atomically in that order (a refused write leaves the later files untouched).
pub fn write_render_outputs(
    to: RenderOutputs<'_>,
    image: &Image,
    sidecar: &Sidecar,
) -> Result<(), IoError> {
    let (exr, png) = std::thread::scope(|s| {
        let png = s.spawn(|| png_preview_bytes(to.png, image));
        let exr = exr_bytes(to.exr, image);
        let png = png
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (exr, png)
    });
    write_bytes_atomic(to.exr, &exr?)?;
    write_bytes_atomic(to.png, &png?)?;
    write_sidecar(to.sidecar, sidecar)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::ImageMeta;
    use crate::io::{write_exr, write_png_preview};
    use crate::scene::SamplerKind;

    fn image() -> Image {
        let (w, h) = (37u32, 21u32);
        let n = (w * h) as usize;
        let f = |k: usize, c: usize| ((k * 7919 + c * 104_729) % 1000) as f32 / 700.0 - 0.1;
        Image {
            width: w,
            height: h,
            rgb: (0..n).map(|k| [f(k, 0), f(k, 1), f(k, 2)]).collect(),
            variance_of_mean: (0..n).map(|k| [f(k, 3) * 1e-3; 3]).collect(),
            depth_z_m: (0..n).map(|k| f(k, 4) + 2.0).collect(),
            distance_m: (0..n).map(|k| f(k, 5) + 2.0).collect(),
            motion_u_px: vec![0.0; n],
            motion_v_px: vec![0.5; n],
            coc_px: (0..n).map(|k| f(k, 6)).collect(),
            coc_rgb_px: None,
            meta: ImageMeta {
                spp: 4,
                seed: 7,
                sampler: SamplerKind::Sobol,
                focus_distance_m: 2.0,
                f_number: 2.8,
                exposure_s: 0.01,
                focal_length_m: 0.05,
                render_time_s: 0.25,
            },
        }
    }

    /// The files are byte for byte the ones the one-by-one writers give. Power twin: another
    /// image's bytes differ.
    #[test]
    fn outputs_are_the_one_by_one_files() {
        let dir = std::env::temp_dir().join(format!("camsim-outputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let at = |name: &str| dir.join(name);
        let img = image();
        let sidecar = Sidecar {
            scene_sha256: "0".repeat(64),
            seed: 7,
            spp: 4,
            sampler: "sobol".into(),
            width_px: img.width,
            height_px: img.height,
            crate_version: "test".into(),
            git_revision: None,
            render_time_s: 0.25,
        };
        let (exr, png, json) = (at("a.exr"), at("a.png"), at("a.exr.json"));
        let to = RenderOutputs {
            exr: &exr,
            png: &png,
            sidecar: &json,
        };
        write_render_outputs(to, &img, &sidecar).unwrap();
        write_exr(&at("b.exr"), &img).unwrap();
        write_png_preview(&at("b.png"), &img).unwrap();
        write_sidecar(&at("b.exr.json"), &sidecar).unwrap();
        let read = |p: &Path| std::fs::read(p).unwrap();
        assert_eq!(read(&exr), read(&at("b.exr")));
        assert_eq!(read(&png), read(&at("b.png")));
        assert_eq!(read(&json), read(&at("b.exr.json")));
        let mut other = img.clone();
        other.rgb[3][1] += 0.25;
        write_render_outputs(to, &other, &sidecar).unwrap();
        assert_ne!(read(&exr), read(&at("b.exr")));
        assert_ne!(read(&png), read(&at("b.png")));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
