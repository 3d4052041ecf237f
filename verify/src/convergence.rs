//! Experimental order of convergence (EOC), the way Trixi.jl's `convergence_test`
//! reports it: pairwise orders between successive refinement levels, plus one
//! least-squares order over the finest levels.

use crate::harness::{Cell, Table};

/// Errors of one quantity over a sequence of refinement levels and the orders
/// measured from them.
#[derive(Clone, Debug, PartialEq)]
pub struct Convergence {
    /// Resolution of each level (particle spacing h, or 1/N), in the order given.
    pub spacing: Vec<f64>,
    /// Error of each level, in the same order as `spacing`.
    pub error: Vec<f64>,
    /// Pairwise orders, `ln(e_k / e_{k+1}) / ln(h_k / h_{k+1})`; one fewer than
    /// the levels, NaN where either level is not a finite positive point.
    pub eoc: Vec<f64>,
    /// Least-squares slope of `ln e` against `ln h` over the `finest` levels
    /// with the smallest spacing; NaN if fewer than two of them are usable.
    pub fitted: f64,
    /// Number of finest levels the fitted order uses, clamped to `[2, n]`.
    pub finest: usize,
}

/// Measures orders of convergence from `error` against `spacing`.
///
/// Levels are taken pairwise in the order given (normally coarse to fine) for
/// [`Convergence::eoc`]. The fitted order uses the `finest` levels of smallest
/// spacing (`finest` is clamped to `[2, n]`), skipping levels whose spacing or
/// error is not finite and positive. If the two slices differ in length, the
/// extra entries of the longer one are ignored.
pub fn convergence(spacing: &[f64], error: &[f64], finest: usize) -> Convergence {
    let n = spacing.len().min(error.len());
    let spacing = spacing[..n].to_vec();
    let error = error[..n].to_vec();
    let usable = |k: usize| is_positive(spacing[k]) && is_positive(error[k]);

    let eoc = (1..n)
        .map(|k| {
            if usable(k - 1) && usable(k) {
                (error[k - 1] / error[k]).ln() / (spacing[k - 1] / spacing[k]).ln()
            } else {
                f64::NAN
            }
        })
        .collect();

    let finest = finest.clamp(2, n.max(2));
    let mut levels: Vec<usize> = (0..n).collect();
    levels.sort_by(|&a, &b| spacing[a].total_cmp(&spacing[b]));
    let fit_points: Vec<(f64, f64)> = levels
        .into_iter()
        .take(finest)
        .filter(|&k| usable(k))
        .map(|k| (spacing[k].ln(), error[k].ln()))
        .collect();
    let fitted = least_squares_slope(&fit_points);

    Convergence {
        spacing,
        error,
        eoc,
        fitted,
        finest,
    }
}

impl Convergence {
    /// An EOC table in Trixi.jl's layout: one row per level with its spacing,
    /// error and the order from the previous level (`n/a` on the first row),
    /// then a last row with the fitted order.
    pub fn to_table(
        &self,
        name: &str,
        caption: &str,
        spacing_label: &str,
        error_label: &str,
    ) -> Table {
        let mut rows: Vec<Vec<Cell>> = self
            .spacing
            .iter()
            .zip(&self.error)
            .enumerate()
            .map(|(k, (&h, &e))| {
                let order = if k == 0 { f64::NAN } else { self.eoc[k - 1] };
                vec![Cell::Sci(h), Cell::Sci(e), Cell::Fixed(order, 2)]
            })
            .collect();
        rows.push(vec![
            Cell::Text(format!("fit, finest {}", self.finest)),
            Cell::Text(String::new()),
            Cell::Fixed(self.fitted, 2),
        ]);
        Table {
            name: name.to_string(),
            caption: caption.to_string(),
            columns: vec![
                spacing_label.to_string(),
                error_label.to_string(),
                "EOC".to_string(),
            ],
            rows,
        }
    }
}

fn is_positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// Slope of the least-squares line through `points`; NaN with fewer than two
/// points or when all abscissae coincide.
fn least_squares_slope(points: &[(f64, f64)]) -> f64 {
    if points.len() < 2 {
        return f64::NAN;
    }
    let n = points.len() as f64;
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    if sxx > 0.0 {
        sxy / sxx
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn halvings(n: usize) -> Vec<f64> {
        (0..n).map(|k| 0.5f64.powi(k as i32)).collect()
    }

    #[test]
    fn exact_power_law_gives_exact_order() {
        let h = halvings(6);
        let e: Vec<f64> = h.iter().map(|h| 3.0 * h * h).collect();
        let c = convergence(&h, &e, 3);
        assert_eq!(c.eoc.len(), 5);
        for order in &c.eoc {
            assert!((order - 2.0).abs() < 1e-12, "pairwise order {order}");
        }
        assert!((c.fitted - 2.0).abs() < 1e-12, "fitted order {}", c.fitted);
        assert_eq!(c.finest, 3);
    }

    #[test]
    fn non_uniform_refinement_and_odd_order() {
        let h = [0.3, 0.1, 0.07, 0.02];
        let e: Vec<f64> = h.iter().map(|h: &f64| h.powf(1.5)).collect();
        let c = convergence(&h, &e, 10);
        assert!(c.eoc.iter().all(|o| (o - 1.5).abs() < 1e-12));
        assert!((c.fitted - 1.5).abs() < 1e-12);
        assert_eq!(c.finest, 4, "clamped to the number of levels");
    }

    #[test]
    fn coarse_noise_does_not_change_fit_over_finest_two() {
        let h = halvings(5);
        let mut e: Vec<f64> = h.iter().map(|h| h * h).collect();
        e[0] *= 7.0;
        e[1] *= 0.2;
        e[2] *= 3.0;
        let c = convergence(&h, &e, 2);
        assert!((c.fitted - 2.0).abs() < 1e-12, "fitted order {}", c.fitted);
        assert!(
            (c.eoc[0] - 2.0).abs() > 0.1,
            "noise shows in the coarse EOC"
        );
    }

    #[test]
    fn finest_is_chosen_by_spacing_not_position() {
        let h = [0.125, 0.25, 0.5, 1.0];
        let e = [1.0 / 64.0, 1.0 / 16.0, 5.0, 0.01];
        let c = convergence(&h, &e, 2);
        assert!((c.fitted - 2.0).abs() < 1e-12);
    }

    #[test]
    fn unusable_points_give_nan() {
        let c = convergence(&[0.1], &[0.01], 2);
        assert!(c.eoc.is_empty());
        assert!(c.fitted.is_nan());
        assert_eq!(c.finest, 2);

        let c = convergence(&[0.2, 0.1, 0.05], &[f64::NAN, 0.0, 1e-3], 2);
        assert!(c.eoc.iter().all(|o| o.is_nan()));
        assert!(c.fitted.is_nan());

        let c = convergence(&[], &[], 4);
        assert!(c.fitted.is_nan());
    }

    #[test]
    fn table_has_one_row_per_level_and_a_fit_row() {
        let h = halvings(3);
        let e: Vec<f64> = h.iter().map(|h| h * h).collect();
        let t = convergence(&h, &e, 2).to_table("eoc", "EOC of u", "h", "L2 error");
        assert_eq!(t.columns, ["h", "L2 error", "EOC"]);
        assert_eq!(t.rows.len(), 4);
        assert!(matches!(t.rows[0][2], Cell::Fixed(v, 2) if v.is_nan()));
        assert!(matches!(t.rows[3][2], Cell::Fixed(v, 2) if (v - 2.0).abs() < 1e-12));
    }
}
