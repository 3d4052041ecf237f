//! The errors of the runs per configuration and their orders (Fig. 11),
//! shared by the gates and the report.

use super::plan::{spacing, Config};
use super::run::Run;
use crate::convergence::{convergence, Convergence};

/// The runs of every configuration, one per resolution.
pub struct Results {
    /// Particles per axis of the resolutions.
    pub levels: Vec<usize>,
    pub runs: Vec<(Config, Vec<Run>)>,
}

impl Results {
    /// The spacings dx = L/N of the resolutions.
    pub fn spacings(&self) -> Vec<f64> {
        self.levels.iter().map(|&n| spacing(n)).collect()
    }

    /// The runs of `cfg`, none where it did not run.
    pub fn find(&self, cfg: Config) -> &[Run] {
        self.runs
            .iter()
            .find(|(c, _)| *c == cfg)
            .map(|(_, r)| r.as_slice())
            .unwrap_or(&[])
    }

    /// The density errors of `cfg` per resolution, none where it did not run.
    pub fn errors(&self, cfg: Config) -> Vec<f64> {
        self.find(cfg).iter().map(|r| r.error).collect()
    }

    /// The index of resolution `n` among those run.
    pub fn level(&self, n: usize) -> Option<usize> {
        self.levels.iter().position(|&m| m == n)
    }
}

/// Pairwise orders of the errors `errors` on the spacings `h`.
pub fn orders(h: &[f64], errors: &[f64]) -> Convergence {
    convergence(h, errors, 2)
}

/// The order between the two finest levels, NaN with fewer than two.
pub fn finest_order(h: &[f64], errors: &[f64]) -> f64 {
    orders(h, errors).eoc.last().copied().unwrap_or(f64::NAN)
}
