//! Typed case parameters: the key a case declares and reads them by, and
//! the kinds of value `--set` may give them.

use std::marker::PhantomData;

/// The name and value type of a case parameter: the one key by which a case
/// declares it ([`ParamSpec::name`] is [`Param::name`]) and reads it
/// ([`Context::get`]), so a read cannot name an undeclared parameter.
#[derive(Debug)]
pub struct Param<T> {
    name: &'static str,
    value: PhantomData<fn() -> T>,
}

impl<T> Clone for Param<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Param<T> {}

impl<T> Param<T> {
    /// The parameter `name` of values `T`.
    pub const fn new(name: &'static str) -> Self {
        Param {
            name,
            value: PhantomData,
        }
    }

    /// Its name on the command line, e.g. `sigma`.
    pub const fn name(&self) -> &'static str {
        self.name
    }
}

/// The value type of a [`Param`], read from its command-line text.
pub trait ParamValue: Sized {
    /// The value `text` stands for; `None` if it stands for none (values
    /// have passed their [`ParamKind::check`] before a case reads them).
    fn parse(text: &str) -> Option<Self>;
}

impl ParamValue for f64 {
    fn parse(text: &str) -> Option<Self> {
        text.parse().ok()
    }
}

impl ParamValue for i64 {
    fn parse(text: &str) -> Option<Self> {
        text.parse().ok()
    }
}

impl ParamValue for String {
    fn parse(text: &str) -> Option<Self> {
        Some(text.to_string())
    }
}

/// Options of the solver read by their `from_name`.
macro_rules! by_name {
    ($($t:ty),*) => {
        $(impl ParamValue for $t {
            fn parse(text: &str) -> Option<Self> {
                <$t>::from_name(text)
            }
        })*
    };
}

by_name!(
    sphmls::AreaForm,
    sphmls::Reconstruction,
    sphmls::FaceGradient,
    sphmls::JumpResidual,
    sphmls::RiemannSolver,
    sphmls::boundary::NoSlipGhosts,
    sphmls::forces::WallFit
);

/// A parameter a case accepts on the command line (`--set NAME=VALUE`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name used on the command line, e.g. `sigma`.
    pub name: &'static str,
    /// What overriding the parameter does, in one line (shown by `verify list`).
    pub help: &'static str,
    /// Type, default and allowed values.
    pub kind: ParamKind,
    /// What the case does when the parameter is not set, where that is not
    /// simply the default value (e.g. "every resolution of the size").
    pub unset: Option<&'static str>,
}

/// The type of a [`ParamSpec`], its default and its allowed values. Bounds are
/// inclusive; an open end is `f64::INFINITY` / `f64::NEG_INFINITY` or
/// `i64::MAX` / `i64::MIN`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// A finite floating-point number in `[min, max]`.
    Float { default: f64, min: f64, max: f64 },
    /// An integer in `[min, max]`.
    Int { default: i64, min: i64, max: i64 },
    /// One of a fixed set of words.
    Choice {
        default: &'static str,
        options: &'static [&'static str],
    },
}

impl ParamKind {
    /// Checks a value given on the command line (surrounding blanks ignored);
    /// the error says what is allowed, e.g. `must lie in [0.1, 4]`.
    pub fn check(&self, value: &str) -> Result<(), String> {
        let value = value.trim();
        let allowed = self.allowed();
        match *self {
            ParamKind::Float { min, max, .. } => match value.parse::<f64>() {
                Ok(v) if v.is_finite() && (min..=max).contains(&v) => Ok(()),
                Ok(v) if v.is_finite() => Err(format!("must lie in {allowed}")),
                _ => Err(format!("expected a finite number in {allowed}")),
            },
            ParamKind::Int { min, max, .. } => match value.parse::<i64>() {
                Ok(v) if (min..=max).contains(&v) => Ok(()),
                Ok(_) => Err(format!("must lie in {allowed}")),
                Err(_) => Err(format!("expected an integer in {allowed}")),
            },
            ParamKind::Choice { options, .. } => {
                if options.contains(&value) {
                    Ok(())
                } else {
                    Err(format!("expected {allowed}"))
                }
            }
        }
    }

    /// The allowed values: an interval such as `[0.1, 4]` or `[1, inf)`, or
    /// `one of a, b, c`.
    pub fn allowed(&self) -> String {
        match *self {
            ParamKind::Float { min, max, .. } => interval(
                (min > f64::NEG_INFINITY).then(|| fmt_exact(min)),
                (max < f64::INFINITY).then(|| fmt_exact(max)),
            ),
            ParamKind::Int { min, max, .. } => interval(
                (min > i64::MIN).then(|| min.to_string()),
                (max < i64::MAX).then(|| max.to_string()),
            ),
            ParamKind::Choice { options, .. } => format!("one of {}", options.join(", ")),
        }
    }

    /// Type, allowed values and default in a few words, e.g.
    /// `float in [0.1, 4], default 1.5`.
    pub fn describe(&self) -> String {
        match *self {
            ParamKind::Float { default, .. } => {
                format!(
                    "float in {}, default {}",
                    self.allowed(),
                    fmt_exact(default)
                )
            }
            ParamKind::Int { default, .. } => {
                format!("integer in {}, default {default}", self.allowed())
            }
            ParamKind::Choice { default, .. } => format!("{}, default {default}", self.allowed()),
        }
    }
}

/// The shortest text that reads back as `v`: `0.1`, `1000`, `1e-9`.
fn fmt_exact(v: f64) -> String {
    if v == 0.0 || (1e-3..1e4).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An inclusive interval with optional ends: `[a, b]`, `[a, inf)`, `(-inf, b]`.
fn interval(min: Option<String>, max: Option<String>) -> String {
    format!(
        "{}, {}",
        min.map_or("(-inf".to_string(), |m| format!("[{m}")),
        max.map_or("inf)".to_string(), |m| format!("{m}]"))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIGMA: ParamKind = ParamKind::Float {
        default: 1.5,
        min: 0.1,
        max: 4.0,
    };

    #[test]
    fn parameter_values_are_checked_against_their_kind() {
        assert_eq!(SIGMA.check("0.1"), Ok(()));
        assert_eq!(SIGMA.check(" 4 "), Ok(()));
        assert_eq!(SIGMA.check("-1"), Err("must lie in [0.1, 4]".into()));
        assert_eq!(
            SIGMA.check("abc"),
            Err("expected a finite number in [0.1, 4]".into())
        );
        assert!(SIGMA.check("NaN").is_err());
        let open = ParamKind::Float {
            default: 5.0,
            min: 1e-9,
            max: f64::INFINITY,
        };
        assert!(open.check("inf").is_err());
        assert_eq!(open.check("1e300"), Ok(()));
        assert_eq!(open.describe(), "float in [1e-9, inf), default 5");

        let degree = ParamKind::Int {
            default: 2,
            min: 1,
            max: 3,
        };
        assert_eq!(degree.check("3"), Ok(()));
        assert_eq!(degree.check("4"), Err("must lie in [1, 3]".into()));
        assert_eq!(
            degree.check("2.0"),
            Err("expected an integer in [1, 3]".into())
        );
        let below = ParamKind::Int {
            default: 0,
            min: i64::MIN,
            max: 0,
        };
        assert_eq!(below.describe(), "integer in (-inf, 0], default 0");

        let flux = ParamKind::Choice {
            default: "rusanov",
            options: &["rusanov", "hllc"],
        };
        assert_eq!(flux.check("hllc"), Ok(()));
        assert_eq!(
            flux.check("roe"),
            Err("expected one of rusanov, hllc".into())
        );
        assert_eq!(flux.describe(), "one of rusanov, hllc, default rusanov");
        assert_eq!(SIGMA.describe(), "float in [0.1, 4], default 1.5");
    }
}
