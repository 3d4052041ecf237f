//! Moving Least Squares (Section 3.1, eqs. 11-13): the polynomial basis, the
//! weight function, and the per-particle operators `B_i = M_i⁻¹ P_i W_i`.

mod basis;
mod operator;
mod weight;

pub use basis::{depends_on_axis, Basis, MAX_TERMS};
pub use operator::{point_fit, point_second_derivative, MlsOperators, Refusal};
pub use weight::Weight;
