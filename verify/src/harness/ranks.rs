//! The ranks of a run under `mpiexec -n N` (feature `mpi`), as the harness
//! and the cases share them: every rank runs the same case code, so that
//! the collectives match, and rank 0 alone writes files and prints.

use sphmls::parallel::Ranks;
use std::fmt;
use std::ops::Deref;
use std::sync::Arc;

/// The ranks of a run on several ranks ([`Context::ranks`](super::Context::ranks)).
#[derive(Clone)]
pub struct CaseRanks(Arc<dyn Ranks + Send + Sync>);

impl CaseRanks {
    /// Shares `ranks` with the harness and the cases.
    pub fn new(ranks: impl Ranks + Send + Sync + 'static) -> Self {
        Self(Arc::new(ranks))
    }

    /// Whether this is rank 0, the one that writes and prints.
    pub fn is_root(&self) -> bool {
        self.rank() == 0
    }

    /// Whether `ok` holds on every rank (a collective).
    pub fn agree(&self, ok: bool) -> bool {
        self.min(if ok { 1.0 } else { 0.0 }) == 1.0
    }
}

impl Deref for CaseRanks {
    type Target = dyn Ranks + Send + Sync;

    fn deref(&self) -> &Self::Target {
        &*self.0
    }
}

impl fmt::Debug for CaseRanks {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "rank {} of {}", self.rank(), self.size())
    }
}
