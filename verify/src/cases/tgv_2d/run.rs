//! One tgv-2d run: the time loop with its samples, |u| maps and checkpoints.

use super::plan::{Plan, Variant, SAMPLE, U0};
use super::setup::{exact_energy, exact_speed, problem};
use crate::drive::{CaseData, Driver, End, Outcome};
use crate::harness::Context;
use sphmls::{AreaForm, Simulation};
use std::time::Instant;

/// One sample of the time series: kinetic energy and maximum speed
/// normalised by their initial values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub max_speed: f64,
    pub energy: f64,
    /// Minimum neighbour distance over the mean spacing.
    pub min_distance: f64,
}

/// A |u| map: its time and (x, y, |u|) per particle.
pub type Map = (f64, Vec<(f64, f64, f64)>);

pub struct Run {
    pub n: usize,
    pub re: f64,
    pub samples: Vec<Sample>,
    /// |u| maps with particle positions at t = 0, 1, 2 (those reached).
    pub maps: Vec<Map>,
    pub wall: f64,
    pub steps: usize,
    /// Why the run stopped before its end (a non-physical state, a singular
    /// fit), if it did.
    pub failure: Option<String>,
}

impl Run {
    /// Relative error of the normalised kinetic energy at time t (the sample nearest t).
    pub fn energy_error(&self, t: f64) -> f64 {
        self.at(t)
            .map_or(f64::NAN, |s| s.energy / exact_energy(s.t, self.re) - 1.0)
    }
    pub fn speed_error(&self, t: f64) -> f64 {
        self.at(t)
            .map_or(f64::NAN, |s| s.max_speed / exact_speed(s.t, self.re) - 1.0)
    }
    fn at(&self, t: f64) -> Option<&Sample> {
        self.samples.iter().find(|s| (s.t - t).abs() < 1e-9)
    }

    /// The relative kinetic-energy error of every sample, as (t, error).
    pub fn energy_errors(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.samples
            .iter()
            .map(|s| (s.t, s.energy / exact_energy(s.t, self.re) - 1.0))
    }

    /// The largest |relative kinetic-energy error| over the samples.
    pub fn max_energy_error(&self) -> f64 {
        self.energy_errors()
            .map(|(_, e)| e.abs())
            .fold(0.0, f64::max)
    }

    /// The first sample time at which |relative kinetic-energy error|
    /// exceeds `bound`, if any.
    pub fn first_time_above(&self, bound: f64) -> Option<f64> {
        self.energy_errors()
            .find(|(_, e)| e.abs() > bound)
            .map(|(t, _)| t)
    }
    pub fn min_distance(&self) -> f64 {
        self.samples
            .iter()
            .map(|s| s.min_distance)
            .fold(f64::INFINITY, f64::min)
    }
}

fn sample(sim: &Simulation<2>, e0: f64) -> Sample {
    let gas = sim.options.gas;
    let mut energy = 0.0;
    let mut volume = 0.0;
    let mut max_speed: f64 = 0.0;
    for (u, v) in sim.states.iter().zip(&sim.cloud.volume) {
        let p = gas.primitive(u);
        let s2 = p.u[0] * p.u[0] + p.u[1] * p.u[1];
        energy += v * 0.5 * p.rho * s2;
        volume += v;
        max_speed = max_speed.max(s2.sqrt());
    }
    let nb = &sim.geometry().neighbours;
    let mean_spacing = (volume / sim.cloud.len() as f64).sqrt();
    let mut min_d = f64::INFINITY;
    for i in 0..sim.cloud.len() {
        for (&j, s) in nb.of(i).iter().zip(nb.separations(i)) {
            if j as usize != i {
                min_d = min_d.min((s[0] * s[0] + s[1] * s[1]).sqrt());
            }
        }
    }
    Sample {
        t: sim.time,
        max_speed: max_speed / U0,
        energy: energy / volume / e0.max(f64::MIN_POSITIVE),
        min_distance: min_d / mean_spacing,
    }
}

fn speed_map(sim: &Simulation<2>) -> Vec<(f64, f64, f64)> {
    sim.cloud
        .x
        .iter()
        .zip(&sim.states)
        .map(|(x, u)| {
            (
                x[0],
                x[1],
                (u.mom[0].powi(2) + u.mom[1].powi(2)).sqrt() / u.rho,
            )
        })
        .collect()
}

/// The sample counter, the samples and the maps of a run, as checkpoint data:
/// `next_sample`, `samples` (rows t, max speed, energy, min distance), and
/// the maps' `map_times`, `map_sizes` (points per map) and `map_points`
/// (rows x, y, speed, map after map).
fn encode(k: usize, samples: &[Sample], maps: &[Map]) -> CaseData {
    CaseData::new()
        .with("next_sample", [k as f64])
        .with_rows(
            "samples",
            samples
                .iter()
                .map(|s| [s.t, s.max_speed, s.energy, s.min_distance]),
        )
        .with("map_times", maps.iter().map(|(t, _)| *t))
        .with(
            "map_sizes",
            maps.iter().map(|(_, points)| points.len() as f64),
        )
        .with_rows(
            "map_points",
            maps.iter()
                .flat_map(|(_, points)| points.iter().map(|&(x, y, v)| [x, y, v])),
        )
}

/// The inverse of [`encode`]; `None` if the data do not have its series.
fn decode(data: &CaseData) -> Option<(usize, Vec<Sample>, Vec<Map>)> {
    let samples = data
        .rows::<4>("samples")?
        .into_iter()
        .map(|[t, max_speed, energy, min_distance]| Sample {
            t,
            max_speed,
            energy,
            min_distance,
        })
        .collect();
    let times = data.series("map_times")?;
    let sizes = data.series("map_sizes")?;
    let mut points = data.rows::<3>("map_points")?.into_iter();
    if times.len() != sizes.len() || sizes.iter().sum::<f64>() != points.len() as f64 {
        return None;
    }
    let maps = times
        .iter()
        .zip(sizes)
        .map(|(&t, &size)| {
            let map = points.by_ref().take(size as usize);
            (t, map.map(|[x, y, v]| (x, y, v)).collect())
        })
        .collect();
    Some((data.value("next_sample")? as usize, samples, maps))
}

pub fn run_one(variant: Variant, n: usize, plan: &Plan, ctx: &Context) -> anyhow::Result<Run> {
    let mut sim = problem(&variant, n, plan)?.build()?;
    let e0 = {
        let s = sample(&sim, 1.0);
        s.energy
    };
    let mut samples = vec![sample(&sim, e0)];
    let mut maps = vec![(0.0, speed_map(&sim))];
    let mut k = 1;
    let stem = format!("{}-{n}", variant.stem());
    let label = format!(
        "tgv-2d {stem} re={} mach={} cfl={} shift={} {}{} t_end={}",
        plan.re,
        plan.mach,
        plan.cfl,
        plan.shift,
        plan.scheme(&variant).describe(),
        match plan.area {
            AreaForm::Symmetric => String::new(),
            area => format!(" area={}", area.name()),
        },
        plan.t_end
    );
    let (mut driver, saved) =
        Driver::start(ctx, "tgv-2d", &stem, label, &mut sim, End::Time(plan.t_end))?;
    if let Some(data) = saved {
        (k, samples, maps) = decode(&data).ok_or_else(|| {
            anyhow::anyhow!("tgv-2d {stem}: the checkpoint's time series is damaged")
        })?;
    }
    let clock = Instant::now();
    let mut failure = None;
    while sim.time < plan.t_end * (1.0 - 1e-12) {
        let target = (k as f64 * SAMPLE).min(plan.t_end);
        let outcome = driver.advance(&mut sim, target, plan.cfl, &|| encode(k, &samples, &maps))?;
        if let Outcome::BlewUp(e) = outcome {
            failure = Some(format!("stopped at t = {:.3}: {e}", sim.time));
            break;
        }
        samples.push(Sample {
            t: target,
            ..sample(&sim, e0)
        });
        if (target - target.round()).abs() < 1e-9 && target > 0.0 {
            maps.push((target.round(), speed_map(&sim)));
        }
        k += 1;
    }
    let earlier_wall = driver.earlier_wall_seconds();
    if failure.is_none() {
        driver.finish(&sim, &encode(k, &samples, &maps))?;
    }
    Ok(Run {
        n,
        re: plan.re,
        samples,
        maps,
        wall: earlier_wall + clock.elapsed().as_secs_f64(),
        steps: sim.steps,
        failure,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_and_maps_read_back_from_their_checkpoint_data() {
        let samples = [0.0, 0.5].map(|t| Sample {
            t,
            max_speed: 1.0 - t,
            energy: 1.0 - 2.0 * t,
            min_distance: 0.1,
        });
        let maps: Vec<Map> = vec![
            (0.0, vec![(0.0, 0.0, 1.0), (0.5, 0.0, 0.5)]),
            (1.0, vec![]),
            (2.0, vec![(0.5, 0.5, 0.25)]),
        ];
        let data = encode(3, &samples, &maps);
        let (k, back, back_maps) = decode(&data).unwrap();
        assert_eq!((k, back.as_slice(), back_maps), (3, &samples[..], maps));
        let short = data.clone().with("map_sizes", [2.0, 0.0]);
        assert!(decode(&short).is_none());
        assert!(decode(&data.with("map_points", [1.0])).is_none());
    }
}
