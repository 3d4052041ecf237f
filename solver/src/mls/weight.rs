//! MLS weight functions `W(q)`, `q = |x_j - x_i| / h_i`, with support `q < 2`.

/// The weight of the diagonal matrix `W_MLS` of eqs. (12)-(13).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Weight {
    /// The cubic spline (M4): `1 - 1.5 q² + 0.75 q³` for q < 1, `0.25 (2 - q)³`
    /// for 1 <= q < 2. DESIGN.md 2.1 **[choice]**: the paper cites the
    /// exponential weight of its ref. [36] without giving it.
    #[default]
    CubicSpline,
    /// A truncated Gaussian `(exp(-(q/c)²) - exp(-(2/c)²)) / (1 - exp(-(2/c)²))`
    /// with c = 0.75 (2/c = 2.67), as in the finite-volume MLS of the paper's ref. [36].
    Exponential,
}

impl Weight {
    /// `W(q)`, zero for `q >= 2`.
    #[inline(always)]
    pub fn eval(self, q: f64) -> f64 {
        match self {
            Weight::CubicSpline => {
                if q < 1.0 {
                    1.0 - 1.5 * q * q + 0.75 * q * q * q
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    0.25 * t * t * t
                } else {
                    0.0
                }
            }
            Weight::Exponential => {
                if q < 2.0 {
                    const C: f64 = 0.75;
                    let floor = (-(2.0f64 / C).powi(2)).exp();
                    ((-(q / C).powi(2)).exp() - floor) / (1.0 - floor)
                } else {
                    0.0
                }
            }
        }
    }

    /// Parses `cubic-spline` or `exponential`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "cubic-spline" | "cubic" | "m4" => Some(Weight::CubicSpline),
            "exponential" | "gaussian" => Some(Weight::Exponential),
            _ => None,
        }
    }

    /// Every weight, the default first.
    pub const ALL: [Self; 2] = [Weight::CubicSpline, Weight::Exponential];

    /// The name [`Weight::from_name`] accepts.
    pub const fn name(self) -> &'static str {
        match self {
            Weight::CubicSpline => "cubic-spline",
            Weight::Exponential => "exponential",
        }
    }

    /// How a reading names it.
    pub const fn label(self) -> &'static str {
        match self {
            Weight::CubicSpline => "cubic-spline weight",
            Weight::Exponential => "exponential weight",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_continuous_and_compact() {
        for w in Weight::ALL {
            assert!((w.eval(0.0) - 1.0).abs() < 1e-15);
            assert!(w.eval(2.0).abs() < 1e-15 && w.eval(2.5) == 0.0);
            assert!(w.eval(1.999_999).abs() < 1e-6);
            let left = w.eval(1.0 - 1e-12);
            let right = w.eval(1.0 + 1e-12);
            assert!((left - right).abs() < 1e-10);
            assert!(w.eval(0.5) > w.eval(1.5));
        }
        assert!((Weight::CubicSpline.eval(1.0) - 0.25).abs() < 1e-15);
    }
}
