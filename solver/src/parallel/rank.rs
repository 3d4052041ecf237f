//! One rank's part of a distributed run: its owned particles and their halo
//! copies ([`Halo`]), the geometry built on them, and the SSP-RK3 step of
//! [`Simulation`](crate::Simulation). Fixed (Eulerian) particles get a halo
//! [`Exchange`] before every stage; moving (Lagrangian) ones gather their
//! halo again after every stage ([`Local::around`]) and, after every step,
//! go to the rank whose range of the curve they entered ([`migrate`]), the
//! ranges cut again when the work is unbalanced ([`RankSimulation::rebalance`]).
//! The time step is reduced over the ranks. The owned particles' neighbour
//! lists, operators, faces and fits are those of the whole cloud, summed in
//! the same order (the local order is the global one), so every owned state
//! comes out bit for bit as in one process.

use super::decomposition::Decomposition;
use super::exchange::Exchange;
use super::halo::Halo;
use super::local::Local;
use super::migration::{gather, imbalance, migrate, Owned, Splitters};
use super::ranks::Ranks;
use crate::ale::Transport;
use crate::analysis::diagnostics::Totals;
use crate::cloud::{Cloud, Domain, Point};
use crate::error::{Result, SolverError};
use crate::neighbours::Neighbours;
use crate::physics::State;
use crate::scheme::{check_particle, residual, Rates, SchemeOptions};
use crate::time::{
    before_end, check_inputs, check_periodic, particle_dt, stage_update, STAGES, STAGE_TIMES,
};
use std::ops::ControlFlow;

/// The default of [`RankSimulation::rebalance`]: the ranges are cut again
/// when a rank's work is 10 % off the mean.
pub const REBALANCE: f64 = 0.1;

/// A rank's share of a run on a periodic domain, without source terms (the
/// case of [`Simulation::new`](crate::Simulation::new)).
pub struct RankSimulation<const D: usize> {
    options: SchemeOptions,
    transport: Transport<D>,
    /// The rank's particles, owned and copies, in global order.
    local: Local<D>,
    /// The halo exchange of fixed particles; `None` when they move (the
    /// halo is gathered again every stage).
    exchange: Option<Exchange>,
    /// The ranks' ranges of the curve, for the migration of moving particles.
    splitters: Splitters,
    /// The imbalance above which the ranges are cut again.
    threshold: f64,
    rates: Rates<D>,
    /// Particles that left this rank for another, over the run.
    pub migrated: usize,
    /// Times the ranges were cut again, over the run.
    pub rebalanced: usize,
    /// Time reached.
    pub time: f64,
    /// Steps taken.
    pub steps: usize,
}

/// What a step starts from, for each owned particle: `V U`, V and x.
type Start<const D: usize> = (State<D>, f64, Point<D>);

impl<const D: usize> RankSimulation<D> {
    /// [`RankSimulation::with_transport`] of fixed (Eulerian) particles.
    pub fn new(
        cloud: &Cloud<D>,
        states: &[State<D>],
        options: SchemeOptions,
        ranks: &(impl Ranks + ?Sized),
    ) -> Result<Self> {
        Self::with_transport(cloud, states, options, Transport::Eulerian, ranks)
    }

    /// This rank's part of the run of `states` on `cloud`, the whole initial
    /// cloud, which every rank builds alike and keeps only its part of: the
    /// particles are cut by [`Decomposition`] and each rank keeps its own and
    /// their [`Halo`]. The particles are fixed or move with the flow
    /// (`Eulerian`, `Lagrangian`, `Prescribed`). Errors: those of
    /// [`Simulation::new`](crate::Simulation::new), more ranks than
    /// particles, the conservative area, and the shifted transport (its
    /// shift scales with a maximum over the whole cloud).
    pub fn with_transport(
        cloud: &Cloud<D>,
        states: &[State<D>],
        options: SchemeOptions,
        transport: Transport<D>,
        ranks: &(impl Ranks + ?Sized),
    ) -> Result<Self> {
        if matches!(transport, Transport::Shifted { .. }) {
            return Err(SolverError::invalid(
                "transport",
                transport.name(),
                "not available on several ranks (the shift scales with the whole cloud's maximum speed)",
            ));
        }
        check_periodic(cloud)?;
        check_inputs(cloud, states, &options)?;
        let neighbours = Neighbours::search_cells(cloud)?;
        let decomposition = Decomposition::new(cloud, &neighbours, ranks.size())?;
        let (local, owner) = Local::cut(
            (cloud, states),
            (&neighbours, &decomposition),
            &options,
            ranks.rank(),
        )?;
        let exchange = (!transport.moves()).then(|| Exchange::plan(&local.halo, &owner, ranks));
        Ok(Self {
            options,
            transport,
            local,
            exchange,
            splitters: Splitters::of(&decomposition, cloud),
            threshold: REBALANCE,
            rates: Rates::default(),
            migrated: 0,
            rebalanced: 0,
            time: 0.0,
            steps: 0,
        })
    }

    /// Sets the imbalance of the ranks' work (the largest deviation from
    /// the mean over the mean, [`Decomposition::imbalance`]) above which,
    /// after a step of moving particles, the curve is cut again; default
    /// [`REBALANCE`]. Errors: a negative or non-finite threshold.
    pub fn rebalance(&mut self, threshold: f64) -> Result<()> {
        if !(threshold >= 0.0 && threshold.is_finite()) {
            return Err(SolverError::invalid(
                "rebalance",
                threshold,
                "the imbalance threshold must be finite and >= 0",
            ));
        }
        self.threshold = threshold;
        Ok(())
    }

    /// The particles of this rank, owned and halo copies.
    pub fn halo(&self) -> &Halo {
        &self.local.halo
    }

    /// The particles (global indices) whose states this rank advances, and
    /// their states.
    pub fn owned_states(&self) -> (Vec<usize>, Vec<State<D>>) {
        let owned = self.owned();
        (owned.global, owned.states)
    }

    /// The particles this rank owns: positions, volumes, states and work
    /// weights.
    pub fn owned(&self) -> Owned<D> {
        self.local.owned_part()
    }

    /// The scheme options of the run.
    pub fn options(&self) -> &SchemeOptions {
        &self.options
    }

    /// How the particles move.
    pub fn transport(&self) -> &Transport<D> {
        &self.transport
    }

    /// The rank's particles, owned and halo copies, and their geometry.
    pub(crate) fn local(&self) -> &Local<D> {
        &self.local
    }

    /// The states of the rank's particles, the halo copies as their owners
    /// hold them now: those of fixed particles are exchanged (every rank
    /// must call it), those of moving ones were gathered after the step.
    pub(crate) fn current_states(&self, ranks: &(impl Ranks + ?Sized)) -> Vec<State<D>> {
        let mut states = self.local.states.clone();
        if let Some(exchange) = &self.exchange {
            let mut volume = self.local.cloud.volume.clone();
            exchange.run(ranks, &mut states, &mut volume);
        }
        states
    }

    /// The domain and sigma of the run's cloud.
    pub fn domain(&self) -> (&Domain<D>, f64) {
        (&self.local.cloud.domain, self.local.cloud.sigma)
    }

    /// The CFL step of [`Simulation::stable_dt`](crate::Simulation::stable_dt),
    /// the minimum over the owned particles reduced over the ranks.
    pub fn stable_dt(&self, cfl: f64, ranks: &(impl Ranks + ?Sized)) -> f64 {
        let local = &self.local;
        let w = self.transport.velocities(
            &local.cloud,
            &local.geometry.neighbours,
            &local.states,
            self.time,
        );
        let dt = local
            .owned
            .iter()
            .map(|&k| {
                let spacing = local.cloud.spacing(k);
                particle_dt(&self.options, cfl, &local.states[k], &w[k], spacing)
            })
            .fold(f64::INFINITY, f64::min);
        ranks.min(dt)
    }

    /// One SSP-RK3 step of size dt, as [`Simulation::step`](crate::Simulation::step):
    /// the halo copies are refreshed before each stage, and moving
    /// particles migrate after the step. On error (on any rank: every rank
    /// returns it) the rank keeps the state it had.
    pub fn step(&mut self, dt: f64, ranks: &(impl Ranks + ?Sized)) -> Result<()> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SolverError::invalid(
                "dt",
                dt,
                "the time step must be positive and finite",
            ));
        }
        let start: Vec<Start<D>> = self
            .local
            .owned
            .iter()
            .map(|&k| {
                let (u, v) = (&self.local.states[k], self.local.cloud.volume[k]);
                (u.scaled(v), v, self.local.cloud.x[k])
            })
            .collect();
        let mut local = self.local.clone();
        let mut displacement = vec![[0.0; D]; start.len()];
        let mut rates = std::mem::take(&mut self.rates);
        let mut moved = None;
        for (stage, (&(a, b), stage_time)) in STAGES.iter().zip(STAGE_TIMES).enumerate() {
            let time = self.time + stage_time * dt;
            if let Some(exchange) = &self.exchange {
                exchange.run(ranks, &mut local.states, &mut local.cloud.volume);
                local.cloud.update_smoothing_lengths();
            }
            let (cloud, states) = (&local.cloud, &local.states);
            let w = self
                .transport
                .velocities(cloud, &local.geometry.neighbours, states, time);
            residual(
                &self.options,
                &local.geometry,
                cloud,
                states,
                &w,
                &mut rates,
            );
            for (m, &k) in local.owned.iter().enumerate() {
                let (start_q, start_v, _) = &start[m];
                let rate = (&rates.conserved[k], rates.volume[k]);
                let now = (&local.states[k], local.cloud.volume[k]);
                (local.states[k], local.cloud.volume[k]) =
                    stage_update((a, b), dt, (start_q, *start_v), now, rate);
                for d in 0..D {
                    displacement[m][d] = b * (displacement[m][d] + dt * w[k][d]);
                }
            }
            local.cloud.update_smoothing_lengths();
            if self.transport.moves() {
                for (m, &k) in local.owned.iter().enumerate() {
                    let x = std::array::from_fn(|d| start[m].2[d] + displacement[m][d]);
                    local.cloud.x[k] = local.cloud.domain.wrap(&x);
                }
            }
            self.check(&local, time, ranks)?;
            if self.transport.moves() {
                local = if stage + 1 < STAGES.len() {
                    self.gather(&local.owned_part(), ranks)?
                } else {
                    let (next, splitters, left, cut) = self.redistribute(&local, ranks)?;
                    moved = Some((splitters, left, cut));
                    next
                };
            }
        }
        if let Some((splitters, left, cut)) = moved {
            self.splitters = splitters;
            self.migrated += left;
            self.rebalanced += usize::from(cut);
        }
        self.local = local;
        self.rates = rates;
        self.time += dt;
        self.steps += 1;
        Ok(())
    }

    /// The rank's part around its own particles `owned` (moved).
    fn gather(&self, owned: &Owned<D>, ranks: &(impl Ranks + ?Sized)) -> Result<Local<D>> {
        let cloud = &self.local.cloud;
        Local::around(owned, (&cloud.domain, cloud.sigma), &self.options, ranks)
    }

    /// The end of a step of moving particles: those that left the rank's
    /// range migrate; if the ranks' work is then unbalanced by more than
    /// the threshold, or a rank owns nothing, the curve is cut again and
    /// they migrate again; the halo is gathered around the new own. The
    /// weights are the neighbour counts of the last stage's geometry.
    /// Returns the part, the ranges, how many particles left this rank and
    /// whether the curve was cut again.
    fn redistribute(
        &self,
        local: &Local<D>,
        ranks: &(impl Ranks + ?Sized),
    ) -> Result<(Local<D>, Splitters, usize, bool)> {
        let domain = &local.cloud.domain;
        let (mut owned, mut left) = migrate(local.owned_part(), &self.splitters, domain, ranks);
        let cut = imbalance(&owned, ranks) > self.threshold;
        let mut splitters = self.splitters.clone();
        if cut {
            splitters = Splitters::recut(&owned, domain, ranks);
            let again;
            (owned, again) = migrate(owned, &splitters, domain, ranks);
            left += again;
            if ranks.min(owned.len() as f64) == 0.0 {
                return Err(SolverError::invalid(
                    "ranks",
                    ranks.size(),
                    "a rank has no particle left after the curve was cut again: use fewer ranks",
                ));
            }
        }
        Ok((self.gather(&owned, ranks)?, splitters, left, cut))
    }

    /// The state check of a stage, agreed by all ranks: the first
    /// non-physical particle in global order fails the step everywhere.
    fn check(&self, local: &Local<D>, time: f64, ranks: &(impl Ranks + ?Sized)) -> Result<()> {
        let gas = &self.options.gas;
        let when = (self.steps + 1, time);
        let (cloud, states) = (&local.cloud, &local.states);
        let failure = local.owned.iter().find_map(|&k| {
            let g = local.halo.particles[k];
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
    pub fn run_until(&mut self, t_end: f64, cfl: f64, ranks: &(impl Ranks + ?Sized)) -> Result<()> {
        self.advance_until(t_end, cfl, ranks, |_| ControlFlow::Continue(()))
            .map(|_| ())
    }

    /// [`RankSimulation::run_until`] that `observe`, called on every rank
    /// after every step, may stop between two steps by returning
    /// `ControlFlow::Break` (on every rank alike: it may call collectives,
    /// e.g. [`RankSimulation::checkpoint`]); returns whether t_end was
    /// reached. The steps are those of an uninterrupted run, as in
    /// [`Simulation::advance_until`](crate::Simulation::advance_until).
    pub fn advance_until(
        &mut self,
        t_end: f64,
        cfl: f64,
        ranks: &(impl Ranks + ?Sized),
        mut observe: impl FnMut(&Self) -> ControlFlow<()>,
    ) -> Result<bool> {
        if !(cfl > 0.0 && cfl.is_finite()) {
            return Err(SolverError::invalid("cfl", cfl, "must be positive"));
        }
        while before_end(self.time, t_end) {
            let dt = self.stable_dt(cfl, ranks).min(t_end - self.time);
            self.step(dt, ranks)?;
            if observe(self).is_break() {
                return Ok(!before_end(self.time, t_end));
            }
        }
        Ok(true)
    }

    /// The states of the whole cloud, in global order, on rank 0 (for
    /// output and comparisons; `None` on the other ranks): the one place a
    /// rank holds every particle.
    pub fn gather_states(&self, ranks: &(impl Ranks + ?Sized)) -> Option<Vec<State<D>>> {
        gather(self.owned(), ranks).map(|all| all.states)
    }

    /// The conserved totals of [`Simulation::totals`](crate::Simulation::totals),
    /// each rank's owned particles summed in global order and the shares
    /// added over the ranks: the same to round-off (the order of the sum
    /// differs), the same on every rank.
    pub fn totals(&self, ranks: &(impl Ranks + ?Sized)) -> Totals<D> {
        let mut share = vec![0.0; D + 3];
        for &k in &self.local.owned {
            let (u, v) = (&self.local.states[k], self.local.cloud.volume[k]);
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
