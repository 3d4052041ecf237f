//! Checkpoints of a distributed run (issue 25): the whole run gathered on
//! rank 0 into the [`Checkpoint`] of a single-process
//! [`Simulation`](crate::Simulation) (time, steps, cloud, states), which
//! resumes on any number of ranks ([`RankSimulation::resume`]) or in one
//! process ([`Simulation::restore`](crate::Simulation::restore)) and ends
//! bit for bit as the uninterrupted run.

use super::migration::gather;
use super::rank::RankSimulation;
use super::ranks::Ranks;
use crate::ale::Transport;
use crate::cloud::Cloud;
use crate::error::{Result, SolverError};
use crate::output::checkpoint::Checkpoint;
use crate::scheme::SchemeOptions;

impl<const D: usize> RankSimulation<D> {
    /// The state of the whole run on rank 0, as
    /// [`Checkpoint::of`] a single-process run holds it (`None` on the
    /// other ranks; every rank must call it). The smoothing lengths are
    /// `sigma V^(1/D)` of the gathered volumes, as every stage leaves them.
    pub fn checkpoint(
        &self,
        label: impl Into<String>,
        extra: Vec<f64>,
        ranks: &(impl Ranks + ?Sized),
    ) -> Option<Checkpoint<D>> {
        let all = gather(self.owned(), ranks)?;
        let (domain, sigma) = self.domain();
        let mut cloud = Cloud {
            domain: domain.clone(),
            x: all.x,
            volume: all.volume,
            h: Vec::new(),
            sigma,
        };
        cloud.update_smoothing_lengths();
        Some(Checkpoint {
            label: label.into(),
            time: self.time,
            steps: self.steps,
            cloud,
            states: all.states,
            extra,
        })
    }

    /// This rank's part of the run saved in `checkpoint` (of a distributed
    /// run on any number of ranks, or of a single-process one), every rank
    /// reading the whole of it and keeping its part, as
    /// [`RankSimulation::with_transport`] does with an initial cloud; the
    /// options and transport are those the run started with. Fixed
    /// (Eulerian) nodes get the geometry of the saved positions, which must
    /// be those the run started from (as
    /// [`Simulation::restore`](crate::Simulation::restore) checks). Errors:
    /// those of [`RankSimulation::with_transport`], and a negative or
    /// non-finite time.
    pub fn resume(
        checkpoint: &Checkpoint<D>,
        options: SchemeOptions,
        transport: Transport<D>,
        ranks: &(impl Ranks + ?Sized),
    ) -> Result<Self> {
        let time = checkpoint.time;
        if !(time >= 0.0 && time.is_finite()) {
            return Err(SolverError::invalid(
                "time",
                time,
                "must be finite and >= 0",
            ));
        }
        let (cloud, states) = (&checkpoint.cloud, &checkpoint.states);
        let mut sim = Self::with_transport(cloud, states, options, transport, ranks)?;
        sim.time = time;
        sim.steps = checkpoint.steps;
        Ok(sim)
    }
}
