//! Figures as a paper prints them: plotters charts with ticks and values, axis labels with units,
//! a title, a legend where there is more than one series and a colour bar on every heat map,
//! written twice: `STEM.png` for quick looks and `STEM.svg` for papers.
//!
//! Text is drawn with the DejaVu Sans embedded in this crate (`assets/fonts`), so a figure's PNG is
//! the same on every machine; the SVG names `sans-serif` and embeds its rasters as PNG data.

mod heat;
mod hist;
mod lines;
mod svg_raster;
mod verdict;

pub use heat::{ColourScale, HeatFigure, HeatPanel, Raster};
pub use hist::Histogram;
pub use lines::{Axis, Legend, LineChart, Marker, PALETTE, Reference, Series};
pub use verdict::write_verdict_figures;

use camsim::io::{IoError, PngColor, write_bytes_atomic, write_png8};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// The family every figure's text uses (registered with the embedded font).
pub(crate) const FONT: &str = "sans-serif";
/// Title, label and tick sizes in pixels.
pub(crate) const TITLE_PX: u32 = 18;
pub(crate) const LABEL_PX: u32 = 14;

/// The first line of every SVG figure.
pub const SVG_FIRST_LINE: &str = "<!-- camsim figure -->";

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The bytes are a valid TrueType font (a unit test draws text with it).
            let _ = plotters::style::register_font(FONT, style, DEJAVU_SANS);
        }
    });
}

/// A figure that can be drawn on any plotters backend.
pub trait Figure {
    /// Width and height in pixels (the SVG's user units too).
    fn size(&self) -> (u32, u32);
    /// Draw on `root` (already filled white).
    ///
    /// # Errors
    /// The backend's message.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// A plotters error as text.
pub(crate) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// `fig` drawn as 8-bit RGB pixels (row-major, `size()`).
///
/// # Errors
/// The backend's message.
pub fn rgb_pixels(fig: &impl Figure) -> Result<Vec<u8>, String> {
    register_font();
    let (w, h) = fig.size();
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
    Ok(buf)
}

/// `fig` as an SVG document.
///
/// # Errors
/// The backend's message.
pub fn svg_text(fig: &impl Figure) -> Result<String, String> {
    register_font();
    let svg = svg_raster::render(fig.size(), |root| {
        root.fill(&WHITE).map_err(err)?;
        fig.draw(root)
    })?;
    // A first line of its own: atomic writes replace only a file with camsim's first line.
    Ok(format!("{SVG_FIRST_LINE}\n{svg}"))
}

/// Write `STEM.png` and `STEM.svg` (atomically); returns both paths.
///
/// # Errors
/// A drawing failure (as [`IoError::Format`]) or the OS's.
pub fn write_figure(stem: &Path, fig: &impl Figure) -> Result<[PathBuf; 2], IoError> {
    let format = |message: String| IoError::Format {
        path: stem.display().to_string(),
        message,
    };
    // Appended, not `with_extension`: stems hold dots (`aperture-8-gon-rot22.5-sq0.8-heat`).
    let with = |ext: &str| {
        let mut name = stem.as_os_str().to_owned();
        name.push(ext);
        PathBuf::from(name)
    };
    let (png, svg) = (with(".png"), with(".svg"));
    let (w, h) = fig.size();
    write_png8(&png, w, h, PngColor::Rgb, &rgb_pixels(fig).map_err(format)?)?;
    write_bytes_atomic(&svg, svg_text(fig).map_err(format)?.as_bytes())?;
    Ok([png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_draws_text() {
        struct Text;
        impl Figure for Text {
            fn size(&self) -> (u32, u32) {
                (80, 30)
            }
            fn draw<DB: DrawingBackend>(
                &self,
                root: &DrawingArea<DB, Shift>,
            ) -> Result<(), String> {
                root.draw_text("Abc", &(FONT, 20).into_font().color(&BLACK), (4, 4))
                    .map_err(err)
            }
        }
        let px = rgb_pixels(&Text).unwrap();
        let dark = px.chunks(3).filter(|p| p[0] < 128).count();
        assert!(dark > 30, "{dark} dark pixels");
        assert!(svg_text(&Text).unwrap().contains("\nAbc\n"));
    }
}
