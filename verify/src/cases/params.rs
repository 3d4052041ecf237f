//! The parameters of the cases by name and value type ([`Param`]): a case
//! names each in its [`crate::harness::ParamSpec`] by one of these and reads
//! it by the same one ([`crate::harness::Context::get`]), so a misspelt name
//! does not compile. The time loop's own are in [`crate::drive`].

use super::readings::Fix;
use crate::harness::{Param, ParamValue};
use sphmls::boundary::NoSlipGhosts;
use sphmls::forces::WallFit;
use sphmls::{AreaForm, FaceGradient, JumpResidual, Reconstruction, RiemannSolver};

/// Particles per axis of the only resolution run.
pub const N: Param<i64> = Param::new("n");
/// Smoothing length over particle spacing.
pub const SIGMA: Param<f64> = Param::new("sigma");
/// MLS basis degree.
pub const DEGREE: Param<i64> = Param::new("degree");
/// Variables reconstructed at the midpoints.
pub const RECONSTRUCTION: Param<Reconstruction> = Param::new("reconstruction");
/// Odd-even damping of the reconstruction.
pub const JUMP_DAMPING: Param<f64> = Param::new("jump_damping");
/// Gradients of the jump damping's residual.
pub const JUMP_RESIDUAL: Param<JumpResidual> = Param::new("jump_residual");
/// Area-vector form.
pub const AREA: Param<AreaForm> = Param::new("area");
/// Face gradient of the viscous flux.
pub const FACE_GRADIENT: Param<FaceGradient> = Param::new("face_gradient");
/// Riemann solver.
pub const RIEMANN: Param<RiemannSolver> = Param::new("riemann");
/// No-slip ghost velocity.
pub const WALL_GHOSTS: Param<NoSlipGhosts> = Param::new("wall_ghosts");
/// Fit of the wall pressure and shear for the forces.
pub const WALL_FIT: Param<WallFit> = Param::new("wall_fit");
/// CFL number.
pub const CFL: Param<f64> = Param::new("cfl");
/// End time.
pub const T_END: Param<f64> = Param::new("t_end");
/// Reynolds number.
pub const RE: Param<f64> = Param::new("re");
/// Mach number.
pub const MACH: Param<f64> = Param::new("mach");
/// The transports run (the case's words).
pub const ALE: Param<String> = Param::new("ale");
/// Most local time steps of a steady run.
pub const STEPS: Param<i64> = Param::new("steps");
/// Particles around the cylinder.
pub const N_THETA: Param<i64> = Param::new("n_theta");
/// Radius of the cylinder's cloud.
pub const OUTER_RADIUS: Param<f64> = Param::new("outer_radius");
/// Rings of the cylinder's cloud.
pub const N_RINGS: Param<i64> = Param::new("n_rings");
/// Seed of the random initial field.
pub const SEED: Param<i64> = Param::new("seed");
/// Particle shifting coefficient.
pub const SHIFT: Param<f64> = Param::new("shift");
/// The reading (fix) run.
pub const READING: Param<Fix> = Param::new("reading");

impl ParamValue for Fix {
    fn parse(text: &str) -> Option<Self> {
        Fix::from_name(text)
    }
}
