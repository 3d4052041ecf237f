//! The transport velocity w of the ALE formulation (Section 2, DESIGN.md 2.3):
//! Eulerian (w = 0), Lagrangian (w = u), or a prescribed field.

use crate::cloud::{Cloud, Point};
use crate::physics::State;
use std::sync::Arc;

/// A prescribed transport velocity `w(x, t)`.
pub type VelocityField<const D: usize> = Arc<dyn Fn(&Point<D>, f64) -> Point<D> + Send + Sync>;

/// How particles move.
#[derive(Clone)]
pub enum Transport<const D: usize> {
    /// Fixed nodes, `w = 0`: neighbours and MLS operators are built once.
    Eulerian,
    /// Particles move with the fluid, `w = u`.
    Lagrangian,
    /// A user-supplied field `w(x, t)`.
    Prescribed(VelocityField<D>),
}

impl<const D: usize> std::fmt::Debug for Transport<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl<const D: usize> Transport<D> {
    /// `eulerian`, `lagrangian` or `prescribed`.
    pub fn name(&self) -> &'static str {
        match self {
            Transport::Eulerian => "eulerian",
            Transport::Lagrangian => "lagrangian",
            Transport::Prescribed(_) => "prescribed",
        }
    }

    /// True when particles move, so geometry must be rebuilt every stage.
    pub fn moves(&self) -> bool {
        !matches!(self, Transport::Eulerian)
    }

    /// The transport velocity of every particle at time t.
    pub fn velocities(&self, cloud: &Cloud<D>, states: &[State<D>], time: f64) -> Vec<Point<D>> {
        match self {
            Transport::Eulerian => vec![[0.0; D]; cloud.len()],
            Transport::Lagrangian => states
                .iter()
                .map(|u| std::array::from_fn(|d| u.mom[d] / u.rho))
                .collect(),
            Transport::Prescribed(field) => cloud.x.iter().map(|x| field(x, time)).collect(),
        }
    }
}
