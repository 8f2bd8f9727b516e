//! Reading and writing the RGB (+ named extra channel) EXRs the oracle tools exchange.
//!
//! Reading accepts any EXR whose first layer has `R`, `G`, `B` channels (f16, f32 or u32), with or
//! without a layer-name prefix (`<layer>.R`): camsim renders, Mitsuba 3 `hdrfilm` (float32 `R, G, B`
//! and usually `A`), pbrt-v4 and Blender (`Composite.Combined.R` style names via the prefix rule).
//! Orientation: pixels are returned row-major with row 0 at the top of the data window, which is
//! how OpenEXR stores images (y down) and how Mitsuba, pbrt and Blender write them.

use exr::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

/// Channels of one EXR layer as f64, row-major from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Channels by full name.
    pub channels: BTreeMap<String, Vec<f64>>,
}

/// Why an EXR could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ExrIoError {
    #[error("cannot read EXR {path}: {message}")]
    Read { path: String, message: String },
    #[error("cannot write EXR {path}: {message}")]
    Write { path: String, message: String },
    #[error("EXR {path} has no channel named {name} (found: {found})")]
    MissingChannel {
        path: String,
        name: String,
        found: String,
    },
}

impl ChannelImage {
    /// Find channel `name`, accepting a `<prefix>.name` full name if exactly `name` is absent.
    #[must_use]
    pub fn channel(&self, name: &str) -> Option<&Vec<f64>> {
        self.channels.get(name).or_else(|| {
            let suffix = format!(".{name}");
            let mut hits = self.channels.iter().filter(|(k, _)| k.ends_with(&suffix));
            match (hits.next(), hits.next()) {
                (Some((_, v)), None) => Some(v),
                _ => None,
            }
        })
    }

    /// Three channels `names` zipped into RGB triples.
    pub fn rgb(&self, names: [&str; 3], path: &str) -> std::result::Result<Vec<[f64; 3]>, ExrIoError> {
        let mut chans = Vec::with_capacity(3);
        for n in names {
            chans.push(self.channel(n).ok_or_else(|| ExrIoError::MissingChannel {
                path: path.to_string(),
                name: n.to_string(),
                found: self.channels.keys().cloned().collect::<Vec<_>>().join(", "),
            })?);
        }
        Ok((0..chans[0].len())
            .map(|i| [chans[0][i], chans[1][i], chans[2][i]])
            .collect())
    }
}

/// Read every channel of the first layer of an EXR.
pub fn read_exr(path: &Path) -> std::result::Result<ChannelImage, ExrIoError> {
    let err = |message: String| ExrIoError::Read {
        path: path.display().to_string(),
        message,
    };
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(|e| err(e.to_string()))?;
    let layer = image
        .layer_data
        .first()
        .ok_or_else(|| err("the file has no layers".into()))?;
    let mut channels = BTreeMap::new();
    for ch in &layer.channel_data.list {
        let v: Vec<f64> = ch.sample_data.values_as_f32().map(f64::from).collect();
        channels.insert(ch.name.to_string(), v);
    }
    Ok(ChannelImage {
        width: layer.size.width() as u32,
        height: layer.size.height() as u32,
        channels,
    })
}

/// Write named f32 channels (row-major, top row first) atomically: a temp file, then rename.
pub fn write_exr(
    path: &Path,
    width: u32,
    height: u32,
    channels: &[(&str, Vec<f64>)],
) -> std::result::Result<(), ExrIoError> {
    let err = |message: String| ExrIoError::Write {
        path: path.display().to_string(),
        message,
    };
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
        .iter()
        .map(|(name, v)| {
            AnyChannel::new(
                *name,
                FlatSamples::F32(v.iter().map(|&x| x as f32).collect()),
            )
        })
        .collect();
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::named(""),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list),
    );
    let tmp = temp_path(path);
    Image::from_layer(layer)
        .write()
        .to_file(&tmp)
        .map_err(|e| err(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
}

/// A sibling temp name ending in `.exr` (the exr crate needs no particular extension).
pub(crate) fn temp_path(path: &Path) -> std::path::PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp{}", std::process::id()))
}

/// Write a diverging heat map of signed values (blue negative, red positive, white 0, saturating at
/// `|v| = limit`) as an 8-bit sRGB PNG, atomically.
pub fn write_heat_png(
    path: &Path,
    width: u32,
    height: u32,
    values: &[f64],
    limit: f64,
) -> std::result::Result<(), ExrIoError> {
    let err = |message: String| ExrIoError::Write {
        path: path.display().to_string(),
        message,
    };
    let mut rgb = Vec::with_capacity(values.len() * 3);
    for &v in values {
        let u = if v.is_nan() {
            0.0
        } else {
            (v / limit).clamp(-1.0, 1.0)
        };
        let fade = (255.0 * (1.0 - u.abs())).round() as u8;
        let px = if v.is_nan() {
            [0, 0, 0]
        } else if u >= 0.0 {
            [255, fade, fade]
        } else {
            [fade, fade, 255]
        };
        rgb.extend_from_slice(&px);
    }
    let tmp = temp_path(path);
    {
        let file = std::fs::File::create(&tmp).map_err(|e| err(e.to_string()))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| err(e.to_string()))?;
        w.write_image_data(&rgb).map_err(|e| err(e.to_string()))?;
        w.finish().map_err(|e| err(e.to_string()))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
}
