//! The semi-discrete SPH-MLS scheme of eq. (10):
//! `d(V_i U_i)/dt = - sum_j [G_ij - F_H(U_i, w_i)] . A_ij` (less the viscous
//! flux of eq. 17) and the volume rate `dV_i/dt = sum_j (w_ij - w_i) . A_ij`
//! of the ALE transport (DESIGN.md 2.3). In the order of the data:
//! - [`SchemeOptions`] (`options.rs`): the choices the paper leaves open or
//!   the project adds: the area vector (eq. 7), the reconstructed variables
//!   (eq. 16), the viscous face gradient (eq. 17), the jump damping;
//! - [`Geometry`] (`geometry.rs`, `pairs.rs`, `reverse.rs`): everything that depends on
//!   the positions alone, the neighbour lists, the MLS operators
//!   (eqs. 11-13), and the interaction pairs with their area vectors `A_ij`
//!   (eq. 7; the closed areas of [`conservative_area`] as an option), each
//!   unordered pair a face;
//! - [`residual()`] into [`Rates`] (`residual.rs`, the loop bodies in
//!   `kernel.rs`): the MLS-reconstructed Riemann states at the midpoints
//!   (eq. 16), the numerical flux (eqs. 14-15) once per face, and the
//!   gather of every particle's faces; [`check_state`] for the physical
//!   range of the result.

pub mod conservative_area;
mod geometry;
mod kernel;
mod options;
mod pairs;
mod residual;
mod reverse;

pub use geometry::{Geometry, GeometryMemory, PairView};
pub use options::{AreaForm, FaceGradient, JumpResidual, Reconstruction, SchemeOptions};
pub use residual::{check_particle, check_state, residual, Rates};
