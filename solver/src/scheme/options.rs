//! The scheme's options (the paper's reading is [`SchemeOptions::default`]):
//! the area vector (eq. 7), the reconstructed variables (eq. 16), the viscous
//! face gradient (eq. 17), and the jump damping with its residual.

use crate::mls::Weight;
use crate::physics::{IdealGas, RiemannSolver, Viscosity};

/// How the area vector `A_ij` of a pair is formed (DESIGN.md 2.2b).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AreaForm {
    /// The paper's `A_ij = V_i g_ij - V_j g_ji` (eq. 7; antisymmetric, so the
    /// flux sum is pairwise conservative).
    #[default]
    Symmetric,
    /// The collocation (Finite Point Method) limit `A_ij = 2 V_i g_ij`:
    /// consistent on any cloud but not pairwise conservative.
    Strong,
    /// The paper's areas corrected, by the least change, onto the closure
    /// `sum_j A_ij = 0` on any cloud, antisymmetry kept
    /// ([`crate::scheme::conservative_area`]): exactly conservative and free-stream
    /// preserving without the per-particle term of eq. (10), and stable on
    /// jittered clouds, but first order in its truncation error off the
    /// lattice. Periodic domains only.
    Conservative,
}

impl AreaForm {
    /// Every form, in the order the reports list them.
    pub const ALL: [Self; 3] = [Self::Symmetric, Self::Strong, Self::Conservative];

    /// Parses a [`AreaForm::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The name [`AreaForm::from_name`] accepts.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Symmetric => "symmetric",
            Self::Strong => "strong",
            Self::Conservative => "conservative",
        }
    }

    /// How a reading names it (eq. 7).
    pub const fn label(self) -> &'static str {
        match self {
            Self::Symmetric => "symmetric area",
            Self::Strong => "strong area",
            Self::Conservative => "conservative area",
        }
    }

    /// Every [`AreaForm::name`], for parameter lists.
    pub const NAMES: [&'static str; 3] = {
        let mut names = [""; 3];
        let mut k = 0;
        while k < names.len() {
            names[k] = Self::ALL[k].name();
            k += 1;
        }
        names
    };
}

/// Which variables the MLS fits reconstruct at the midpoints (eq. 16).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Reconstruction {
    /// Conservative variables (rho, rho u, rho E), as in the paper.
    #[default]
    Conservative,
    /// Primitive variables (rho, u, p).
    Primitive,
}

impl Reconstruction {
    /// Every variable set, the paper's first.
    pub const ALL: [Self; 2] = [Self::Conservative, Self::Primitive];

    /// Parses a [`Reconstruction::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.name() == name)
    }

    /// The name [`Reconstruction::from_name`] accepts.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Conservative => "conservative",
            Self::Primitive => "primitive",
        }
    }

    /// Every [`Reconstruction::name`], for parameter lists.
    pub const NAMES: [&'static str; 2] = [Self::ALL[0].name(), Self::ALL[1].name()];

    /// How a reading names it (eq. 16).
    pub const fn label(self) -> &'static str {
        match self {
            Self::Conservative => "conservative reconstruction",
            Self::Primitive => "primitive reconstruction",
        }
    }
}

/// How the viscous flux (eq. 17) takes the velocity and temperature
/// gradients at a face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FaceGradient {
    /// Each side's MLS-fit gradient at the midpoint, as eq. (17) reads.
    #[default]
    Fit,
    /// Each side's fit gradient with the component along `x_j - x_i` of the
    /// two sides' mean replaced by the difference quotient of the particle
    /// values, `(phi_j - phi_i) / |x_j - x_i|` (the edge-normal correction
    /// of unstructured finite volumes). Exact where the fits are (quadratic
    /// fields), it damps the odd-even modes that a least-squares fit aliases
    /// to a gradient of the wrong sign (a fix beside the paper's scheme, not in
    /// DESIGN.md: see the cylinder-40 report).
    Corrected,
}

impl FaceGradient {
    /// Every face gradient, the paper's first.
    pub const ALL: [Self; 2] = [Self::Fit, Self::Corrected];

    /// Parses a [`FaceGradient::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|g| g.name() == name)
    }

    /// The name [`FaceGradient::from_name`] accepts.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Fit => "fit",
            Self::Corrected => "corrected",
        }
    }

    /// Every [`FaceGradient::name`], for parameter lists.
    pub const NAMES: [&'static str; 2] = [Self::ALL[0].name(), Self::ALL[1].name()];

    /// How a reading names it (eq. 17).
    pub const fn label(self) -> &'static str {
        match self {
            Self::Fit => "fit face gradient",
            Self::Corrected => "corrected face gradient",
        }
    }
}

/// The gradient term of the jump damping's residual
/// `r = (phi_j - phi_i) - (g_i + g_j) . (x_j - x_i) / 2` (see
/// [`SchemeOptions::jump_damping`]); both forms vanish on quadratic fields.
/// For a Fourier mode of phase `theta` per half separation and exact
/// gradients, r is the jump times `1 - theta / sin(theta)` with the
/// midpoint's gradients (negative: the damping feeds the mode) and
/// `1 - theta cot(theta)` with the particles' (positive: it damps it).
/// Quadratic fits underestimate the gradient enough to keep the midpoint form
/// dissipative; cubic fits do not (DESIGN.md 2.2b). The Hermite form adds the
/// Euler-Maclaurin end correction `(H_j - H_i)[s, s] / 12` of the fits'
/// Hessians at the particles: it vanishes on cubic fields, so it damps smooth
/// flows two orders less, and its factor `1 - theta cot(theta) - theta² / 3`
/// is still positive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum JumpResidual {
    /// `g_i`, `g_j`: each fit's gradient at the midpoint (midpoint rule).
    #[default]
    Midpoint,
    /// `g_i`, `g_j`: each fit's gradient at its own particle (trapezoidal rule).
    Trapezoid,
    /// The trapezoid with the Hessian end correction (Euler-Maclaurin).
    Hermite,
}

impl JumpResidual {
    pub const ALL: [Self; 3] = [Self::Midpoint, Self::Trapezoid, Self::Hermite];
    /// The names [`JumpResidual::from_name`] accepts.
    pub const NAMES: [&'static str; 3] = [
        Self::Midpoint.name(),
        Self::Trapezoid.name(),
        Self::Hermite.name(),
    ];

    /// Parses `midpoint`, `trapezoid` or `hermite`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.name() == name)
    }

    /// The name [`JumpResidual::from_name`] accepts.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Midpoint => "midpoint",
            Self::Trapezoid => "trapezoid",
            Self::Hermite => "hermite",
        }
    }
}

/// The discretisation choices of the scheme.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchemeOptions {
    /// MLS basis degree k (1, 2 or 3; the paper names none, DESIGN.md 2.1).
    pub degree: usize,
    pub weight: Weight,
    pub area: AreaForm,
    pub reconstruction: Reconstruction,
    pub riemann: RiemannSolver,
    /// Viscosity and heat conduction (eqs. 5, 17); `None` for the Euler equations.
    pub viscosity: Option<Viscosity>,
    /// The face gradients of the viscous flux (unused without viscosity).
    pub face_gradient: FaceGradient,
    /// Coefficient alpha >= 0 of the odd-even damping of the reconstruction:
    /// each side's midpoint value moves by `-+ alpha r / 2`, with
    /// `r = (phi_j - phi_i) - (grad_i + grad_j) . (x_j - x_i) / 2` from the
    /// particle values and the two fits' gradients ([`JumpResidual`]). r
    /// vanishes for the quadratic fields the fits reproduce, so the order is
    /// kept, but it is O(1) on an odd-even mode, whose reconstructed jump the
    /// quadratic fits alias to the wrong sign on a lattice (and so the Riemann
    /// solver's dissipation feeds it). 0, the paper's scheme, turns it off.
    pub jump_damping: f64,
    /// Where r takes the fits' gradients.
    pub jump_residual: JumpResidual,
    pub gas: IdealGas,
}

impl Default for SchemeOptions {
    /// The paper's scheme, [`crate::reading::Reading`] `paper (k = 2)`:
    /// quadratic basis, symmetric area, conservative reconstruction, Rusanov
    /// flux, fit face gradients, no jump damping, air.
    fn default() -> Self {
        Self {
            degree: 2,
            weight: Weight::CubicSpline,
            area: AreaForm::Symmetric,
            reconstruction: Reconstruction::Conservative,
            riemann: RiemannSolver::Rusanov,
            viscosity: None,
            face_gradient: FaceGradient::Fit,
            jump_damping: 0.0,
            jump_residual: JumpResidual::Midpoint,
            gas: IdealGas::default(),
        }
    }
}
