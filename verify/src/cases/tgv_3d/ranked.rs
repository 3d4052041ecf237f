//! A tgv-3d run on several ranks (`mpiexec -n N`, feature `mpi`): each
//! rank advances its share of the particles ([`RankSimulation`] in
//! [`OnRanks`]), the samples are reductions over the ranks' own particles,
//! and only the Q slice is gathered, on rank 0, which alone prints and
//! writes the time series, the checkpoints and the `.pvtu` indices (each
//! rank writes its own `.vtu` piece).

use super::run::{in_q_slice, QSlice};
use crate::drive::OnRanks;
use sphmls::parallel::RankSimulation;
use sphmls::turbulence::q_criterion;

impl QSlice for OnRanks<3> {
    /// Each rank's own particles in the layer, gathered on rank 0 and put
    /// in the particles' global order (empty on the others).
    fn q_slice(&self, n: usize) -> Vec<(f64, f64, f64)> {
        q_slice(&self.sim, n, &self.ranks)
    }
}

/// [`QSlice::q_slice`] of `sim` on `ranks`.
fn q_slice(
    sim: &RankSimulation<3>,
    n: usize,
    ranks: &crate::harness::CaseRanks,
) -> Vec<(f64, f64, f64)> {
    let grads = sim.velocity_gradients(&**ranks);
    let owned = sim.owned();
    let (mut globals, mut values) = (Vec::new(), Vec::new());
    for ((&g, x), grad) in owned.global.iter().zip(&owned.x).zip(&grads) {
        if in_q_slice(x, n) {
            globals.push(g as u64);
            values.extend([x[0], x[1], q_criterion(grad)]);
        }
    }
    let globals = ranks.gather_u64(&globals).concat();
    let values = ranks.gather_f64(&values).concat();
    let mut slice: Vec<(u64, (f64, f64, f64))> = globals
        .into_iter()
        .zip(values.chunks_exact(3).map(|v| (v[0], v[1], v[2])))
        .collect();
    slice.sort_by_key(|&(g, _)| g);
    slice.into_iter().map(|(_, point)| point).collect()
}
