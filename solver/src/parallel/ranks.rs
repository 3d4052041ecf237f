//! What a rank's run needs from the others: the all-to-all exchanges of the
//! halo and the reductions of the time step, implemented by MPI
//! ([`MpiRanks`](super::MpiRanks), feature `mpi`) or, for one process,
//! by [`Alone`].

/// The ranks of a run, seen from one of them.
pub trait Ranks {
    /// This rank, `0..size()`.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;
    /// All-to-all: `send[s]` goes to rank s; returns what each rank sent
    /// here, indexed by sender.
    fn all_to_all_f64(&self, send: &[Vec<f64>]) -> Vec<Vec<f64>>;
    /// [`Ranks::all_to_all_f64`] for indices.
    fn all_to_all_u64(&self, send: &[Vec<u64>]) -> Vec<Vec<u64>>;
    /// The minimum of x over the ranks (exact: the same on every rank and
    /// whatever the order).
    fn min(&self, x: f64) -> f64;
    /// The element-wise sum of `values` over the ranks, on every rank (in an
    /// order the MPI implementation chooses: equal to round-off to a sum in
    /// particle order).
    fn sum(&self, values: &[f64]) -> Vec<f64>;
    /// Rank 0 gets each rank's `values`, indexed by rank; the others get
    /// nothing (empty). An all-to-all in which every rank sends to rank 0.
    fn gather_f64(&self, values: &[f64]) -> Vec<Vec<f64>> {
        let got = self.all_to_all_f64(&to_root(self, values));
        if self.rank() == 0 {
            got
        } else {
            Vec::new()
        }
    }
    /// [`Ranks::gather_f64`] for indices.
    fn gather_u64(&self, values: &[u64]) -> Vec<Vec<u64>> {
        let got = self.all_to_all_u64(&to_root(self, values));
        if self.rank() == 0 {
            got
        } else {
            Vec::new()
        }
    }
}

/// A run on one rank: nothing to exchange.
#[derive(Clone, Copy, Debug, Default)]
pub struct Alone;

impl Ranks for Alone {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn all_to_all_f64(&self, send: &[Vec<f64>]) -> Vec<Vec<f64>> {
        send.to_vec()
    }
    fn all_to_all_u64(&self, send: &[Vec<u64>]) -> Vec<Vec<u64>> {
        send.to_vec()
    }
    fn min(&self, x: f64) -> f64 {
        x
    }
    fn sum(&self, values: &[f64]) -> Vec<f64> {
        values.to_vec()
    }
}

/// The messages of a gather: `values` to rank 0, nothing to the others.
fn to_root<T: Clone>(ranks: &(impl Ranks + ?Sized), values: &[T]) -> Vec<Vec<T>> {
    let mut send = vec![Vec::new(); ranks.size()];
    send[0] = values.to_vec();
    send
}
