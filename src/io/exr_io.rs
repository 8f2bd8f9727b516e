//! OpenEXR read/write with the `exr` crate.

use super::IoError;
use super::atomic::write_atomic;
use crate::render::Image;
use exr::prelude::{
    AnyChannel, AnyChannels, AttributeValue, Blocks, Compression, Encoding, FlatSamples, Layer,
    LayerAttributes, LineOrder, SmallVec, Text, WritableImage,
};
use std::collections::BTreeMap;
use std::path::Path;

/// Each camsim channel and its convention, written as `camsim/<channel>` text attributes.
pub const CHANNEL_CONVENTIONS: [(&str, &str); 11] = [
    ("R", "mean radiance, box filter, linear Rec.709"),
    ("G", "mean radiance, box filter, linear Rec.709"),
    ("B", "mean radiance, box filter, linear Rec.709"),
    (
        "R.var",
        "variance of the pixel mean R: s^2/spp, unbiased s^2; +inf if spp=1",
    ),
    (
        "G.var",
        "variance of the pixel mean G: s^2/spp, unbiased s^2; +inf if spp=1",
    ),
    (
        "B.var",
        "variance of the pixel mean B: s^2/spp, unbiased s^2; +inf if spp=1",
    ),
    (
        "Z",
        "camera-space axial depth (m) of the first hit of the chief ray through the pixel centre at shutter mid; +inf on miss",
    ),
    (
        "distance.T",
        "distance (m) along that chief ray to the hit; +inf on miss",
    ),
    (
        "forward.u",
        "screen motion (px) of that hit point over the whole open shutter, +u right; 0 on miss",
    ),
    (
        "forward.v",
        "screen motion (px) of that hit point over the whole open shutter, +v down; 0 on miss",
    ),
    (
        "coc.px",
        "signed circle-of-confusion diameter (px) at Z, + behind focus; limit at infinity on miss",
    ),
];

/// An EXR read back as f32 planes (row-major, row 0 at the top of the data window).
#[derive(Debug, Clone, PartialEq)]
pub struct ExrImage {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// Channel name (layer-prefixed `layer.name` for named layers) → samples, converted to f32.
    pub channels: BTreeMap<String, Vec<f32>>,
    /// `focus` attribute (metres by camsim's convention), if present.
    pub focus: Option<f32>,
    /// `aperture` attribute (f-number), if present.
    pub aperture: Option<f32>,
    /// `expTime` attribute (seconds), if present.
    pub exp_time_s: Option<f32>,
    /// `software` attribute, if present.
    pub software: Option<String>,
    /// Every other text attribute (layer and image), by name.
    pub text_attributes: BTreeMap<String, String>,
}

impl ExrImage {
    /// A channel by name, or a format error naming it.
    pub fn channel(&self, name: &str) -> Result<&[f32], IoError> {
        self.channels
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| IoError::Format {
                path: String::new(),
                message: format!(
                    "no channel `{name}` (has: {})",
                    self.channels.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            })
    }
}

fn rgb_plane(image: &Image, src: &[[f32; 3]], c: usize) -> Vec<f32> {
    debug_assert_eq!(src.len(), (image.width * image.height) as usize);
    src.iter().map(|p| p[c]).collect()
}

/// Write `image` as a single-part scan-line EXR, f32 channels, ZIP (lossless) compression.
pub fn write_exr(path: &Path, image: &Image) -> Result<(), IoError> {
    let planes: Vec<(&str, Vec<f32>)> = vec![
        ("R", rgb_plane(image, &image.rgb, 0)),
        ("G", rgb_plane(image, &image.rgb, 1)),
        ("B", rgb_plane(image, &image.rgb, 2)),
        ("R.var", rgb_plane(image, &image.variance, 0)),
        ("G.var", rgb_plane(image, &image.variance, 1)),
        ("B.var", rgb_plane(image, &image.variance, 2)),
        ("Z", image.depth_z_m.clone()),
        ("distance.T", image.distance_m.clone()),
        ("forward.u", image.motion_u_px.clone()),
        ("forward.v", image.motion_v_px.clone()),
        ("coc.px", image.coc_px.clone()),
    ];
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = planes
        .into_iter()
        .map(|(name, v)| AnyChannel::new(name, FlatSamples::F32(v)))
        .collect();
    let mut attrs = LayerAttributes {
        focus: Some(image.meta.focus_distance_m as f32),
        aperture: Some(image.meta.f_number as f32),
        exposure: Some(image.meta.exposure_s as f32),
        software_name: Some(Text::from(
            format!("camsim {}", env!("CARGO_PKG_VERSION")).as_str(),
        )),
        ..LayerAttributes::default()
    };
    let mut text = |k: &str, v: &str| {
        attrs
            .other
            .insert(Text::from(k), AttributeValue::Text(Text::from(v)));
    };
    for (ch, conv) in CHANNEL_CONVENTIONS {
        text(&format!("camsim/{ch}"), conv);
    }
    text("camsim/seed", &image.meta.seed.to_string());
    text("camsim/spp", &image.meta.spp.to_string());
    text("camsim/sampler", image.meta.sampler.name());
    text(
        "camsim/focal_length_m",
        &image.meta.focal_length_m.to_string(),
    );
    let layer = Layer::new(
        (image.width as usize, image.height as usize),
        attrs,
        Encoding {
            compression: Compression::ZIP16,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        },
        AnyChannels::sort(list),
    );
    let exr_image = exr::image::Image::from_layer(layer);
    write_atomic(path, |w| {
        exr_image
            .write()
            .to_buffered(w)
            .map_err(|e| IoError::Format {
                path: path.display().to_string(),
                message: e.to_string(),
            })
    })
}

fn to_f32(s: &FlatSamples) -> Vec<f32> {
    match s {
        FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
        FlatSamples::F32(v) => v.clone(),
        FlatSamples::U32(v) => v.iter().map(|&u| u as f32).collect(),
    }
}

fn collect_text(
    other: &std::collections::HashMap<Text, AttributeValue>,
    out: &mut BTreeMap<String, String>,
) {
    for (k, v) in other {
        if let AttributeValue::Text(t) = v {
            out.insert(k.to_string(), t.to_string());
        }
    }
}

/// Read any flat (non-deep) EXR: every layer's channels as f32 planes. All layers must share the
/// first layer's size.
pub fn read_exr(path: &Path) -> Result<ExrImage, IoError> {
    let fmt = |message: String| IoError::Format {
        path: path.display().to_string(),
        message,
    };
    let img = exr::prelude::read_all_flat_layers_from_file(path).map_err(|e| fmt(e.to_string()))?;
    let first = img
        .layer_data
        .first()
        .ok_or_else(|| fmt("no layers".to_owned()))?;
    let (width, height) = (first.size.width(), first.size.height());
    let mut channels = BTreeMap::new();
    let mut text_attributes = BTreeMap::new();
    collect_text(&img.attributes.other, &mut text_attributes);
    for layer in &img.layer_data {
        if (layer.size.width(), layer.size.height()) != (width, height) {
            return Err(fmt("layers of different sizes are not supported".to_owned()));
        }
        let prefix = layer
            .attributes
            .layer_name
            .as_ref()
            .map(|n| format!("{n}."))
            .unwrap_or_default();
        for ch in &layer.channel_data.list {
            channels.insert(format!("{prefix}{}", ch.name), to_f32(&ch.sample_data));
        }
        collect_text(&layer.attributes.other, &mut text_attributes);
    }
    let a = &first.attributes;
    Ok(ExrImage {
        width,
        height,
        channels,
        focus: a.focus,
        aperture: a.aperture,
        exp_time_s: a.exposure,
        software: a.software_name.as_ref().map(ToString::to_string),
        text_attributes,
    })
}
