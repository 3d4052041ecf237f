//! The flow statistics of a distributed 3D run (issue 25): the MLS velocity
//! gradients of each rank's own particles from its local geometry, and the
//! [`FlowStatistics`] of the whole cloud reduced over the ranks from them,
//! no rank holding the whole cloud.

use super::rank::RankSimulation;
use super::ranks::Ranks;
use crate::analysis::turbulence::{gradients_at, FlowStatistics, Tensor};

impl RankSimulation<3> {
    /// The MLS velocity gradients of the owned particles, in the order of
    /// [`RankSimulation::owned`]: those of
    /// [`velocity_gradients`](crate::analysis::turbulence::velocity_gradients)
    /// in one process, bit for bit. The halo copies are refreshed from their
    /// owners first (every rank must call it).
    pub fn velocity_gradients(&self, ranks: &(impl Ranks + ?Sized)) -> Vec<Tensor> {
        let states = self.current_states(ranks);
        let local = self.local();
        gradients_at(&local.geometry, &states, &local.owned)
    }

    /// [`FlowStatistics::with_gradients`] of the whole cloud, `grads` the
    /// owned particles' [`RankSimulation::velocity_gradients`], the sums
    /// reduced over the ranks (every rank must call it, and gets the same).
    pub fn flow_statistics(
        &self,
        grads: &[Tensor],
        ranks: &(impl Ranks + ?Sized),
    ) -> FlowStatistics {
        let owned = self.owned();
        FlowStatistics::over_ranks(self.options(), (&owned.volume, &owned.states), grads, ranks)
    }
}
