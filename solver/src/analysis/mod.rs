//! What is measured on a flow state, after the time step: conserved totals,
//! extremes and error norms ([`diagnostics`]); forces on a body and the wall
//! pressure ([`forces`]); the statistics, spectra and initial fields of
//! periodic 3D flows, Sections 4.6-4.7 ([`turbulence`]); and the linear
//! stability of the scheme of eq. (10) about a uniform state ([`stability`]).

pub mod diagnostics;
pub mod forces;
mod lattice;
pub mod stability;
pub mod turbulence;
