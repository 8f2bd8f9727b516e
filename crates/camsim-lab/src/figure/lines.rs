//! Line and scatter charts: linear or log axes, per-point intervals, horizontal references.

use super::{FONT, Figure, LABEL_PX, TITLE_PX, err};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// One axis: its label (with the unit), scale and optional fixed range.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Label with the unit in brackets, e.g. `samples per pixel (spp)`.
    pub label: String,
    /// Logarithmic (base 10) rather than linear.
    pub log: bool,
    /// Fixed `(lo, hi)`; `None` = the data's span, padded.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis spanning the data.
    #[must_use]
    pub fn linear(label: &str) -> Self {
        Self {
            label: label.to_owned(),
            log: false,
            range: None,
        }
    }
    /// A log axis spanning the data.
    #[must_use]
    pub fn log(label: &str) -> Self {
        Self {
            log: true,
            ..Self::linear(label)
        }
    }
    /// This axis over `lo..hi`.
    #[must_use]
    pub fn over(self, lo: f64, hi: f64) -> Self {
        Self {
            range: Some((lo, hi)),
            ..self
        }
    }

    /// The drawn span of `values` (positive ones only on a log axis).
    fn span(&self, values: impl Iterator<Item = f64>) -> (f64, f64) {
        if let Some(r) = self.range {
            return r;
        }
        let keep = |v: &f64| v.is_finite() && (!self.log || *v > 0.0);
        let (lo, hi) = values
            .filter(keep)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        match (lo.is_finite(), self.log) {
            (false, _) => (if self.log { 0.1 } else { 0.0 }, 1.0),
            (true, true) => (lo / 1.5, hi * 1.5),
            (true, false) => {
                let pad = ((hi - lo) * 0.05).max(hi.abs().max(1e-12) * 1e-3);
                (lo - pad, hi + pad)
            }
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A polyline.
    Line,
    /// Dots only.
    Points,
    /// A polyline with a dot at each point.
    LinePoints,
    /// A dashed polyline (targets and exact curves).
    Dashed,
    /// A cross at each point, unjoined (a reference point beside a measured curve).
    Crosses,
}

/// One named series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// `(x, y)` points in x order.
    pub points: Vec<(f64, f64)>,
    /// A `(lo, hi)` interval per point (drawn as error bars), or empty.
    pub intervals: Vec<(f64, f64)>,
    /// How it is drawn.
    pub marker: Marker,
    /// Palette index of its colour; `None`: its place among the series. An empty `name` keeps
    /// a series out of the legend (one entry can stand for a set drawn in their curves' colours).
    pub colour: Option<usize>,
}

impl Series {
    /// A series without intervals.
    #[must_use]
    pub fn new(name: &str, points: Vec<(f64, f64)>, marker: Marker) -> Self {
        Self {
            name: name.to_owned(),
            points,
            intervals: Vec::new(),
            marker,
            colour: None,
        }
    }
}

/// A horizontal reference line (a threshold, an expected level), dashed and in the legend.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Legend name, e.g. `α = 1e-4`.
    pub name: String,
    /// Its height in y's unit.
    pub y: f64,
}

/// A chart of series against two axes.
#[derive(Debug, Clone)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The series, coloured in order.
    pub series: Vec<Series>,
    /// Horizontal references.
    pub references: Vec<Reference>,
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// Where the legend goes (clear of the data).
    pub legend: Legend,
}

/// A legend's corner of the plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top right (curves that fall).
    #[default]
    UpperRight,
    /// Bottom right (curves that rise).
    LowerRight,
    /// Top left.
    UpperLeft,
}

impl Legend {
    fn position(self) -> SeriesLabelPosition {
        match self {
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        }
    }
}

/// Series colours in order (cycled): Tableau 10, distinguishable in print.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A tick value, short: `0.001` → `1e-3`, `250` → `250`.
pub(crate) fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.0e}");
        s.replace("e-0", "e-").replace("e0", "")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

/// `v` as a tick in a span of width `span`: float residue of the span's step (`-3e-17` where 0
/// is meant) is shown as 0.
pub(crate) fn tick_in(v: f64, span: f64) -> String {
    tick(if v.abs() < span.abs() * 1e-9 { 0.0 } else { v })
}

/// The labelled and the grid-line values of a log axis over `lo..hi` (`0 < lo < hi`): 1-2-5 per
/// decade (every integer mantissa when fewer than three of those fall in the span, powers of ten
/// only over more than four decades), so every log axis shows at least two labelled values
/// whenever its span holds them.
pub(crate) fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let decades = (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32);
    let within = |mantissas: &[f64]| -> Vec<f64> {
        decades
            .clone()
            // m / 10^-k for small values: the nearest double to `0.04`, not 4 × 0.01's.
            .flat_map(|k| {
                let p = 10f64.powi(k.abs());
                mantissas
                    .iter()
                    .map(move |m| if k < 0 { m / p } else { m * p })
            })
            .filter(|v| (lo..=hi).contains(v))
            .collect()
    };
    let all: Vec<f64> = (1..=9).map(f64::from).collect();
    let light = within(&all);
    let labelled = if hi / lo > 1e4 {
        within(&[1.0])
    } else {
        let one_two_five = within(&[1.0, 2.0, 5.0]);
        if one_two_five.len() >= 3 {
            one_two_five
        } else {
            light.clone()
        }
    };
    (labelled, light)
}

impl LineChart {
    fn xs(&self) -> impl Iterator<Item = f64> + '_ {
        self.series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
    }
    fn ys(&self) -> impl Iterator<Item = f64> + '_ {
        let points = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1));
        let bars = self
            .series
            .iter()
            .flat_map(|s| s.intervals.iter().flat_map(|i| [i.0, i.1]));
        points
            .chain(bars)
            .chain(self.references.iter().map(|r| r.y))
    }

    fn plot<DB: DrawingBackend, X, Y>(
        &self,
        root: &DrawingArea<DB, Shift>,
        x: X,
        y: Y,
    ) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let (x0, x1) = self.x.span(self.xs());
        let (y0, y1) = self.y.span(self.ys());
        let (x_span, y_span) = (x1 - x0, y1 - y0);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, TITLE_PX))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x, y)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x.label)
            .y_desc(&self.y.label)
            .label_style((FONT, LABEL_PX - 2))
            .axis_desc_style((FONT, LABEL_PX))
            .x_label_formatter(&|v| tick_in(*v, x_span))
            .y_label_formatter(&|v| tick_in(*v, y_span))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(err)?;
        for (k, s) in self.series.iter().enumerate() {
            let c = PALETTE[s.colour.unwrap_or(k) % PALETTE.len()];
            let pts = s.points.clone();
            let anno = match s.marker {
                Marker::Points => chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 2, c.filled())))
                    .map_err(err)?,
                Marker::Dashed => chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                    .map_err(err)?,
                Marker::Crosses => {
                    let crosses = pts.iter().map(|&p| Cross::new(p, 6, c.stroke_width(2)));
                    let anno = chart.draw_series(crosses).map_err(err)?;
                    if !s.name.is_empty() {
                        anno.label(&s.name)
                            .legend(move |(x, y)| Cross::new((x + 10, y), 6, c.stroke_width(2)));
                    }
                    continue;
                }
                Marker::Line | Marker::LinePoints => {
                    if s.marker == Marker::LinePoints {
                        chart
                            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                            .map_err(err)?;
                    }
                    chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                        .map_err(err)?
                }
            };
            if !s.name.is_empty() {
                anno.label(&s.name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            }
            let bars = s.points.iter().zip(&s.intervals);
            chart
                .draw_series(
                    bars.map(|(p, i)| {
                        ErrorBar::new_vertical(p.0, i.0, p.1, i.1, c.stroke_width(1), 6)
                    }),
                )
                .map_err(err)?;
        }
        for r in &self.references {
            let line = vec![(x0, r.y), (x1, r.y)];
            chart
                .draw_series(DashedLineSeries::new(line, 8, 5, BLACK.stroke_width(1)))
                .map_err(err)?
                .label(&r.name)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1))
                });
        }
        if self.series.len() + self.references.len() > 1 {
            chart
                .configure_series_labels()
                .label_font((FONT, LABEL_PX - 2))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(self.legend.position())
                .draw()
                .map_err(err)?;
        }
        Ok(())
    }
}

impl Figure for LineChart {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (x0, x1) = self.x.span(self.xs());
        let (y0, y1) = self.y.span(self.ys());
        // plotters labels only powers of ten on a log axis: a span within a decade got one label.
        let log = |lo: f64, hi: f64| {
            let (labelled, light) = log_ticks(lo, hi);
            (lo..hi)
                .log_scale()
                .with_key_points(labelled)
                .with_light_points(light)
        };
        match (self.x.log, self.y.log) {
            (false, false) => self.plot(root, x0..x1, y0..y1),
            (true, false) => self.plot(root, log(x0, x1), y0..y1),
            (false, true) => self.plot(root, x0..x1, log(y0, y1)),
            (true, true) => self.plot(root, log(x0, x1), log(y0, y1)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_axis_within_a_decade_gets_several_labels_and_a_wide_one_powers_of_ten() {
        let (labelled, light) = log_ticks(0.035, 0.16);
        assert_eq!(labelled, [0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]);
        assert_eq!(light, labelled);
        let (labelled, _) = log_ticks(5.0, 150.0);
        assert_eq!(labelled, [5.0, 10.0, 20.0, 50.0, 100.0]);
        let (labelled, light) = log_ticks(0.5, 2e4);
        assert_eq!(labelled, [1.0, 10.0, 100.0, 1e3, 1e4]);
        assert_eq!(light.len(), 5 + 9 * 4 + 2);
        assert_eq!(tick_in(-3e-17, 0.5), "0");
        assert_eq!(tick_in(0.1, 0.5), "0.1");
    }

    #[test]
    fn crosses_take_their_curves_colour_and_an_unnamed_series_stays_out_of_the_legend() {
        let mut cross = Series::new("", vec![(10.0, 0.5)], Marker::Crosses);
        cross.colour = Some(3);
        let mut named = Series::new("reference", vec![(20.0, 0.5)], Marker::Crosses);
        named.colour = Some(3);
        let chart = LineChart {
            title: "t".into(),
            x: Axis::log("cost (taps)"),
            y: Axis::linear("rate (1)"),
            series: vec![
                Series::new("curve", vec![(5.0, 0.1), (50.0, 0.9)], Marker::Line),
                cross,
                named,
            ],
            references: Vec::new(),
            size: (400, 300),
            legend: Legend::default(),
        };
        let px = super::super::rgb_pixels(&chart).unwrap();
        let red = px.chunks(3).filter(|p| p == &[214, 39, 40]).count();
        assert!(red > 10, "{red}");
        let svg = super::super::svg_text(&chart).unwrap();
        assert!(svg.contains("\nreference\n") && svg.contains("\ncurve\n"));
        assert_eq!(
            svg.matches("<text").count(),
            chart_texts(&svg),
            "no empty legend label"
        );
    }

    /// The `<text>` elements with something in them.
    fn chart_texts(svg: &str) -> usize {
        svg.split("<text")
            .skip(1)
            .filter(|t| {
                t.split('>')
                    .nth(1)
                    .is_some_and(|s| !s.trim().trim_end_matches("</text").is_empty())
            })
            .count()
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.001), "0.001");
        assert_eq!(tick(1e-4), "1e-4");
        assert_eq!(tick(250.0), "250");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(0.0), "0");
    }

    #[test]
    fn a_chart_draws_its_series_in_colour_and_its_labels_in_svg() {
        let chart = LineChart {
            title: "t".into(),
            x: Axis::log("cost (taps)"),
            y: Axis::linear("error (RMSE)"),
            series: vec![
                Series::new("a", vec![(1.0, 1.0), (100.0, 0.5)], Marker::LinePoints),
                Series::new("b", vec![(1.0, 0.2), (100.0, 0.1)], Marker::Dashed),
            ],
            references: vec![Reference {
                name: "level".into(),
                y: 0.3,
            }],
            size: (400, 300),
            legend: Legend::default(),
        };
        let px = super::super::rgb_pixels(&chart).unwrap();
        let blue = px.chunks(3).filter(|p| p == &[31, 119, 180]).count();
        assert!(blue > 50, "{blue}");
        let svg = super::super::svg_text(&chart).unwrap();
        for text in [
            "cost (taps)",
            "error (RMSE)",
            "\na\n",
            "\nb\n",
            "\nlevel\n",
            "\n100\n",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
    }
}
