//! Moving Least Squares (Section 3.1, eqs. 11-13): the polynomial basis, the
//! weight function, and the per-particle operators `B_i = M_i⁻¹ P_i W_i`.

mod basis;
mod operator;
mod point_fit;
mod weight;

pub use basis::{depends_on_axis, odd_terms, Basis, MAX_TERMS};
pub use operator::{MlsOperators, Refusal};
pub use point_fit::{point_fit, point_second_derivative};
pub use weight::Weight;
