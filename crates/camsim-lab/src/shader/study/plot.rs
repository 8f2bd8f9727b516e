//! Error-against-cost figures: log–log charts of (cost, error) series with a legend, ticks and
//! axis labels ([`crate::figure`]), PNG + SVG.

use crate::figure::{Axis, Legend, LineChart, Marker, write_figure};
use std::path::Path;

/// One curve: a name and its (cost, error) points (non-positive values are skipped).
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// `(cost, error)` points in cost order.
    pub points: Vec<(f64, f64)>,
}

/// The chart of `series`: x = `cost`, y = `error`, both log.
#[must_use]
pub fn log_log_chart(title: &str, series: &[Series], cost: &str, error: &str) -> LineChart {
    let positive = |s: &Series| {
        s.points
            .iter()
            .copied()
            .filter(|p| p.0 > 0.0 && p.1 > 0.0)
            .collect()
    };
    LineChart {
        title: title.to_owned(),
        x: Axis::log(cost),
        y: Axis::log(error),
        series: series
            .iter()
            .map(|s| crate::figure::Series::new(&s.name, positive(s), Marker::LinePoints))
            .collect(),
        references: Vec::new(),
        size: (680, 460),
        legend: Legend::UpperRight,
    }
}

/// Markdown caption: the axes (the legend is in the figure).
#[must_use]
pub fn legend(series: &[Series], cost: &str, error: &str) -> String {
    let names: Vec<&str> = series.iter().map(|s| s.name.as_str()).collect();
    format!(
        "log–log; x: {cost}, y: {error}; series: {}.",
        names.join(", ")
    )
}

/// Write the chart of `series` to `path` (`.png`) and beside it as `.svg`.
pub fn write_plot(
    path: &Path,
    title: &str,
    series: &[Series],
    cost: &str,
    error: &str,
) -> Result<(), String> {
    let stem = path.with_extension("");
    write_figure(&stem, &log_log_chart(title, series, cost, error))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_positive_points_are_left_out_and_the_caption_names_each_series() {
        let s = [Series {
            name: "a".into(),
            points: vec![(1.0, 1.0), (0.0, 2.0), (100.0, 0.01)],
        }];
        let chart = log_log_chart("t", &s, "taps", "RMSE");
        assert_eq!(chart.series[0].points.len(), 2);
        assert!(legend(&s, "taps", "RMSE").contains("series: a."));
    }
}
