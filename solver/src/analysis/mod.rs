//! What is measured on a flow state.

pub mod diagnostics;
pub mod forces;
pub mod stability;
pub mod turbulence;
