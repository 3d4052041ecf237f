//! The equations: conservative state and ideal gas (Section 2, eqs. 3, 6),
//! the hyperbolic flux with transport velocity (eq. 4), and Riemann solvers
//! (eqs. 14-15 and the low-Mach correction of DESIGN.md 2.2a), and the
//! viscous flux (eqs. 5, 17).

mod eos;
mod flux;
mod riemann;
mod viscous;

pub use eos::{IdealGas, Primitive, State};
pub use flux::normal_flux;
pub use riemann::RiemannSolver;
pub use viscous::{viscous_normal_flux, ThermalState, Viscosity, ViscosityLaw};
