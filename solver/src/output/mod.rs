//! What leaves the solver.

pub mod checkpoint;
pub mod io;
pub mod vtu;
