//! Histograms of values in `[lo, hi)` with an expected count per bin (p-values against uniform).

use super::lines::tick;
use super::{FONT, Figure, LABEL_PX, TITLE_PX, err};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Equal-width bins over `range` and, optionally, the count each bin should hold.
#[derive(Debug, Clone)]
pub struct Histogram {
    /// Title above the plot.
    pub title: String,
    /// x label with unit.
    pub x_label: String,
    /// The binned span.
    pub range: (f64, f64),
    /// Counts per bin, left to right.
    pub counts: Vec<u64>,
    /// The expected count per bin and its legend name (a dashed line).
    pub expected: Option<(f64, String)>,
    /// Width and height in pixels.
    pub size: (u32, u32),
}

impl Histogram {
    /// `values` binned into `bins` equal bins over `range` (values outside are dropped).
    #[must_use]
    pub fn of(values: &[f64], range: (f64, f64), bins: usize) -> Vec<u64> {
        let mut counts = vec![0u64; bins.max(1)];
        let width = (range.1 - range.0) / counts.len() as f64;
        for v in values.iter().filter(|v| (range.0..=range.1).contains(*v)) {
            let k = (((v - range.0) / width) as usize).min(counts.len() - 1);
            counts[k] += 1;
        }
        counts
    }
}

impl Figure for Histogram {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (lo, hi) = self.range;
        let top = self.counts.iter().copied().max().unwrap_or(1) as f64;
        let top = top.max(self.expected.as_ref().map_or(0.0, |e| e.0)) * 1.15 + 1.0;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, TITLE_PX))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc(&self.x_label)
            .y_desc("count (entries per bin)")
            .label_style((FONT, LABEL_PX - 2))
            .axis_desc_style((FONT, LABEL_PX))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(err)?;
        let width = (hi - lo) / self.counts.len().max(1) as f64;
        let fill = RGBColor(31, 119, 180);
        chart
            .draw_series(self.counts.iter().enumerate().map(|(k, &c)| {
                let x = lo + k as f64 * width;
                Rectangle::new([(x, 0.0), (x + width, c as f64)], fill.mix(0.75).filled())
            }))
            .map_err(err)?
            .label("observed")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], fill.filled()));
        if let Some((level, name)) = &self.expected {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(lo, *level), (hi, *level)],
                    8,
                    5,
                    BLACK.stroke_width(2),
                ))
                .map_err(err)?
                .label(name)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
            chart
                .configure_series_labels()
                .label_font((FONT, LABEL_PX - 2))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(err)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_fall_in_their_bins_and_the_top_edge_counts() {
        assert_eq!(
            Histogram::of(&[0.0, 0.05, 0.5, 1.0, 2.0], (0.0, 1.0), 10),
            [2, 0, 0, 0, 0, 1, 0, 0, 0, 1]
        );
    }
}
