//! The transport velocity w of the ALE formulation (Section 2, DESIGN.md 2.3):
//! Eulerian (w = 0), Lagrangian (w = u), or a prescribed field.

use crate::cloud::{Cloud, Point};
use crate::neighbours::Neighbours;
use crate::physics::State;
use rayon::prelude::*;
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
    /// Lagrangian plus the particle shifting of DESIGN.md 2.3 **[choice, after
    /// the paper's ref. 23 and Xu et al. 2009]**:
    /// `w_i = u_i + C U_max sum_j (rbar_i / r_ij)² e_ji`, `e_ji = (x_i - x_j) / r_ij`,
    /// `rbar_i` the mean neighbour distance of i. Because the fluxes carry
    /// `u - w`, the shift needs no correction term.
    Shifted { coefficient: f64 },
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
            Transport::Shifted { .. } => "lagrangian+shifting",
            Transport::Prescribed(_) => "prescribed",
        }
    }

    /// True when particles move, so geometry must be rebuilt every stage.
    pub fn moves(&self) -> bool {
        !matches!(self, Transport::Eulerian)
    }

    /// The transport velocity of every particle at time t.
    pub fn velocities(
        &self,
        cloud: &Cloud<D>,
        neighbours: &Neighbours<D>,
        states: &[State<D>],
        time: f64,
    ) -> Vec<Point<D>> {
        match self {
            Transport::Shifted { coefficient } => {
                let u: Vec<Point<D>> = states
                    .iter()
                    .map(|s| std::array::from_fn(|d| s.mom[d] / s.rho))
                    .collect();
                let u_max = u
                    .iter()
                    .map(|v| v.iter().map(|c| c * c).sum::<f64>().sqrt())
                    .fold(0.0, f64::max);
                (0..cloud.len())
                    .into_par_iter()
                    .map(|i| {
                        let mut w = u[i];
                        let others = neighbours
                            .of(i)
                            .iter()
                            .zip(neighbours.separations(i))
                            .filter(|(&j, _)| j as usize != i)
                            .map(|(_, s)| s.iter().map(|c| c * c).sum::<f64>().sqrt());
                        let (sum_r, count) = others.fold((0.0, 0usize), |(a, n), r| (a + r, n + 1));
                        if count == 0 {
                            return w;
                        }
                        let rbar = sum_r / count as f64;
                        for (&j, s) in neighbours.of(i).iter().zip(neighbours.separations(i)) {
                            let r = s.iter().map(|c| c * c).sum::<f64>().sqrt();
                            if j as usize == i || r == 0.0 {
                                continue;
                            }
                            let scale = coefficient * u_max * (rbar / r).powi(2) / r;
                            for d in 0..D {
                                w[d] -= scale * s[d];
                            }
                        }
                        w
                    })
                    .collect()
            }
            Transport::Eulerian => vec![[0.0; D]; cloud.len()],
            Transport::Lagrangian => states
                .iter()
                .map(|u| std::array::from_fn(|d| u.mom[d] / u.rho))
                .collect(),
            Transport::Prescribed(field) => cloud.x.iter().map(|x| field(x, time)).collect(),
        }
    }
}
