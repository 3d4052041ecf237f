//! The semi-discrete SPH-MLS scheme of eq. (10).

pub mod conservative_area;
mod options;
mod residual;

pub use options::{AreaForm, FaceGradient, JumpResidual, Reconstruction, SchemeOptions};
pub use residual::{check_state, residual, Geometry, Rates};
