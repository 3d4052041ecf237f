//! Time series of the periodic 3D cases (`tgv-3d`, `hit`): the flow
//! statistics of `sphmls::turbulence` sampled during a run, the dissipation
//! rate `-dEk/dt` from them, their CSV file, and their form as checkpoint
//! data (so a resumed run keeps the samples taken before it stopped); on
//! several ranks, reduced over them.

use crate::drive::{CaseData, OnRanks, Stepper};
use crate::harness::{Criterion, Gate};
use anyhow::Context as _;
use sphmls::diagnostics::totals;
use sphmls::parallel::{RankSimulation, Ranks};
use sphmls::turbulence::{velocity_gradients, FlowStatistics, Tensor};
use sphmls::Simulation;
use std::fmt::Write as _;
use std::path::Path;

/// One sample of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub stats: FlowStatistics,
    /// `sum_i V_i rho_i` and `sum_i V_i rho_i E_i`.
    pub mass: f64,
    pub energy: f64,
}

impl Sample {
    /// The sample of the current state, with the MLS velocity gradients `grads`.
    pub fn of(sim: &Simulation<3>, grads: &[Tensor]) -> Self {
        let totals = totals(&sim.cloud, &sim.states);
        Self {
            t: sim.time,
            stats: FlowStatistics::with_gradients(sim, grads),
            mass: totals.mass,
            energy: totals.energy,
        }
    }
}

impl Sample {
    /// The sample of the current state of a run on several ranks, `grads`
    /// the velocity gradients of the rank's own particles
    /// ([`RankSimulation::velocity_gradients`]): sums over the own
    /// particles reduced over `ranks` (every rank calls it and gets the same).
    pub fn on_ranks(
        sim: &RankSimulation<3>,
        grads: &[Tensor],
        ranks: &(impl Ranks + ?Sized),
    ) -> Self {
        let totals = sim.totals(ranks);
        Self {
            t: sim.time,
            stats: sim.flow_statistics(grads, ranks),
            mass: totals.mass,
            energy: totals.energy,
        }
    }
}

/// A 3D run whose flow statistics are sampled, in one process or on the
/// ranks of a run on several, where every rank samples alike (the sums
/// reduced over the ranks) and gets the same.
pub trait Sampled: Stepper<3> {
    /// The solver's name of the run's reading.
    fn reading(&self) -> String;
    /// The statistics of the state now.
    fn sample(&self) -> Sample;
}

impl Sampled for Simulation<3> {
    fn reading(&self) -> String {
        self.options.reading().to_string()
    }
    fn sample(&self) -> Sample {
        Sample::of(self, &velocity_gradients(self))
    }
}

impl Sampled for OnRanks<3> {
    fn reading(&self) -> String {
        self.sim.options().reading().to_string()
    }
    fn sample(&self) -> Sample {
        let grads = self.sim.velocity_gradients(&*self.ranks);
        Sample::on_ranks(&self.sim, &grads, &*self.ranks)
    }
}

/// Numbers per sample in checkpoint data.
const SAMPLE_LEN: usize = 14;

impl Sample {
    /// The sample as numbers: t, the [`FlowStatistics`] in declaration
    /// order, mass, energy.
    fn to_data(self) -> [f64; SAMPLE_LEN] {
        let f = self.stats;
        [
            self.t,
            f.kinetic_energy,
            f.enstrophy,
            f.viscous_dissipation,
            f.solenoidal_dissipation,
            f.dilatational_dissipation,
            f.pressure_dilatation,
            f.u_rms,
            f.turbulent_mach,
            f.density_rms,
            f.temperature_rms,
            f.max_mach,
            self.mass,
            self.energy,
        ]
    }

    /// The inverse of [`Sample::to_data`].
    fn from_data(d: &[f64; SAMPLE_LEN]) -> Self {
        Self {
            t: d[0],
            stats: FlowStatistics {
                kinetic_energy: d[1],
                enstrophy: d[2],
                viscous_dissipation: d[3],
                solenoidal_dissipation: d[4],
                dilatational_dissipation: d[5],
                pressure_dilatation: d[6],
                u_rms: d[7],
                turbulent_mach: d[8],
                density_rms: d[9],
                temperature_rms: d[10],
                max_mach: d[11],
            },
            mass: d[12],
            energy: d[13],
        }
    }
}

/// `data` with the series `samples`: each sample's [`SAMPLE_LEN`] numbers, row after row.
pub fn with_samples(data: CaseData, samples: &[Sample]) -> CaseData {
    data.with_rows("samples", samples.iter().map(|s| s.to_data()))
}

/// The samples [`with_samples`] put in `data`; `None` if the series is missing or damaged.
pub fn samples(data: &CaseData) -> Option<Vec<Sample>> {
    let rows = data.rows::<SAMPLE_LEN>("samples")?;
    Some(rows.iter().map(Sample::from_data).collect())
}

/// `-dEk/dt` at each sample: centred differences inside, one-sided at the ends.
pub fn dissipation_rate(samples: &[Sample]) -> Vec<f64> {
    let n = samples.len();
    (0..n)
        .map(|k| {
            if n < 2 {
                return f64::NAN;
            }
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            -(samples[b].stats.kinetic_energy - samples[a].stats.kinetic_energy)
                / (samples[b].t - samples[a].t)
        })
        .collect()
}

/// The largest rise of the kinetic energy between consecutive samples,
/// relative to the initial kinetic energy (zero or below for a monotonic decay).
pub fn largest_energy_rise(samples: &[Sample]) -> f64 {
    let e0 = samples.first().map_or(f64::NAN, |s| s.stats.kinetic_energy);
    samples
        .windows(2)
        .map(|w| (w[1].stats.kinetic_energy - w[0].stats.kinetic_energy) / e0)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The gates of a decaying periodic flow named `name`: a monotonic decay
/// (the largest rise of Ek between samples over Ek(0) at most `rise`) and
/// total mass and energy conserved to `drift` (round-off on a periodic
/// lattice with the symmetric area).
pub fn decay_gates(name: &str, samples: &[Sample], rise: f64, drift: f64) -> Vec<Gate> {
    let (dm, de) = conservation_drift(samples);
    vec![
        Gate::new(
            format!("{name}: largest rise of Ek between samples / Ek(0) (monotonic decay)"),
            largest_energy_rise(samples),
            Criterion::AtMost(rise),
        ),
        Gate::new(
            format!("{name}: relative drift of total mass"),
            dm,
            Criterion::AtMost(drift),
        ),
        Gate::new(
            format!("{name}: relative drift of total energy"),
            de,
            Criterion::AtMost(drift),
        ),
    ]
}

/// The largest relative drift of total mass and of total energy from the
/// first sample.
pub fn conservation_drift(samples: &[Sample]) -> (f64, f64) {
    let Some(first) = samples.first() else {
        return (f64::NAN, f64::NAN);
    };
    samples.iter().fold((0.0f64, 0.0f64), |(m, e), s| {
        (
            m.max((s.mass / first.mass - 1.0).abs()),
            e.max((s.energy / first.energy - 1.0).abs()),
        )
    })
}

/// Writes the time series as CSV: time (and `t / tau` when `tau` is given),
/// every [`FlowStatistics`] field, `-dEk/dt`, total mass and energy.
pub fn write_csv(path: &Path, samples: &[Sample], tau: Option<f64>) -> anyhow::Result<()> {
    let rate = dissipation_rate(samples);
    let mut csv = String::from("t,");
    if tau.is_some() {
        csv.push_str("t_over_tau,");
    }
    csv.push_str(
        "kinetic_energy,minus_dEk_dt,enstrophy,viscous_dissipation,solenoidal_dissipation,\
         dilatational_dissipation,pressure_dilatation,u_rms,turbulent_mach,density_rms,\
         temperature_rms,max_mach,mass,energy\n",
    );
    for (s, r) in samples.iter().zip(&rate) {
        let f = &s.stats;
        let _ = write!(csv, "{:e},", s.t);
        if let Some(tau) = tau {
            let _ = write!(csv, "{:e},", s.t / tau);
        }
        let _ = writeln!(
            csv,
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            f.kinetic_energy,
            r,
            f.enstrophy,
            f.viscous_dissipation,
            f.solenoidal_dissipation,
            f.dilatational_dissipation,
            f.pressure_dilatation,
            f.u_rms,
            f.turbulent_mach,
            f.density_rms,
            f.temperature_rms,
            f.max_mach,
            s.mass,
            s.energy
        );
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, csv).with_context(|| format!("writing {}", path.display()))
}

/// The first maximum of `values` over `times`, refined by the parabola
/// through it and its neighbours: `(time, value)`.
pub fn peak(times: &[f64], values: &[f64]) -> (f64, f64) {
    let Some(k) = (0..values.len())
        .filter(|&k| values[k].is_finite())
        .max_by(|&a, &b| values[a].total_cmp(&values[b]))
    else {
        return (f64::NAN, f64::NAN);
    };
    if k == 0 || k + 1 >= values.len() {
        return (times[k], values[k]);
    }
    let (y0, y1, y2) = (values[k - 1], values[k], values[k + 1]);
    let h = 0.5 * (times[k + 1] - times[k - 1]);
    let curvature = y0 - 2.0 * y1 + y2;
    if curvature >= 0.0 {
        return (times[k], y1);
    }
    let s = 0.5 * (y0 - y2) / curvature;
    (times[k] + s * h, y1 - 0.25 * (y0 - y2) * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_of_a_sampled_parabola_is_exact() {
        let t: Vec<f64> = (0..21).map(|k| k as f64 * 0.5).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 - (t - 4.3f64).powi(2)).collect();
        let (tp, yp) = peak(&t, &y);
        assert!((tp - 4.3).abs() < 1e-12 && (yp - 3.0).abs() < 1e-12);
        let (tp, _) = peak(&t, &t);
        assert_eq!(tp, 10.0);
    }

    #[test]
    fn samples_read_back_from_checkpoint_data() {
        let sample = |k: f64| Sample {
            t: 0.5 * k,
            stats: FlowStatistics {
                kinetic_energy: 1.0 + k,
                enstrophy: 2.0 + k,
                viscous_dissipation: 3.0 + k,
                solenoidal_dissipation: 4.0 + k,
                dilatational_dissipation: 5.0 + k,
                pressure_dilatation: 6.0 + k,
                u_rms: 7.0 + k,
                turbulent_mach: 8.0 + k,
                density_rms: 9.0 + k,
                temperature_rms: 10.0 + k,
                max_mach: 11.0 + k,
            },
            mass: 12.0 + k,
            energy: 13.0 + k,
        };
        let samples = [sample(0.0), sample(1.0), sample(2.0)];
        let data = with_samples(CaseData::new(), &samples);
        assert_eq!(super::samples(&data).unwrap(), samples);
        let values = data.series("samples").unwrap();
        let cut = CaseData::new().with("samples", values[..20].iter().copied());
        assert!(super::samples(&cut).is_none());
        assert!(super::samples(&CaseData::new()).is_none());
    }
}
