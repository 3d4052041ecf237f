//! # sphmls
//!
//! The SPH-MLS method for the compressible Navier-Stokes equations of
//! Ramírez, Eirís, Couceiro, París and Nogueira, *J. Comput. Phys.* 2022.
//! Data flows one way: [`cloud`] → [`neighbours`] → [`mls`] operators →
//! residual → time step → diagnostics.

pub mod ale;
pub mod cloud;
pub mod diagnostics;
pub mod error;
pub mod io;
pub mod linear;
pub mod mls;
pub mod neighbours;
pub mod physics;
pub mod scheme;
pub mod time;

pub use ale::Transport;
pub use cloud::{Cloud, Domain, Point};
pub use error::{Result, SolverError};
pub use linear::Linear;
pub use mls::{Basis, MlsOperators, Weight};
pub use neighbours::Neighbours;
pub use physics::{IdealGas, Primitive, RiemannSolver, State};
pub use scheme::{AreaForm, Geometry, Reconstruction, SchemeOptions};
pub use time::Simulation;
