//! SVG with embedded rasters. plotters' SVG backend draws a bitmap pixel by pixel (one `<rect>`
//! each) unless it links the `image` crate; this backend instead stands a marked placeholder
//! rectangle in the bitmap's place and, once the document is complete, swaps it for an `<image>`
//! holding the bitmap as PNG data, so a heat map stays a few kilobytes and keeps its z-order.

use base64::Engine;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};
use std::cell::RefCell;
use std::rc::Rc;

/// The placeholder's colour `#CA5Ekk` (k = the bitmap's index) and its unlikely opacity.
const MARK_RG: (u8, u8) = (0xCA, 0x5E);
const MARK_ALPHA: f64 = 0.123_456;

struct Bitmap {
    pos: BackendCoord,
    size: (u32, u32),
    png: Vec<u8>,
}

/// The SVG backend with bitmaps set aside (shared: the drawing area owns the backend).
pub(super) struct SvgRaster<'a> {
    svg: SVGBackend<'a>,
    bitmaps: Rc<RefCell<Vec<Bitmap>>>,
}

type Res<E> = Result<(), DrawingErrorKind<E>>;
type SvgError = <SVGBackend<'static> as DrawingBackend>::ErrorType;

fn encode_png(size: (u32, u32), rgb: &[u8]) -> Result<Vec<u8>, DrawingErrorKind<SvgError>> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, size.0, size.1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let fail = |e: png::EncodingError| DrawingErrorKind::DrawingError(std::io::Error::other(e));
    let mut w = enc.write_header().map_err(fail)?;
    w.write_image_data(rgb).map_err(fail)?;
    w.finish().map_err(fail)?;
    Ok(out)
}

impl DrawingBackend for SvgRaster<'_> {
    type ErrorType = SvgError;
    fn get_size(&self) -> (u32, u32) {
        self.svg.get_size()
    }
    fn ensure_prepared(&mut self) -> Res<SvgError> {
        self.svg.ensure_prepared()
    }
    fn present(&mut self) -> Res<SvgError> {
        self.svg.present()
    }
    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> Res<SvgError> {
        self.svg.draw_pixel(p, c)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        s: &S,
    ) -> Res<SvgError> {
        self.svg.draw_line(a, b, s)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        s: &S,
        fill: bool,
    ) -> Res<SvgError> {
        self.svg.draw_rect(a, b, s, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Res<SvgError> {
        self.svg.draw_path(path, s)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        c: BackendCoord,
        r: u32,
        s: &S,
        fill: bool,
    ) -> Res<SvgError> {
        self.svg.draw_circle(c, r, s, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        s: &S,
    ) -> Res<SvgError> {
        self.svg.fill_polygon(vert, s)
    }
    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        s: &T,
        pos: BackendCoord,
    ) -> Res<SvgError> {
        self.svg.draw_text(text, s, pos)
    }
    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        s: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<SvgError>> {
        self.svg.estimate_text_size(text, s)
    }
    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> Res<SvgError> {
        let mut bitmaps = self.bitmaps.borrow_mut();
        let k = u8::try_from(bitmaps.len()).map_err(|_| {
            DrawingErrorKind::DrawingError(std::io::Error::other("over 256 bitmaps in one SVG"))
        })?;
        bitmaps.push(Bitmap {
            pos,
            size,
            png: encode_png(size, src)?,
        });
        let mark = BackendColor {
            alpha: MARK_ALPHA,
            rgb: (MARK_RG.0, MARK_RG.1, k),
        };
        let far = (pos.0 + size.0 as i32, pos.1 + size.1 as i32);
        self.svg.draw_rect(pos, far, &mark, true)
    }
}

/// The `<image>` element for `b`.
fn image_element(b: &Bitmap) -> String {
    format!(
        "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>",
        b.pos.0,
        b.pos.1,
        b.size.0,
        b.size.1,
        base64::engine::general_purpose::STANDARD.encode(&b.png)
    )
}

/// Draw with `draw` on an SVG of `size` and return the document, rasters embedded.
pub(super) fn render(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SvgRaster<'_>, Shift>) -> Result<(), String>,
) -> Result<String, String> {
    let mut text = String::new();
    let bitmaps = Rc::new(RefCell::new(Vec::new()));
    {
        let backend = SvgRaster {
            svg: SVGBackend::with_string(&mut text, size),
            bitmaps: Rc::clone(&bitmaps),
        };
        let root = backend.into_drawing_area();
        draw(&root)?;
        root.present().map_err(super::err)?;
    }
    Ok(swap_placeholders(&text, &bitmaps.borrow()))
}

/// Replace each placeholder line (the SVG backend writes one element per line) by its image.
fn swap_placeholders(text: &str, bitmaps: &[Bitmap]) -> String {
    let opacity = format!("opacity=\"{MARK_ALPHA}\"");
    text.lines()
        .map(|line| {
            let found = (line.starts_with("<rect") && line.contains(&opacity))
                .then(|| {
                    bitmaps.iter().enumerate().find(|(k, _)| {
                        line.contains(&format!(
                            "fill=\"#{:02X}{:02X}{k:02X}\"",
                            MARK_RG.0, MARK_RG.1
                        ))
                    })
                })
                .flatten();
            found.map_or_else(|| line.to_owned(), |(_, b)| image_element(b))
        })
        .collect::<Vec<_>>()
        .join("\n")
}
