//! # sphmls
//!
//! The SPH-MLS method for the compressible Navier-Stokes equations of
//! Ramírez, Eirís, Couceiro, París and Nogueira, *J. Comput. Phys.* 2022.
//! Data flows one way: [`cloud`] → [`neighbours`] → [`mls`] operators →
//! residual → time step → diagnostics.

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
pub mod physics;
pub mod reading;
pub mod scheme;
pub mod simd;
pub mod time;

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
