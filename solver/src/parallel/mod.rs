//! Distributed-memory runs (issue 25): the particles cut into one piece per
//! rank along a space-filling curve, each rank advancing its own with halo
//! copies of every particle within reach, exchanged before every stage.
//! In the order of the data:
//! - [`morton`]: the Z-order curve over the domain box;
//! - [`decomposition`]: the curve cut into ranges of equal work;
//! - [`halo`]: the particles within reach of a rank's own;
//! - [`ranks`]: what a run needs from the other ranks ([`Ranks`]), and
//!   `MpiRanks`, its MPI form (feature `mpi`);
//! - [`exchange`]: the halo exchange of states and volumes;
//! - [`migration`]: moving particles between ranks, and the curve cut again;
//! - `local`: a rank's particles and geometry, gathered again when they move;
//! - [`rank`]: one rank's share of a run, [`RankSimulation`];
//! - [`output`]: its ParaView files, a piece per rank and a `.pvtu` index;
//! - `restart`: its checkpoint gathered on rank 0, resumed on any number of ranks;
//! - `statistics`: the flow statistics of a 3D run, reduced over the ranks.

pub mod decomposition;
pub mod exchange;
pub mod halo;
mod local;
pub mod migration;
pub mod morton;
#[cfg(feature = "mpi")]
mod mpi;
pub mod output;
pub mod rank;
pub mod ranks;
mod restart;
mod statistics;

pub use decomposition::Decomposition;
pub use exchange::Exchange;
pub use halo::Halo;
pub use migration::{Owned, Splitters};
#[cfg(feature = "mpi")]
pub use mpi::MpiRanks;
pub use rank::{RankSimulation, REBALANCE};
pub use ranks::{Alone, Ranks};
