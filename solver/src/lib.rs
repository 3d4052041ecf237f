//! # sphmls
//!
//! The SPH-MLS method for the compressible Navier-Stokes equations of
//! Ramírez, Eirís, Couceiro, París and Nogueira, *J. Comput. Phys.* 2022.
//!
//! Data flows one way, and the top-level modules are the method in that order:
//! - [`cloud`]: the particles, their volumes and smoothing lengths (eq. 8);
//! - [`neighbours`]: the supports `|x_j - x_i| <= 2 h_i`;
//! - [`mls`]: the MLS basis, weight and operators (Section 3.1, eqs. 11-13);
//! - [`physics`]: the state, the ideal gas, the Euler and viscous fluxes and
//!   the Riemann solvers (Section 2, eqs. 3-6, 14-15, 17);
//! - [`scheme`]: the residual of eq. (10) over the interaction pairs and
//!   their area vectors (eq. 7), with its [`SchemeOptions`]; [`reading`]
//!   names a configuration of it;
//! - [`ale`] and [`boundary`]: the transport velocity w of the ALE
//!   formulation, and walls by ghost particles;
//! - [`time`]: the SSP Runge-Kutta step and the CFL time step, the
//!   [`Simulation`] that owns the cloud and its states;
//! - [`parallel`]: the same run on many ranks (MPI with the feature `mpi`).
//!
//! After the time step, apart from the method: [`analysis`] measures a
//! state ([`diagnostics`], [`forces`] on a body, [`turbulence`] statistics
//! and spectra, the linear [`stability`] of the scheme) and [`output`]
//! writes it ([`vtu`] for ParaView, [`checkpoint`] to restart, [`io`] as
//! CSV). [`error`], [`linear`] (the values MLS operators act on) and
//! [`simd`] (the run-time vector dispatch) serve all of them.

// `!(x > 0.0)` is how these checks reject NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops mirror the linear algebra (Cholesky, substitutions) they implement.
#![allow(clippy::needless_range_loop)]

pub mod ale;
pub mod analysis;
pub mod boundary;
pub mod cloud;
pub mod error;
pub mod linear;
pub mod mls;
pub mod neighbours;
pub mod output;
pub mod parallel;
pub mod physics;
pub mod reading;
pub mod scheme;
pub mod simd;
pub mod time;

// The paths from before the grouping (`sphmls::forces`, `sphmls::vtu`, ...),
// which the verify and bench crates use.
pub use analysis::{diagnostics, forces, stability, turbulence};
pub use output::{checkpoint, io, vtu};

pub use ale::Transport;
pub use boundary::{Boundary, Circle, Segment, Side, Wall, WallKind};
pub use cloud::{Cloud, Domain, Point, PolarCloud};
pub use error::{Result, SolverError};
pub use linear::Linear;
pub use mls::{Basis, MlsOperators, Weight};
pub use neighbours::Neighbours;
pub use physics::{IdealGas, Primitive, RiemannSolver, State};
pub use reading::Reading;
pub use scheme::{AreaForm, FaceGradient, Geometry, JumpResidual, Reconstruction, SchemeOptions};
pub use time::Simulation;
