//! What leaves the solver: ParaView files ([`vtu`]), checkpoints to restart
//! a run bit for bit ([`checkpoint`]), and plain CSV of the particle states
//! ([`io`]).

pub mod checkpoint;
pub mod io;
pub mod vtu;
