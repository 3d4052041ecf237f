//! Errors the solver reports instead of producing NaNs or panicking.

use thiserror::Error;

/// Everything that can go wrong inside the solver, each variant naming the
/// particle, parameter or field at fault.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolverError {
    /// The MLS moment matrix of eq. (13) is singular or too badly conditioned
    /// to invert: the particle has too few (or too collinear) neighbours for the basis.
    #[error(
        "MLS moment matrix of particle {particle} at {position:?} is singular or badly conditioned \
         (relative pivot {pivot:.1e} for basis term {term}): {neighbours} neighbours with nonzero \
         weight for a basis of {basis_terms} terms; increase sigma or use a lower degree"
    )]
    SingularMoments {
        particle: usize,
        position: Vec<f64>,
        neighbours: usize,
        basis_terms: usize,
        term: usize,
        pivot: f64,
    },
    /// A user or case parameter outside its allowed range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        name: &'static str,
        value: String,
        reason: String,
    },
    /// The flow state left the physical range (non-finite, or non-positive
    /// density or pressure) during time integration.
    #[error(
        "non-physical state at step {step}, t = {time:.6e}: particle {particle} at {position:?} has \
         {field} = {value:.6e} (state {state:?})"
    )]
    NonPhysicalState {
        step: usize,
        time: f64,
        particle: usize,
        position: Vec<f64>,
        field: &'static str,
        value: f64,
        state: Vec<f64>,
    },
    /// A fluid particle lies on or behind a wall, within its ghost band
    /// (DESIGN.md 3): the wall is oriented the wrong way or cuts the fluid.
    #[error(
        "fluid particle {particle} at {position:?} lies on or behind wall {wall} (signed distance \
         {distance:.3e} along the outward normal): the fluid must lie on the left of each segment"
    )]
    WallSide {
        particle: usize,
        position: Vec<f64>,
        wall: usize,
        distance: f64,
    },
    /// The support of a particle is not full next to a boundary (DESIGN.md 3):
    /// in some direction no neighbour lies far enough.
    #[error(
        "particle {particle} at {position:?} ({role}) has an incomplete support: it reaches only \
         {reach:.3} h along {direction:?} with {neighbours} neighbours; a boundary without a wall, \
         a gap at a corner between walls, or a fluid region thinner than two supports"
    )]
    IncompleteSupport {
        particle: usize,
        position: Vec<f64>,
        neighbours: usize,
        /// The shortest reach of the support, in smoothing lengths, and its direction.
        reach: f64,
        direction: Vec<f64>,
        /// `fluid`, or which fluid particle and wall a ghost mirrors.
        role: String,
    },
}

impl SolverError {
    /// Shorthand for [`SolverError::InvalidParameter`].
    pub fn invalid(
        name: &'static str,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        SolverError::InvalidParameter {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Result type of the solver.
pub type Result<T> = std::result::Result<T, SolverError>;
