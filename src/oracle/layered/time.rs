//! The shutter's time density: a piecewise-linear pdf, its exact CDF and its shifts.

/// The shutter's time density as a piecewise-linear pdf over sorted knots `(t_s, pdf_per_s)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDensity {
    knots: Vec<(f64, f64)>,
}

impl TimeDensity {
    /// A density from knots; normalised here so that it integrates to 1. `None` if fewer than two
    /// knots, unsorted times, a negative or non-finite value, or zero mass.
    #[must_use]
    pub fn from_knots(knots: Vec<(f64, f64)>) -> Option<Self> {
        if knots.len() < 2
            || knots
                .windows(2)
                .any(|w| w[1].0.partial_cmp(&w[0].0).is_none_or(|o| o.is_lt()))
            || knots
                .iter()
                .any(|k| !k.0.is_finite() || !k.1.is_finite() || k.1 < 0.0)
        {
            return None;
        }
        let mass: f64 = knots
            .windows(2)
            .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
            .sum();
        if mass.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        Some(Self {
            knots: knots.into_iter().map(|(t, p)| (t, p / mass)).collect(),
        })
    }
    /// The box density on `[open_s, close_s]`.
    #[must_use]
    pub(crate) fn uniform(open_s: f64, close_s: f64) -> Option<Self> {
        Self::from_knots(vec![(open_s, 1.0), (close_s, 1.0)])
    }
    /// The knots `(t_s, pdf_per_s)`, normalised.
    #[must_use]
    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }
    /// `[open, close]`, seconds.
    #[must_use]
    pub fn support_s(&self) -> (f64, f64) {
        (self.knots[0].0, self.knots[self.knots.len() - 1].0)
    }
    /// The density at `t_s`, per second (0 outside the support).
    #[must_use]
    pub fn pdf(&self, t_s: f64) -> f64 {
        let (a, b) = self.support_s();
        if t_s < a || t_s > b {
            return 0.0;
        }
        for w in self.knots.windows(2) {
            if t_s <= w[1].0 {
                let span = w[1].0 - w[0].0;
                if span <= 0.0 {
                    return w[1].1;
                }
                let u = (t_s - w[0].0) / span;
                return w[0].1 + u * (w[1].1 - w[0].1);
            }
        }
        0.0
    }
    /// The same density shifted by `dt_s` seconds.
    #[must_use]
    pub(crate) fn shifted(&self, dt_s: f64) -> Self {
        Self {
            knots: self.knots.iter().map(|&(t, p)| (t + dt_s, p)).collect(),
        }
    }
    /// The exact CDF at `t_s` (the piecewise-linear density integrated piece by piece).
    #[must_use]
    pub(crate) fn cdf(&self, t_s: f64) -> f64 {
        let mut acc = 0.0;
        for w in self.knots.windows(2) {
            let ((a, pa), (b, pb)) = (w[0], w[1]);
            if t_s <= a {
                break;
            }
            let e = t_s.min(b);
            let slope = if b > a { (pb - pa) / (b - a) } else { 0.0 };
            acc += pa * (e - a) + 0.5 * slope * (e - a) * (e - a);
        }
        acc.clamp(0.0, 1.0)
    }
    /// Shutter mass in `[a_s, b_s]`.
    #[must_use]
    pub(crate) fn mass_between(&self, a_s: f64, b_s: f64) -> f64 {
        (self.cdf(b_s) - self.cdf(a_s)).max(0.0)
    }
    /// Upper bound of the pdf (its largest knot value).
    #[must_use]
    pub(crate) fn max_pdf(&self) -> f64 {
        self.knots.iter().fold(0.0, |m, k| m.max(k.1))
    }
}

#[cfg(test)]
mod tests {
    use super::TimeDensity;

    #[test]
    fn knots_are_normalised_to_unit_mass() {
        let d = TimeDensity::from_knots(vec![(0.0, 5.0), (2.0, 5.0)]).unwrap();
        assert_eq!(d.knots(), &[(0.0, 0.5), (2.0, 0.5)]);
        assert_eq!(d, TimeDensity::uniform(0.0, 2.0).unwrap());
        assert_eq!(d.support_s(), (0.0, 2.0));
        assert_eq!(d.max_pdf(), 0.5);
    }

    #[test]
    fn triangle_pdf_and_cdf_are_the_closed_forms() {
        // Peak 1 at t = 1 s: pdf = t, cdf = t²/2 on [0, 1].
        let d = TimeDensity::from_knots(vec![(0.0, 0.0), (1.0, 4.0), (2.0, 0.0)]).unwrap();
        assert_eq!(d.pdf(0.5), 0.5);
        assert_eq!(d.pdf(1.5), 0.5);
        assert_eq!(d.pdf(-0.1), 0.0);
        assert_eq!(d.pdf(2.1), 0.0);
        assert_eq!(d.cdf(0.5), 0.125);
        assert_eq!(d.cdf(1.0), 0.5);
        assert_eq!(d.cdf(1.5), 0.875);
        assert_eq!(d.cdf(9.0), 1.0);
        assert_eq!(d.mass_between(0.5, 1.5), 0.75);
        assert_eq!(d.mass_between(1.5, 0.5), 0.0);
    }

    #[test]
    fn shifting_moves_the_support_and_keeps_the_values() {
        let d = TimeDensity::uniform(0.0, 1.0).unwrap().shifted(0.25);
        assert_eq!(d.support_s(), (0.25, 1.25));
        assert_eq!(d.cdf(0.75), 0.5);
    }

    #[test]
    fn invalid_knots_are_refused() {
        assert!(TimeDensity::from_knots(vec![(0.0, 1.0)]).is_none());
        assert!(TimeDensity::from_knots(vec![(1.0, 1.0), (0.0, 1.0)]).is_none());
        assert!(TimeDensity::from_knots(vec![(0.0, -1.0), (1.0, 1.0)]).is_none());
        assert!(TimeDensity::from_knots(vec![(0.0, 0.0), (1.0, 0.0)]).is_none());
        assert!(TimeDensity::from_knots(vec![(0.0, f64::NAN), (1.0, 1.0)]).is_none());
        assert!(TimeDensity::uniform(1.0, 1.0).is_none());
    }
}
