//! Heat maps and image panels side by side, each scalar panel with its own colour bar.

use super::lines::{tick, tick_in};
use super::{FONT, Figure, LABEL_PX, TITLE_PX, err};
use plotters::coord::Shift;
use plotters::prelude::*;

/// How a scalar maps to colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColourScale {
    /// Viridis from `lo` (dark blue) to `hi` (yellow), clamped.
    Sequential {
        /// The value drawn darkest.
        lo: f64,
        /// The value drawn brightest.
        hi: f64,
    },
    /// Blue (−`limit`) through white (0) to red (+`limit`), clamped: signed errors and scores.
    Diverging {
        /// The magnitude drawn fully saturated.
        limit: f64,
    },
}

impl ColourScale {
    fn range(self) -> (f64, f64) {
        match self {
            Self::Sequential { lo, hi } => (lo, hi),
            Self::Diverging { limit } => (-limit, limit),
        }
    }

    /// The colour of `v` (NaN: grey).
    #[must_use]
    pub fn colour(self, v: f64) -> RGBColor {
        if v.is_nan() {
            return RGBColor(160, 160, 160);
        }
        let (lo, hi) = self.range();
        let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0) as f32;
        match self {
            Self::Sequential { .. } => ViridisRGB.get_color(t),
            Self::Diverging { .. } => DerivedColorMap::new(&[
                RGBColor(33, 102, 172),
                RGBColor(255, 255, 255),
                RGBColor(178, 24, 43),
            ])
            .get_color(t),
        }
    }
}

/// What a panel shows.
#[derive(Debug, Clone)]
pub enum Raster {
    /// Scalars through a colour scale, with a colour bar labelled `bar_label` (quantity and unit).
    Scalar {
        /// Row-major values, row 0 at the top.
        values: Vec<f64>,
        /// The colour map.
        scale: ColourScale,
        /// The colour bar's label, e.g. `density / mean inside the shape (1)`.
        bar_label: String,
    },
    /// sRGB 8-bit pixels, row-major, row 0 at the top.
    Rgb(Vec<[u8; 3]>),
}

/// One panel: a raster over a rectangle of the plane, with axes and a caption.
#[derive(Debug, Clone)]
pub struct HeatPanel {
    /// The caption above the panel.
    pub caption: String,
    /// Raster columns and rows.
    pub grid: (usize, usize),
    /// What is drawn.
    pub raster: Raster,
    /// x span of the raster and its axis label (with unit).
    pub x: (f64, f64, String),
    /// y span of the raster (bottom, top) and its axis label (with unit).
    pub y: (f64, f64, String),
    /// Image rows count down from the top: tick values are shown as `y1 - y`.
    pub y_down: bool,
    /// Polylines drawn over the raster in data coordinates (a shape's outline).
    pub outline: Vec<Vec<(f64, f64)>>,
}

impl HeatPanel {
    /// A panel over an image's pixel grid (`x (px)`, `y (px)` counted from the top).
    #[must_use]
    pub fn image(caption: &str, grid: (usize, usize), raster: Raster) -> Self {
        Self {
            caption: caption.to_owned(),
            grid,
            raster,
            x: (0.0, grid.0 as f64, "x (px)".into()),
            y: (0.0, grid.1 as f64, "y (px, from top)".into()),
            y_down: true,
            outline: Vec::new(),
        }
    }

    fn has_bar(&self) -> bool {
        matches!(self.raster, Raster::Scalar { .. })
    }

    /// The panel's raster resampled (nearest) to `w × h` RGB bytes.
    fn pixels(&self, w: u32, h: u32) -> Vec<u8> {
        let (gw, gh) = self.grid;
        let mut out = Vec::with_capacity((w * h * 3) as usize);
        for j in 0..h as usize {
            let row = (j * gh / h as usize).min(gh - 1);
            for i in 0..w as usize {
                let k = row * gw + (i * gw / w as usize).min(gw - 1);
                let c = match &self.raster {
                    Raster::Scalar { values, scale, .. } => {
                        let RGBColor(r, g, b) = scale.colour(values[k]);
                        [r, g, b]
                    }
                    Raster::Rgb(px) => px[k],
                };
                out.extend_from_slice(&c);
            }
        }
        out
    }
}

/// Panels side by side under one title.
#[derive(Debug, Clone)]
pub struct HeatFigure {
    /// The figure's title.
    pub title: String,
    /// The panels, left to right.
    pub panels: Vec<HeatPanel>,
    /// The longer side of each panel's plot area in pixels.
    pub plot_px: u32,
}

const BAR_W: u32 = 96;
const LEFT: u32 = 66;
const BOTTOM: u32 = 52;
const TOP: u32 = 40;
/// Blank space right of each panel, so a colour bar's label never meets the next panel's axis.
const GUTTER: u32 = 28;

impl HeatFigure {
    fn plot_area(&self) -> (u32, u32) {
        let (gw, gh) = self
            .panels
            .iter()
            .map(|p| p.grid)
            .fold((1, 1), |a, g| (a.0.max(g.0), a.1.max(g.1)));
        let s = f64::from(self.plot_px) / gw.max(gh) as f64;
        (
            (gw as f64 * s).round() as u32,
            (gh as f64 * s).round() as u32,
        )
    }
}

impl Figure for HeatFigure {
    fn size(&self) -> (u32, u32) {
        let (pw, ph) = self.plot_area();
        let bar = if self.panels.iter().any(HeatPanel::has_bar) {
            BAR_W
        } else {
            0
        };
        let n = self.panels.len().max(1) as u32;
        (n * (pw + LEFT + 16 + bar + GUTTER), ph + TOP + BOTTOM + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let body = root.titled(&self.title, (FONT, TITLE_PX)).map_err(err)?;
        let areas = body.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(panel, area)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    p: &HeatPanel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let width = area.dim_in_pixel().0.saturating_sub(GUTTER);
    let (area, _gutter) = area.split_horizontally(width);
    let (main, bar) = area.split_horizontally(width - if p.has_bar() { BAR_W } else { 0 });
    let (x0, x1, y0, y1) = (p.x.0, p.x.1, p.y.0, p.y.1);
    let mut chart = ChartBuilder::on(&main)
        .caption(&p.caption, (FONT, LABEL_PX + 1))
        .margin(8)
        .x_label_area_size(BOTTOM - 8)
        .y_label_area_size(LEFT - 8)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let y_tick = |v: &f64| tick(if p.y_down { y1 - *v } else { *v });
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&p.x.2)
        .y_desc(&p.y.2)
        .label_style((FONT, LABEL_PX - 2))
        .axis_desc_style((FONT, LABEL_PX))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&y_tick)
        .draw()
        .map_err(err)?;
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let bitmap = BitMapElement::with_owned_buffer((x0, y1), (w, h), p.pixels(w, h))
        .ok_or("heat map buffer of the wrong size")?;
    chart.draw_series(std::iter::once(bitmap)).map_err(err)?;
    chart
        .draw_series(
            p.outline
                .iter()
                .map(|l| PathElement::new(l.clone(), WHITE.stroke_width(3))),
        )
        .map_err(err)?;
    chart
        .draw_series(
            p.outline
                .iter()
                .map(|l| PathElement::new(l.clone(), BLACK.stroke_width(1))),
        )
        .map_err(err)?;
    if let Raster::Scalar {
        scale, bar_label, ..
    } = &p.raster
    {
        colour_bar(&bar, *scale, bar_label)?;
    }
    Ok(())
}

fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: ColourScale,
    label: &str,
) -> Result<(), String> {
    let (lo, hi) = scale.range();
    let mut chart = ChartBuilder::on(area)
        .margin_top(TOP - 4)
        .margin_bottom(BOTTOM + 8)
        .margin_left(4)
        .margin_right(4)
        .right_y_label_area_size(BAR_W - 26)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .label_style((FONT, LABEL_PX - 2))
        .axis_desc_style((FONT, LABEL_PX - 1))
        .y_labels(6)
        .y_label_formatter(&|v| tick_in(*v, hi - lo))
        .draw()
        .map_err(err)?;
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let mut buf = Vec::with_capacity((w * h * 3) as usize);
    for j in 0..h {
        let v = hi - (hi - lo) * (f64::from(j) + 0.5) / f64::from(h);
        let RGBColor(r, g, b) = scale.colour(v);
        (0..w).for_each(|_| buf.extend_from_slice(&[r, g, b]));
    }
    let bitmap =
        BitMapElement::with_owned_buffer((0.0, hi), (w, h), buf).ok_or("colour bar buffer")?;
    chart.draw_series(std::iter::once(bitmap)).map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_diverging_scale_is_white_at_zero_and_saturates() {
        let s = ColourScale::Diverging { limit: 2.0 };
        assert_eq!(s.colour(0.0), RGBColor(255, 255, 255));
        assert_eq!(s.colour(5.0), RGBColor(178, 24, 43));
        assert_eq!(s.colour(-5.0), RGBColor(33, 102, 172));
    }

    #[test]
    fn a_heat_map_svg_embeds_its_rasters_and_labels_its_colour_bar() {
        let values: Vec<f64> = (0..64).map(f64::from).collect();
        let fig = HeatFigure {
            title: "T".into(),
            panels: vec![HeatPanel::image(
                "scores",
                (8, 8),
                Raster::Scalar {
                    values,
                    scale: ColourScale::Sequential { lo: 0.0, hi: 63.0 },
                    bar_label: "count (1)".into(),
                },
            )],
            plot_px: 160,
        };
        let svg = super::super::svg_text(&fig).unwrap();
        assert_eq!(
            svg.matches("data:image/png;base64,").count(),
            2,
            "map + bar"
        );
        assert!(svg.contains("count (1)") && svg.contains("x (px)"));
        assert!(svg.len() < 60_000, "{} bytes", svg.len());
        let px = super::super::rgb_pixels(&fig).unwrap();
        let (w, h) = fig.size();
        assert_eq!(px.len(), (w * h * 3) as usize);
    }
}
