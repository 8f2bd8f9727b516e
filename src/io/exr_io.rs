//! OpenEXR read/write with the `exr` crate.

use super::IoError;
use super::atomic::write_bytes_atomic;
use crate::image::Image;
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

/// How a channel's samples are stored (in a file, or in memory for `F64`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SampleType {
    /// IEEE half float: unit roundoff 2⁻¹¹, smallest subnormal 2⁻²⁴ (Blender's default EXR depth).
    F16,
    /// IEEE single float: unit roundoff 2⁻²⁴.
    #[default]
    F32,
    /// Unsigned 32-bit integers: absolute rounding ½.
    U32,
    /// Double precision (never in an EXR; for values handed over in memory): unit roundoff 2⁻⁵³.
    F64,
}

impl SampleType {
    /// Largest `|x − m|` between a stored value `x` and the real value `m` it rounds
    /// (round-to-nearest: `u/(1 − u)·|x|` plus half the smallest subnormal).
    #[must_use]
    pub fn rounding(self, x: f64) -> f64 {
        let (u, tiny): (f64, f64) = match self {
            SampleType::F16 => (2f64.powi(-11), 2f64.powi(-25)),
            SampleType::F32 => (2f64.powi(-24), 2f64.powi(-150)),
            SampleType::F64 => (2f64.powi(-53), 0.0),
            SampleType::U32 => return 0.5,
        };
        u / (1.0 - u) * x.abs() + tiny
    }

    /// The name used in messages and flags (`f16`, `f32`, `u32`, `f64`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SampleType::F16 => "f16",
            SampleType::F32 => "f32",
            SampleType::U32 => "u32",
            SampleType::F64 => "f64",
        }
    }
}

/// An EXR read back as f32 planes (row-major, row 0 at the top of the data window).
#[derive(Debug, Clone, PartialEq)]
pub struct ExrImage {
    /// The file it was read from (named in error messages).
    pub path: String,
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
    /// Channel name → how the file stores it (the f32 planes above are converted from it).
    pub sample_types: BTreeMap<String, SampleType>,
}

impl ExrImage {
    /// Channel `name`, or else the one channel named `<prefix>.name` (Blender's
    /// `Composite.Combined.R`, a named layer's `layer.R`); a format error naming the file and the
    /// channels it has if there is none or more than one.
    pub fn channel(&self, name: &str) -> Result<&[f32], IoError> {
        let found = self.resolve(name).and_then(|k| self.channels.get(k));
        found.map(Vec::as_slice).ok_or_else(|| IoError::Format {
            path: self.path.clone(),
            message: format!(
                "no channel `{name}` (has: {})",
                self.channels.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        })
    }

    /// [`Self::channel`], refused unless every value passes `ok`: the error names the channel,
    /// the first failing pixel `(x, y)` (from the top left), its value and `must` (what `ok`
    /// requires), so a NaN or ∞ is refused before it spreads through a filter.
    pub fn channel_where(
        &self,
        name: &str,
        must: &str,
        ok: impl Fn(f32) -> bool,
    ) -> Result<&[f32], IoError> {
        let data = self.channel(name)?;
        match data.iter().position(|&v| !ok(v)) {
            None => Ok(data),
            Some(k) => Err(IoError::Format {
                path: self.path.clone(),
                message: format!(
                    "channel `{name}` at pixel ({}, {}) is {}, must be {must}",
                    k % self.width.max(1),
                    k / self.width.max(1),
                    data[k]
                ),
            }),
        }
    }

    /// The full name [`Self::channel`] resolves `name` to.
    fn resolve(&self, name: &str) -> Option<&str> {
        if let Some((k, _)) = self.channels.get_key_value(name) {
            return Some(k);
        }
        let suffix = format!(".{name}");
        let mut prefixed = self.channels.keys().filter(|k| k.ends_with(&suffix));
        match (prefixed.next(), prefixed.next()) {
            (Some(k), None) => Some(k),
            _ => None,
        }
    }

    /// How the file stores channel `name` (resolved as by [`Self::channel`]).
    #[must_use]
    pub fn sample_type(&self, name: &str) -> Option<SampleType> {
        self.resolve(name)
            .and_then(|k| self.sample_types.get(k))
            .copied()
    }

    /// Three channels (by [`Self::channel`]) zipped into f64 triples, e.g. `["R", "G", "B"]`.
    pub fn rgb(&self, names: [&str; 3]) -> Result<Vec<[f64; 3]>, IoError> {
        let [r, g, b] = [
            self.channel(names[0])?,
            self.channel(names[1])?,
            self.channel(names[2])?,
        ];
        Ok((0..r.len())
            .map(|i| [r[i], g[i], b[i]].map(f64::from))
            .collect())
    }
}

/// Header attributes written by [`write_exr_channels`]; `None` fields are left out.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExrHeader {
    /// `focus` attribute, metres (camsim's convention; OpenEXR leaves the unit open).
    pub focus_m: Option<f32>,
    /// `aperture` attribute, f-number.
    pub f_number: Option<f32>,
    /// `expTime` attribute, seconds.
    pub exposure_s: Option<f32>,
    /// `software` attribute.
    pub software: Option<String>,
    /// Text attributes by name.
    pub text: BTreeMap<String, String>,
}

/// The EXR text attribute in which camsim records how a pixel's samples were summed (a name of
/// `oracle::rounding::Accumulator`, which the judge reads back).
pub const ACCUMULATOR_ATTRIBUTE: &str = "camsim/accumulator";

/// The accumulator name camsim's renders carry: the renderer sums each pixel's samples in f64.
pub(crate) const RENDER_ACCUMULATOR_NAME: &str = "f64";

/// Write `image` with camsim's channel set and header (module docs) via [`write_exr_channels`].
pub fn write_exr(path: &Path, image: &Image) -> Result<(), IoError> {
    write_bytes_atomic(path, &exr_bytes(path, image)?)
}

/// The bytes [`write_exr`] writes (`path` names the file in errors).
pub(crate) fn exr_bytes(path: &Path, image: &Image) -> Result<Vec<u8>, IoError> {
    let planes = image.planes();
    let mut text: BTreeMap<String, String> = CHANNEL_CONVENTIONS
        .iter()
        .map(|(ch, conv)| (format!("camsim/{ch}"), (*conv).to_owned()))
        .collect();
    let meta = &image.meta;
    text.insert("camsim/seed".into(), meta.seed.to_string());
    text.insert("camsim/spp".into(), meta.spp.to_string());
    text.insert("camsim/sampler".into(), meta.sampler.name().to_owned());
    // camsim sums a pixel's samples in f64: the judge reads this to pick its rounding model.
    text.insert(
        ACCUMULATOR_ATTRIBUTE.into(),
        RENDER_ACCUMULATOR_NAME.to_owned(),
    );
    text.insert(
        "camsim/focal_length_m".into(),
        meta.focal_length_m.to_string(),
    );
    let header = ExrHeader {
        focus_m: Some(meta.focus_distance_m as f32),
        f_number: Some(meta.f_number as f32),
        exposure_s: Some(meta.exposure_s as f32),
        software: Some(format!("camsim {}", env!("CARGO_PKG_VERSION"))),
        text,
    };
    let (w, h) = (image.width as usize, image.height as usize);
    exr_channels_bytes(path, (w, h), planes, &header, SampleType::F32)
}

/// Write named f32 channels (row-major, row 0 at the top, each `width·height` long) as a
/// single-part scan-line EXR with ZIP (lossless) compression and `header`, atomically.
pub fn write_exr_channels(
    path: &Path,
    width: usize,
    height: usize,
    channels: Vec<(&str, Vec<f32>)>,
    header: &ExrHeader,
) -> Result<(), IoError> {
    write_exr_channels_as(path, width, height, channels, header, SampleType::F32)
}

/// [`write_exr_channels`] storing every channel as `sample_type` (`F16` rounds to nearest half;
/// `F64` is not an EXR type and is written as `F32`; `U32` rounds to the nearest integer,
/// saturating).
pub fn write_exr_channels_as(
    path: &Path,
    width: usize,
    height: usize,
    channels: Vec<(&str, Vec<f32>)>,
    header: &ExrHeader,
    sample_type: SampleType,
) -> Result<(), IoError> {
    let bytes = exr_channels_bytes(path, (width, height), channels, header, sample_type)?;
    write_bytes_atomic(path, &bytes)
}

/// The bytes [`write_exr_channels_as`] writes (`path` names the file in errors; `size` is
/// width × height, px).
fn exr_channels_bytes(
    path: &Path,
    (width, height): (usize, usize),
    channels: Vec<(&str, Vec<f32>)>,
    header: &ExrHeader,
    sample_type: SampleType,
) -> Result<Vec<u8>, IoError> {
    let fmt = |message: String| IoError::Format {
        path: path.display().to_string(),
        message,
    };
    if let Some((name, v)) = channels.iter().find(|(_, v)| v.len() != width * height) {
        return Err(fmt(format!(
            "channel `{name}` has {} samples, not {width}x{height}",
            v.len()
        )));
    }
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
        .into_iter()
        .map(|(name, v)| {
            let samples = match sample_type {
                SampleType::F16 => {
                    FlatSamples::F16(v.into_iter().map(exr::prelude::f16::from_f32).collect())
                }
                SampleType::U32 => {
                    FlatSamples::U32(v.into_iter().map(|x| x.round() as u32).collect())
                }
                SampleType::F32 | SampleType::F64 => FlatSamples::F32(v),
            };
            AnyChannel::new(name, samples)
        })
        .collect();
    let mut attrs = LayerAttributes {
        focus: header.focus_m,
        aperture: header.f_number,
        exposure: header.exposure_s,
        // Every EXR camsim writes names it, so the no-overwrite guard can recognise it.
        software_name: Some(Text::from(
            header
                .software
                .clone()
                .unwrap_or_else(|| format!("camsim {}", env!("CARGO_PKG_VERSION")))
                .as_str(),
        )),
        ..LayerAttributes::default()
    };
    for (k, v) in &header.text {
        attrs.other.insert(
            Text::from(k.as_str()),
            AttributeValue::Text(Text::from(v.as_str())),
        );
    }
    let layer = Layer::new(
        (width, height),
        attrs,
        Encoding {
            compression: Compression::ZIP16,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        },
        AnyChannels::sort(list),
    );
    let exr_image = exr::image::Image::from_layer(layer);
    let mut bytes = std::io::Cursor::new(Vec::new());
    exr_image
        .write()
        .to_buffered(&mut bytes)
        .map_err(|e| fmt(e.to_string()))?;
    let mut bytes = bytes.into_inner();
    sort_header_attributes(&mut bytes);
    Ok(bytes)
}

fn sample_type_of(s: &FlatSamples) -> SampleType {
    match s {
        FlatSamples::F16(_) => SampleType::F16,
        FlatSamples::F32(_) => SampleType::F32,
        FlatSamples::U32(_) => SampleType::U32,
    }
}

/// Sort a single-part EXR's header attributes by name, in place.
///
/// The `exr` crate keeps custom attributes in a `HashMap` and writes them in its (per-process
/// random) iteration order, so the same image gave different bytes from run to run. The header's
/// length does not change, so the offset table after it stays valid. Multi-part or malformed
/// input is left untouched.
fn sort_header_attributes(bytes: &mut [u8]) {
    const MULTIPART: u32 = 0x1000;
    if bytes.len() < 8 || bytes[..4] != [0x76, 0x2f, 0x31, 0x01] {
        return;
    }
    let version = u32::from_le_bytes([bytes[4], bytes[5], bytes[6], bytes[7]]);
    if version & MULTIPART != 0 {
        return;
    }
    let cstr_end = |from: usize| bytes[from..].iter().position(|&b| b == 0).map(|n| from + n);
    let mut attrs: Vec<(usize, usize, usize)> = Vec::new(); // (start, name end, end)
    let mut at = 8;
    loop {
        let Some(&first) = bytes.get(at) else { return };
        if first == 0 {
            break;
        }
        let Some(name_end) = cstr_end(at) else { return };
        let Some(type_end) = cstr_end(name_end + 1) else {
            return;
        };
        let Some(size) = bytes.get(type_end + 1..type_end + 5) else {
            return;
        };
        let size = i32::from_le_bytes([size[0], size[1], size[2], size[3]]);
        let Ok(size) = usize::try_from(size) else {
            return;
        };
        let end = type_end + 5 + size;
        if end > bytes.len() {
            return;
        }
        attrs.push((at, name_end, end));
        at = end;
    }
    let header = 8..at;
    let mut sorted: Vec<&(usize, usize, usize)> = attrs.iter().collect();
    sorted.sort_by(|a, b| bytes[a.0..a.1].cmp(&bytes[b.0..b.1]));
    let canonical: Vec<u8> = sorted
        .iter()
        .flat_map(|&&(s, _, e)| bytes[s..e].to_vec())
        .collect();
    bytes[header].copy_from_slice(&canonical);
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

/// The most samples (width × height × channels, over every part) [`read_exr`] decodes: 2²⁸, so
/// 1 GiB as f32. A header declaring more (a data window up to 2³⁰ × 2³⁰ is legal OpenEXR) is
/// refused before any pixel memory is allocated.
pub(crate) const MAX_EXR_SAMPLES: u64 = 1 << 28;

/// Refuse a file whose headers declare more than [`MAX_EXR_SAMPLES`], or more pixel bytes than
/// its size can hold under its compression; reads the headers only.
fn check_exr_budget(path: &Path) -> Result<(), String> {
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| e.to_string())?;
    let file_bytes = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    let mut samples: u128 = 0;
    for (k, h) in meta.headers.iter().enumerate() {
        let (w, hh) = (h.layer_size.width() as u128, h.layer_size.height() as u128);
        samples += w * hh * h.channels.list.len() as u128;
        if samples > u128::from(MAX_EXR_SAMPLES) {
            return Err(format!(
                "part {k} declares {w} x {hh} px x {} channels: over camsim's budget of \
                 {MAX_EXR_SAMPLES} samples (width x height x channels, MAX_EXR_SAMPLES)",
                h.channels.list.len()
            ));
        }
        let raw = w * hh * h.channels.bytes_per_pixel as u128;
        let ratio = max_compression_ratio(h.compression);
        if raw > u128::from(file_bytes) * u128::from(ratio) {
            return Err(format!(
                "part {k} declares {w} x {hh} px ({raw} bytes of pixels) in a file of \
                 {file_bytes} bytes, more than {:?} compression can hold ({ratio}:1): the file \
                 is truncated or its header is corrupt",
                h.compression
            ));
        }
    }
    Ok(())
}

/// An upper bound on uncompressed/compressed bytes for each OpenEXR compression, so that a small
/// file declaring a huge image is refused before the decoder allocates it (found by AFL++: 543
/// bytes declaring 16777224 x 5 px took 1.5 s and 400 MB). Each bound is above what the format
/// can reach: none stores every byte; RLE needs 2 bytes per run of at most 128; deflate (ZIP,
/// and PXR24 after its 4-to-3 byte packing) is limited to 1032:1 by its 258-byte matches coded
/// in at least 2 bits; PIZ's Huffman codes a run of at most 256 16-bit values in at least 10
/// bits (≤ 410:1); B44 stores 16 half values in at least 3 bytes. DWA's DC coefficients are
/// deflated too, so 2^17 covers its 64-pixel blocks.
fn max_compression_ratio(c: exr::compression::Compression) -> u64 {
    use exr::compression::Compression as C;
    match c {
        C::Uncompressed => 1,
        C::RLE => 64,
        C::ZIP1 | C::ZIP16 => 1032,
        C::PXR24 => 1376,
        C::PIZ => 1024,
        C::B44 | C::B44A => 11,
        _ => 1 << 17,
    }
}

/// The 4 bytes every OpenEXR file starts with (the OpenEXR file layout, "magic number").
pub(crate) const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

enum NotExr {
    Io(std::io::Error),
    Found(&'static str),
}

/// What a file that is not OpenEXR looks like from its first bytes, so that a PNG passed as the
/// image is called a PNG instead of the decoder's "file identifier missing".
fn sniff_format(head: &[u8]) -> &'static str {
    const SIGNATURES: [(&[u8], &str); 9] = [
        (b"\x89PNG\r\n\x1a\n", "it is a PNG image"),
        (b"\xff\xd8\xff", "it is a JPEG image"),
        (b"II*\0", "it is a TIFF image"),
        (b"MM\0*", "it is a TIFF image"),
        (b"GIF8", "it is a GIF image"),
        (b"#?", "it is a Radiance HDR image"),
        (b"PF", "it is a PFM image"),
        (b"Pf", "it is a PFM image"),
        (b"\x93NUMPY", "it is a NumPy array"),
    ];
    if head.is_empty() {
        return "the file is empty";
    }
    if let Some((_, name)) = SIGNATURES.iter().find(|(magic, _)| head.starts_with(magic)) {
        return name;
    }
    match head.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{' | b'[') => "it looks like JSON text",
        _ => "its first bytes are not the OpenEXR magic number 76 2f 31 01",
    }
}

fn not_exr_check(path: &Path) -> Result<(), NotExr> {
    use std::io::Read;
    let mut head = Vec::with_capacity(16);
    std::fs::File::open(path)
        .and_then(|f| f.take(16).read_to_end(&mut head))
        .map_err(NotExr::Io)?;
    if head.starts_with(&EXR_MAGIC) {
        Ok(())
    } else {
        Err(NotExr::Found(sniff_format(&head)))
    }
}

/// Read any flat (non-deep) EXR: every layer's channels (f16, f32 or u32) as f32 planes. All
/// layers must share the first layer's size. Reads camsim's files and other renderers' (Mitsuba 3
/// `hdrfilm`: float32 `R, G, B` and usually `A`; pbrt-v4; Blender), row 0 at the top as OpenEXR
/// stores them.
pub fn read_exr(path: &Path) -> Result<ExrImage, IoError> {
    let fmt = |message: String| IoError::Format {
        path: path.display().to_string(),
        message,
    };
    not_exr_check(path).map_err(|e| match e {
        NotExr::Io(source) => IoError::Io {
            path: path.display().to_string(),
            source,
        },
        NotExr::Found(found) => fmt(format!("not an OpenEXR file: {found}")),
    })?;
    check_exr_budget(path).map_err(fmt)?;
    let img = exr::prelude::read_all_flat_layers_from_file(path).map_err(|e| fmt(e.to_string()))?;
    let first = img
        .layer_data
        .first()
        .ok_or_else(|| fmt("no layers".to_owned()))?;
    let (width, height) = (first.size.width(), first.size.height());
    let mut channels = BTreeMap::new();
    let mut text_attributes = BTreeMap::new();
    let mut sample_types = BTreeMap::new();
    collect_text(&img.attributes.other, &mut text_attributes);
    for layer in &img.layer_data {
        if (layer.size.width(), layer.size.height()) != (width, height) {
            return Err(fmt("layers of different sizes are not supported".to_owned()));
        }
        let prefix = layer
            .attributes
            .layer_name
            .as_ref()
            .filter(|n| !n.as_slice().is_empty())
            .map(|n| format!("{n}."))
            .unwrap_or_default();
        for ch in &layer.channel_data.list {
            let name = format!("{prefix}{}", ch.name);
            sample_types.insert(name.clone(), sample_type_of(&ch.sample_data));
            channels.insert(name, to_f32(&ch.sample_data));
        }
        collect_text(&layer.attributes.other, &mut text_attributes);
    }
    let a = &first.attributes;
    Ok(ExrImage {
        path: path.display().to_string(),
        width,
        height,
        channels,
        focus: a.focus,
        aperture: a.aperture,
        exp_time_s: a.exposure,
        software: a.software_name.as_ref().map(ToString::to_string),
        text_attributes,
        sample_types,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_that_is_not_exr_is_named_by_its_format() {
        let dir = std::env::temp_dir().join(format!("camsim-not-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cases: [(&str, &[u8], &str); 4] = [
            (
                "a.png",
                b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR",
                "not an OpenEXR file: it is a PNG image",
            ),
            (
                "a.json",
                b"  {\"version\": 2}",
                "not an OpenEXR file: it looks like JSON text",
            ),
            ("empty.exr", b"", "not an OpenEXR file: the file is empty"),
            (
                "junk.exr",
                b"hello",
                "not an OpenEXR file: its first bytes are not",
            ),
        ];
        for (name, bytes, want) in cases {
            let path = dir.join(name);
            std::fs::write(&path, bytes).unwrap();
            let message = read_exr(&path).unwrap_err().to_string();
            assert!(message.contains(want), "{name}: {message}");
        }
        // A missing file is still the OS's error, not a format one.
        let missing = read_exr(&dir.join("missing.exr")).unwrap_err();
        assert!(matches!(missing, IoError::Io { .. }), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
