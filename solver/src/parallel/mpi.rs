//! [`Ranks`] over MPI (rsmpi, feature `mpi`): the processes of an
//! `mpiexec -n N` run, one rank each.

use super::ranks::Ranks;
use mpi::collective::SystemOperation;
use mpi::datatype::{Equivalence, Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::{Communicator, CommunicatorCollectives};
use mpi::Count;

/// The ranks of an MPI communicator.
pub struct MpiRanks {
    world: SimpleCommunicator,
}

impl MpiRanks {
    /// The ranks of `world`, e.g. `mpi::initialize()`'s `universe.world()`.
    pub fn new(world: SimpleCommunicator) -> Self {
        Self { world }
    }

    /// The all-to-all of variable-length messages: the counts first, then
    /// the values.
    fn all_to_all<T: Equivalence + Copy + Default>(&self, send: &[Vec<T>]) -> Vec<Vec<T>> {
        let counts: Vec<Count> = send.iter().map(|m| count(m.len())).collect();
        let mut incoming = vec![0 as Count; send.len()];
        self.world.all_to_all_into(&counts[..], &mut incoming[..]);
        let flat: Vec<T> = send.concat();
        let mut received = vec![T::default(); incoming.iter().map(|&c| c as usize).sum()];
        {
            let send = Partition::new(&flat[..], &counts[..], displacements(&counts));
            let displs = displacements(&incoming);
            let mut receive = PartitionMut::new(&mut received[..], &incoming[..], displs);
            self.world.all_to_all_varcount_into(&send, &mut receive);
        }
        let mut rest = &received[..];
        incoming
            .iter()
            .map(|&c| {
                let (head, tail) = rest.split_at(c as usize);
                rest = tail;
                head.to_vec()
            })
            .collect()
    }
}

/// A message length as MPI's count.
fn count(len: usize) -> Count {
    Count::try_from(len).expect("an MPI message holds at most 2^31 - 1 values")
}

/// The offsets of consecutive messages of `counts`.
fn displacements(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |offset, &c| {
            let start = *offset;
            *offset += c;
            Some(start)
        })
        .collect()
}

impl Ranks for MpiRanks {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }
    fn size(&self) -> usize {
        self.world.size() as usize
    }
    fn all_to_all_f64(&self, send: &[Vec<f64>]) -> Vec<Vec<f64>> {
        self.all_to_all(send)
    }
    fn all_to_all_u64(&self, send: &[Vec<u64>]) -> Vec<Vec<u64>> {
        self.all_to_all(send)
    }
    fn min(&self, x: f64) -> f64 {
        let mut out = f64::INFINITY;
        self.world
            .all_reduce_into(&x, &mut out, SystemOperation::min());
        out
    }
    fn sum(&self, values: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; values.len()];
        self.world
            .all_reduce_into(values, &mut out[..], SystemOperation::sum());
        out
    }
}
