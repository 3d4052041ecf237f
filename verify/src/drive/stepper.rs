//! What the time loop drives ([`Stepper`]): a [`Simulation`] in one
//! process, or a rank's share of a run on several ranks ([`OnRanks`]),
//! whose every rank calls the loop's collectives alike (the time step, the
//! checkpoint gathered on rank 0, the ParaView pieces, the stop on Ctrl-C).

use std::ops::ControlFlow;
use std::path::Path;

use anyhow::Result;
use sphmls::checkpoint::Checkpoint;
use sphmls::diagnostics::{extremes, Extremes};
use sphmls::parallel::RankSimulation;
use sphmls::{Simulation, State};

use crate::harness::CaseRanks;

/// A run the [`Driver`](super::Driver) advances.
pub trait Stepper<const D: usize> {
    /// Simulated time reached.
    fn time(&self) -> f64;
    /// Steps taken.
    fn steps(&self) -> usize;
    /// The fluid particles of the whole run.
    fn particles(&self) -> usize;
    /// The extremes of the fluid's states, for the progress lines of `-v`
    /// (on several ranks, which print on rank 0 alone, those of rank 0's
    /// own particles: no collective).
    fn extremes(&self) -> Extremes;
    /// Whether this process writes the run's files and prints (rank 0).
    fn writes(&self) -> bool;
    /// Whether `flag` holds in any process of the run (a collective).
    fn any(&self, flag: bool) -> bool;
    /// The extension of the ParaView file of one output: `vtu`, or `pvtu`
    /// for the index of one piece per rank.
    fn output_extension(&self) -> &'static str;
    /// Writes the particles now to `path` (a collective).
    fn write_output(&self, path: &Path) -> std::io::Result<()>;
    /// The run now, as the checkpoint of one process, in the writing
    /// process (`None` in the others; a collective).
    fn checkpoint(&self, label: String, extra: Vec<f64>) -> Option<Checkpoint<D>>;
    /// Goes on from `saved`, read from `path`.
    fn restore(&mut self, saved: Checkpoint<D>, path: &Path) -> Result<()>;
    /// The CFL time step of the current state (a collective: the minimum
    /// over the ranks).
    fn stable_dt(&self, cfl: f64) -> f64;
    /// One step of size `dt` (a collective).
    fn step(&mut self, dt: f64) -> sphmls::Result<()>;
    /// The states of the fluid particles in global order, in the writing
    /// process (`None` in the others; a collective: on several ranks they
    /// are gathered on rank 0, for analysis and output).
    fn whole_states(&self) -> Option<Vec<State<D>>>;
    /// `values` of the writing process, in every process (a collective).
    fn shared(&self, values: Vec<f64>) -> Vec<f64>;
    /// Advances to `target` with CFL number `cfl`, `observe` called after
    /// every step (in every process alike) and stopping the run between
    /// two steps with `ControlFlow::Break`; whether `target` was reached.
    fn advance_until(
        &mut self,
        target: f64,
        cfl: f64,
        observe: &mut dyn FnMut(&Self) -> ControlFlow<()>,
    ) -> sphmls::Result<bool>;
}

impl<const D: usize> Stepper<D> for Simulation<D> {
    fn time(&self) -> f64 {
        self.time
    }
    fn steps(&self) -> usize {
        self.steps
    }
    fn particles(&self) -> usize {
        self.n_fluid()
    }
    fn extremes(&self) -> Extremes {
        extremes(&self.options.gas, self.fluid_states())
    }
    fn writes(&self) -> bool {
        true
    }
    fn any(&self, flag: bool) -> bool {
        flag
    }
    fn output_extension(&self) -> &'static str {
        "vtu"
    }
    fn write_output(&self, path: &Path) -> std::io::Result<()> {
        sphmls::vtu::write_vtu(path, self)
    }
    fn checkpoint(&self, label: String, extra: Vec<f64>) -> Option<Checkpoint<D>> {
        Some(Checkpoint::of(self, label, extra))
    }
    fn restore(&mut self, saved: Checkpoint<D>, path: &Path) -> Result<()> {
        Ok(saved.restore_into(self, path)?)
    }
    fn stable_dt(&self, cfl: f64) -> f64 {
        Simulation::stable_dt(self, cfl)
    }
    fn step(&mut self, dt: f64) -> sphmls::Result<()> {
        Simulation::step(self, dt)
    }
    fn whole_states(&self) -> Option<Vec<State<D>>> {
        Some(self.fluid_states().to_vec())
    }
    fn shared(&self, values: Vec<f64>) -> Vec<f64> {
        values
    }
    fn advance_until(
        &mut self,
        target: f64,
        cfl: f64,
        observe: &mut dyn FnMut(&Self) -> ControlFlow<()>,
    ) -> sphmls::Result<bool> {
        Simulation::advance_until(self, target, cfl, observe)
    }
}

/// A rank's share of a run on several ranks, with the ranks.
pub struct OnRanks<const D: usize> {
    pub sim: RankSimulation<D>,
    pub ranks: CaseRanks,
    /// The fluid particles of the whole run.
    particles: usize,
}

impl<const D: usize> OnRanks<D> {
    /// `sim` on `ranks` (a collective: the particles are counted).
    pub fn new(sim: RankSimulation<D>, ranks: &CaseRanks) -> Self {
        let particles = ranks.sum(&[sim.owned().len() as f64])[0] as usize;
        Self {
            sim,
            ranks: ranks.clone(),
            particles,
        }
    }
}

impl<const D: usize> Stepper<D> for OnRanks<D> {
    fn time(&self) -> f64 {
        self.sim.time
    }
    fn steps(&self) -> usize {
        self.sim.steps
    }
    fn particles(&self) -> usize {
        self.particles
    }
    fn extremes(&self) -> Extremes {
        extremes(&self.sim.options().gas, &self.sim.owned().states)
    }
    fn writes(&self) -> bool {
        self.ranks.is_root()
    }
    fn any(&self, flag: bool) -> bool {
        !self.ranks.agree(!flag)
    }
    fn output_extension(&self) -> &'static str {
        "pvtu"
    }
    fn write_output(&self, path: &Path) -> std::io::Result<()> {
        self.sim.write_pvtu(path, &*self.ranks)
    }
    fn checkpoint(&self, label: String, extra: Vec<f64>) -> Option<Checkpoint<D>> {
        self.sim.checkpoint(label, extra, &*self.ranks)
    }
    fn restore(&mut self, saved: Checkpoint<D>, _path: &Path) -> Result<()> {
        let (options, transport) = (*self.sim.options(), self.sim.transport().clone());
        self.sim = RankSimulation::resume(&saved, options, transport, &*self.ranks)?;
        Ok(())
    }
    fn stable_dt(&self, cfl: f64) -> f64 {
        self.sim.stable_dt(cfl, &*self.ranks)
    }
    fn step(&mut self, dt: f64) -> sphmls::Result<()> {
        self.sim.step(dt, &*self.ranks)
    }
    fn whole_states(&self) -> Option<Vec<State<D>>> {
        self.sim.gather_states(&*self.ranks)
    }
    fn shared(&self, values: Vec<f64>) -> Vec<f64> {
        let send = match self.ranks.is_root() {
            true => vec![values; self.ranks.size()],
            false => vec![Vec::new(); self.ranks.size()],
        };
        self.ranks.all_to_all_f64(&send).swap_remove(0)
    }
    fn advance_until(
        &mut self,
        target: f64,
        cfl: f64,
        observe: &mut dyn FnMut(&Self) -> ControlFlow<()>,
    ) -> sphmls::Result<bool> {
        // One step a call, so that `observe` sees the whole `OnRanks`:
        // each call sizes its step as an uninterrupted loop would.
        loop {
            let before = self.sim.steps;
            let ranks = &*self.ranks;
            let reached = self
                .sim
                .advance_until(target, cfl, ranks, |_| ControlFlow::Break(()))?;
            if self.sim.steps == before {
                return Ok(true);
            }
            if observe(self).is_break() || reached {
                return Ok(reached);
            }
        }
    }
}
