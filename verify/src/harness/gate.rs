//! Gates: pass/fail checks of one measured number against a criterion.

/// What a measured value must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Criterion {
    AtLeast(f64),
    AtMost(f64),
    /// `|measured - expected| <= tolerance`.
    Within {
        expected: f64,
        tolerance: f64,
    },
    /// `|measured - expected| <= relative * |expected|`.
    WithinRelative {
        expected: f64,
        relative: f64,
    },
}

impl Criterion {
    pub fn is_met(&self, measured: f64) -> bool {
        if !measured.is_finite() {
            return false;
        }
        match *self {
            Criterion::AtLeast(bound) => measured >= bound,
            Criterion::AtMost(bound) => measured <= bound,
            Criterion::Within {
                expected,
                tolerance,
            } => (measured - expected).abs() <= tolerance,
            Criterion::WithinRelative { expected, relative } => {
                (measured - expected).abs() <= relative * expected.abs()
            }
        }
    }

    /// Human-readable form, e.g. `>= 1.70` or `1.570 +- 3%`.
    pub fn describe(&self) -> String {
        match *self {
            Criterion::AtLeast(b) => format!(">= {}", fmt_num(b)),
            Criterion::AtMost(b) => format!("<= {}", fmt_num(b)),
            Criterion::Within {
                expected,
                tolerance,
            } => format!("{} +- {}", fmt_num(expected), fmt_num(tolerance)),
            Criterion::WithinRelative { expected, relative } => {
                format!("{} +- {}%", fmt_num(expected), fmt_num(100.0 * relative))
            }
        }
    }
}

/// Formats a gate bound compactly: fixed notation for moderate magnitudes,
/// scientific otherwise.
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

/// A pass/fail check on one measured number.
#[derive(Clone, Debug)]
pub struct Gate {
    pub name: String,
    pub measured: f64,
    pub criterion: Criterion,
}

impl Gate {
    pub fn new(name: impl Into<String>, measured: f64, criterion: Criterion) -> Self {
        Self {
            name: name.into(),
            measured,
            criterion,
        }
    }

    pub fn passed(&self) -> bool {
        self.criterion.is_met(self.measured)
    }
}
