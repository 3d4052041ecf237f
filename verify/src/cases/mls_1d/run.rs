//! The sigma sweep of `mls-1d` (Figs. 7-8): errors and neighbour counts
//! against sigma, and the smallest sigma at which every reconstruction on a
//! random cloud works.

use super::super::mls_accuracy::{cloud, measure, neighbour_counts, CloudKind, Quantity, SEED};
use super::plan::{sweep_step, threshold_seeds, SWEEP_N};
use crate::harness::Size;
use sphmls::{Cloud, Domain};

/// The sweeps of both cloud kinds over `sigmas` and the smallest working sigma.
pub(super) struct SigmaSweep {
    pub sigmas: Vec<f64>,
    pub uniform: Sweep,
    pub random: Sweep,
    /// The smallest working sigma for the main seed.
    pub main: f64,
    /// (min, mean, max) of the smallest working sigma over the threshold seeds.
    pub spread: (f64, f64, f64),
}

impl SigmaSweep {
    /// The sweep of `kind`.
    pub fn of(&self, kind: CloudKind) -> &Sweep {
        match kind {
            CloudKind::Uniform => &self.uniform,
            CloudKind::Random => &self.random,
        }
    }
}

/// The sigma sweep of Fig. 7 on [1, 3], the neighbour counts of Fig. 8, and
/// the smallest sigma at which every reconstruction on a random cloud works.
pub(super) fn sigma_sweep(size: Size) -> anyhow::Result<SigmaSweep> {
    let step = sweep_step(size);
    let steps = (2.0 / step).round() as usize;
    let sigmas: Vec<f64> = (0..=steps).map(|k| 1.0 + k as f64 * step).collect();
    let uniform = Sweep::run(CloudKind::Uniform, &sigmas)?;
    let random = Sweep::run(CloudKind::Random, &sigmas)?;
    let (main, spread) = smallest_working_sigma(size)?;
    Ok(SigmaSweep {
        sigmas,
        uniform,
        random,
        main,
        spread,
    })
}

/// Names of the five quantities of the sweep: three at the midpoints, two at the particles.
pub(super) const SWEEP_QUANTITIES: [&str; 5] = [
    "u (midpoints)",
    "u' (midpoints)",
    "u'' (midpoints)",
    "u' (particles)",
    "u'' (particles)",
];

/// The sweep of one cloud kind over sigma at N = `SWEEP_N`, quadratic basis:
/// the errors of `SWEEP_QUANTITIES` and the neighbour counts, each a list of
/// (sigma, value) (a sigma whose fit fails has no point).
pub(super) struct Sweep {
    pub errors: Vec<Vec<(f64, f64)>>,
    pub mean: Vec<(f64, f64)>,
    pub min: Vec<(f64, f64)>,
    pub max: Vec<(f64, f64)>,
}

impl Sweep {
    fn run(kind: CloudKind, sigmas: &[f64]) -> anyhow::Result<Sweep> {
        let mids: Vec<Quantity<1>> = (0..3).map(Quantity::derivative).collect();
        let parts: Vec<Quantity<1>> = (1..3).map(Quantity::derivative).collect();
        let mut errors: Vec<Vec<(f64, f64)>> = vec![Vec::new(); SWEEP_QUANTITIES.len()];
        let (mut mean, mut min, mut max) = (Vec::new(), Vec::new(), Vec::new());
        for &sigma in sigmas {
            let c = cloud::<1>(kind, SWEEP_N, sigma)?;
            let counts = sphmls::Neighbours::search(&c).map(|nb| neighbour_counts(&nb));
            if let Ok((me, mi, ma)) = counts {
                mean.push((sigma, me));
                min.push((sigma, mi as f64));
                max.push((sigma, ma as f64));
            }
            if let Ok((e, _)) = measure(&c, 2, &mids, &parts) {
                for (s, v) in errors
                    .iter_mut()
                    .zip(e.midpoints.iter().chain(&e.particles))
                {
                    s.push((sigma, *v));
                }
            }
        }
        Ok(Sweep {
            errors,
            mean,
            min,
            max,
        })
    }
}

/// Smallest sigma (on a grid of half the sweep step) above which every
/// reconstruction on a random cloud works: for the main seed, and
/// (min, mean, max) over several seeds.
fn smallest_working_sigma(size: Size) -> anyhow::Result<(f64, (f64, f64, f64))> {
    let step = sweep_step(size) / 2.0;
    let search = |seed: u64| -> anyhow::Result<f64> {
        let domain = Domain::periodic([0.0], [4.0])?;
        let works = |sigma: f64| -> anyhow::Result<bool> {
            let c = Cloud::jittered(domain.clone(), [SWEEP_N], sigma, 0.5, seed)?;
            Ok(measure(&c, 2, &[], &[]).is_ok())
        };
        // Walk down from sigma = 2 until the first failure.
        let mut sigma = 2.0;
        while sigma - step >= 0.5 - 1e-12 && works(sigma - step)? {
            sigma -= step;
        }
        Ok(sigma)
    };
    let main = search(SEED + SWEEP_N as u64)?;
    let values: Vec<f64> = (0..threshold_seeds(size))
        .map(|s| search(SEED + 1000 + s))
        .collect::<anyhow::Result<_>>()?;
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    Ok((main, (min, mean, max)))
}
