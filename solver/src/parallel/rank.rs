//! One rank's part of a distributed run: its owned particles and their halo
//! copies ([`Halo`]), the geometry built on them, and the SSP-RK3 step of
//! [`Simulation`](crate::Simulation) with a halo [`Exchange`] before every
//! stage and the time step reduced over the ranks. The owned particles'
//! neighbour lists, operators, faces and fits are those of the whole cloud,
//! summed in the same order (the local order is the global one), so every
//! owned state comes out bit for bit as in one process.

use super::decomposition::Decomposition;
use super::exchange::Exchange;
use super::halo::Halo;
use super::ranks::Ranks;
use crate::analysis::diagnostics::Totals;
use crate::cloud::Cloud;
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::neighbours::Neighbours;
use crate::physics::State;
use crate::scheme::{check_particle, residual, Geometry, Rates, SchemeOptions};
use crate::time::{
    before_end, check_inputs, check_periodic, particle_dt, stage_update, STAGES, STAGE_TIMES,
};

/// A rank's share of an Eulerian run on a periodic domain, without source
/// terms (the case of [`Simulation::new`](crate::Simulation::new) with
/// [`Transport::Eulerian`](crate::Transport::Eulerian)).
pub struct RankSimulation<const D: usize> {
    options: SchemeOptions,
    /// The rank's particles, owned and copies, in global order.
    cloud: Cloud<D>,
    states: Vec<State<D>>,
    halo: Halo,
    /// Local indices of the owned particles, increasing.
    owned: Vec<usize>,
    exchange: Exchange,
    geometry: Geometry<D>,
    rates: Rates<D>,
    /// Time reached.
    pub time: f64,
    /// Steps taken.
    pub steps: usize,
}

impl<const D: usize> RankSimulation<D> {
    /// This rank's part of the run of `states` on `cloud`, the whole initial
    /// cloud, which every rank builds alike and keeps only its part of: the
    /// particles are cut by [`Decomposition`] and each rank keeps its own and
    /// their [`Halo`]. Errors: those of [`Simulation::new`](crate::Simulation::new),
    /// more ranks than particles, and the conservative area.
    pub fn new(
        cloud: &Cloud<D>,
        states: &[State<D>],
        options: SchemeOptions,
        ranks: &impl Ranks,
    ) -> Result<Self> {
        check_periodic(cloud)?;
        check_inputs(cloud, states, &options)?;
        let (halo, owner) = {
            let neighbours = Neighbours::search_cells(cloud)?;
            let decomposition = Decomposition::new(cloud, &neighbours, ranks.size())?;
            let owned: Vec<bool> = (0..cloud.len())
                .map(|i| decomposition.owner(i) == ranks.rank())
                .collect();
            let halo = Halo::new(&neighbours, &owned);
            let owner: Vec<usize> = halo
                .particles
                .iter()
                .map(|&g| decomposition.owner(g))
                .collect();
            (halo, owner)
        };
        let pick = |v: &[f64]| halo.particles.iter().map(|&g| v[g]).collect();
        let local = Cloud {
            domain: cloud.domain.clone(),
            x: halo.particles.iter().map(|&g| cloud.x[g]).collect(),
            volume: pick(&cloud.volume),
            h: pick(&cloud.h),
            sigma: cloud.sigma,
        };
        let geometry = Geometry::build_partial(&local, &options, &halo.complete)?;
        let exchange = Exchange::plan(&halo, &owner, ranks);
        Ok(Self {
            options,
            states: halo.particles.iter().map(|&g| states[g]).collect(),
            cloud: local,
            owned: (0..halo.len()).filter(|&k| halo.owned[k]).collect(),
            halo,
            exchange,
            geometry,
            rates: Rates::default(),
            time: 0.0,
            steps: 0,
        })
    }

    /// The particles of this rank, owned and halo copies.
    pub fn halo(&self) -> &Halo {
        &self.halo
    }

    /// The particles (global indices) whose states this rank advances, and
    /// their states.
    pub fn owned_states(&self) -> (Vec<usize>, Vec<State<D>>) {
        let g = self.owned.iter().map(|&k| self.halo.particles[k]).collect();
        (g, self.owned.iter().map(|&k| self.states[k]).collect())
    }

    /// The CFL step of [`Simulation::stable_dt`](crate::Simulation::stable_dt),
    /// the minimum over the owned particles reduced over the ranks.
    pub fn stable_dt(&self, cfl: f64, ranks: &impl Ranks) -> f64 {
        let dt = self
            .owned
            .iter()
            .map(|&k| {
                particle_dt(
                    &self.options,
                    cfl,
                    &self.states[k],
                    &[0.0; D],
                    self.cloud.spacing(k),
                )
            })
            .fold(f64::INFINITY, f64::min);
        ranks.min(dt)
    }

    /// One SSP-RK3 step of size dt, as [`Simulation::step`](crate::Simulation::step):
    /// the halo copies are refreshed before each stage. On error (on any
    /// rank: every rank returns it) the rank keeps the state it had.
    pub fn step(&mut self, dt: f64, ranks: &impl Ranks) -> Result<()> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SolverError::invalid(
                "dt",
                dt,
                "the time step must be positive and finite",
            ));
        }
        let start: Vec<State<D>> = self
            .owned
            .iter()
            .map(|&k| self.states[k].scaled(self.cloud.volume[k]))
            .collect();
        let mut cloud = self.cloud.clone();
        let mut states = self.states.clone();
        let w = vec![[0.0; D]; cloud.len()];
        let mut rates = std::mem::take(&mut self.rates);
        for (&(a, b), stage_time) in STAGES.iter().zip(STAGE_TIMES) {
            let time = self.time + stage_time * dt;
            self.exchange.run(ranks, &mut states, &mut cloud.volume);
            cloud.update_smoothing_lengths();
            residual(
                &self.options,
                &self.geometry,
                &cloud,
                &states,
                &w,
                &mut rates,
            );
            for (&k, start_q) in self.owned.iter().zip(&start) {
                let begin = (start_q, self.cloud.volume[k]);
                let rate = (&rates.conserved[k], rates.volume[k]);
                (states[k], cloud.volume[k]) =
                    stage_update((a, b), dt, begin, (&states[k], cloud.volume[k]), rate);
            }
            cloud.update_smoothing_lengths();
            self.check(&cloud, &states, time, ranks)?;
        }
        self.cloud = cloud;
        self.states = states;
        self.rates = rates;
        self.time += dt;
        self.steps += 1;
        Ok(())
    }

    /// The state check of a stage, agreed by all ranks: the first
    /// non-physical particle in global order fails the step everywhere.
    fn check(
        &self,
        cloud: &Cloud<D>,
        states: &[State<D>],
        time: f64,
        ranks: &impl Ranks,
    ) -> Result<()> {
        let gas = &self.options.gas;
        let when = (self.steps + 1, time);
        let failure = self.owned.iter().find_map(|&k| {
            let g = self.halo.particles[k];
            check_particle(gas, g, (&cloud.x[k], cloud.volume[k]), &states[k], when).err()
        });
        let mine = failure.as_ref().map_or(f64::INFINITY, |e| match e {
            SolverError::NonPhysicalState { particle, .. } => *particle as f64,
            _ => 0.0,
        });
        let first = ranks.min(mine);
        match failure {
            Some(e) if mine == first => Err(e),
            _ if first.is_finite() => Err(SolverError::invalid(
                "state",
                format!("particle {first}"),
                "non-physical on another rank (its own error names it)",
            )),
            _ => Ok(()),
        }
    }

    /// Advances to `t_end` with CFL steps, the last one shortened to land on
    /// it, as [`Simulation::run_until`](crate::Simulation::run_until).
    pub fn run_until(&mut self, t_end: f64, cfl: f64, ranks: &impl Ranks) -> Result<()> {
        if !(cfl > 0.0 && cfl.is_finite()) {
            return Err(SolverError::invalid("cfl", cfl, "must be positive"));
        }
        while before_end(self.time, t_end) {
            let dt = self.stable_dt(cfl, ranks).min(t_end - self.time);
            self.step(dt, ranks)?;
        }
        Ok(())
    }

    /// The states of the whole cloud, in global order, on rank 0 (for
    /// output and comparisons; `None` on the other ranks): the one place a
    /// rank holds every particle.
    pub fn gather_states(&self, ranks: &impl Ranks) -> Option<Vec<State<D>>> {
        let (globals, states) = self.owned_states();
        let values: Vec<f64> = states.iter().flat_map(|u| u.to_vec()).collect();
        let globals: Vec<u64> = globals.into_iter().map(|g| g as u64).collect();
        let all_globals = ranks.gather_u64(&globals);
        let all_values = ranks.gather_f64(&values);
        if ranks.rank() != 0 {
            return None;
        }
        let n = all_globals.iter().map(Vec::len).sum();
        let mut full = vec![State::zero(); n];
        for (gs, vs) in all_globals.iter().zip(&all_values) {
            for (&g, v) in gs.iter().zip(vs.chunks_exact(D + 2)) {
                full[g as usize] = State {
                    rho: v[0],
                    mom: std::array::from_fn(|d| v[1 + d]),
                    energy: v[D + 1],
                };
            }
        }
        Some(full)
    }

    /// The conserved totals of [`Simulation::totals`](crate::Simulation::totals),
    /// each rank's owned particles summed in global order and the shares
    /// added over the ranks: the same to round-off (the order of the sum
    /// differs), the same on every rank.
    pub fn totals(&self, ranks: &impl Ranks) -> Totals<D> {
        let mut share = vec![0.0; D + 3];
        for &k in &self.owned {
            let (u, v) = (&self.states[k], self.cloud.volume[k]);
            share[0] += v * u.rho;
            for d in 0..D {
                share[1 + d] += v * u.mom[d];
            }
            share[D + 1] += v * u.energy;
            share[D + 2] += v;
        }
        let t = ranks.sum(&share);
        Totals {
            mass: t[0],
            momentum: std::array::from_fn(|d| t[1 + d]),
            energy: t[D + 1],
            volume: t[D + 2],
        }
    }
}
