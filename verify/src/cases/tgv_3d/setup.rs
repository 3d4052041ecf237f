//! The flow of tgv-3d (Section 4.7): the vortex of eqs. (32)-(33) in the
//! periodic box [0, 2 pi]³.

use super::plan::{Plan, Variant};
use crate::problem::{CloudSpec, Problem};
use sphmls::Domain;
use std::f64::consts::PI;

/// The run of `variant` at `n³` particles: the lattice of the box, Eulerian,
/// with the flow's gas and viscosity in the reading's scheme.
pub fn problem(variant: Variant, n: usize, plan: &Plan) -> anyhow::Result<Problem<3>> {
    let flow = variant.flow;
    Ok(
        Problem::new("tgv-3d", Domain::periodic([0.0; 3], [2.0 * PI; 3])?)
            .cloud(CloudSpec::Lattice { n: [n; 3] })
            .sigma(plan.choices.sigma)
            .initial(move |x| flow.initial(x))
            .scheme(variant.options(plan)?),
    )
}
