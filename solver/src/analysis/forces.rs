//! Forces on a body and the wall pressure (DESIGN.md 3): the traction
//! `-p n + tau . n` (the stress of eq. 5) sampled at points of the wall and
//! summed with their surface elements, `F = sum_b S_b (-p_b n_b + tau_b . n_b)`,
//! n_b the unit normal out of the body (into the fluid). The paper gives no
//! formula; this is a **[choice]** of two fits for the pressure and the
//! velocity gradient at each wall point ([`WallFit`]):
//! - `Ghosts` (the default): the MLS fit (eqs. 12-13, 19-24) of the nearest
//!   fluid particle, whose support holds the ghosts behind the wall, evaluated
//!   at the wall point. The ghosts continue the velocity oddly through the
//!   wall, exact for a linear profile, but `u_t = a n + b n²` becomes
//!   `a n + b n |n|`: the wall shear is wrong by O(b h), first order, wherever
//!   the pressure varies along the wall (`2 mu b = dp/ds`).
//! - `OneSided`: a fit centred on the wall point over the fluid particles
//!   around it, ghosts left out, the velocity fit holding the wall point at
//!   the velocity of its no-slip wall: exact for quadratics and second order
//!   in the shear (test
//!   `wall_shear_stress_of_a_curved_profile_converges_at_second_order`).

use crate::boundary::{Circle, WallKind};
use crate::cloud::Point;
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::mls::point_fit;
use crate::physics::{viscous_normal_flux, Primitive, ThermalState};
use crate::time::Simulation;

/// A point of a body's surface with its share of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallPoint<const D: usize> {
    pub x: Point<D>,
    /// Unit normal out of the body, into the fluid.
    pub normal: Point<D>,
    /// Surface element S_b (a length in 2D).
    pub area: f64,
}

/// `n` equally spaced points on a circular body, at the angles `2 pi k / n`
/// from the positive x axis, each with the arc `2 pi R / n` (the midpoint
/// rule, spectrally accurate for a smooth periodic traction).
pub fn circle_points(circle: &Circle, n: usize) -> Result<Vec<WallPoint<2>>> {
    if n < 3 {
        return Err(SolverError::invalid(
            "wall_points",
            n,
            "at least 3 points are needed on a circle",
        ));
    }
    let dtheta = 2.0 * std::f64::consts::PI / n as f64;
    Ok((0..n)
        .map(|k| {
            let (s, c) = (k as f64 * dtheta).sin_cos();
            WallPoint {
                x: [
                    circle.centre[0] + circle.radius * c,
                    circle.centre[1] + circle.radius * s,
                ],
                normal: [c, s],
                area: circle.radius * dtheta,
            }
        })
        .collect())
}

/// The traction at one wall point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSample<const D: usize> {
    pub point: WallPoint<D>,
    /// Pressure at the wall point.
    pub p: f64,
    /// The viscous traction `tau . n` (zero without viscosity).
    pub shear: Point<D>,
}

/// The force on a body, its pressure and viscous parts, and the wall samples.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyForce<const D: usize> {
    /// `sum_b S_b (-p_b n_b)`.
    pub pressure: Point<D>,
    /// `sum_b S_b tau_b . n_b`.
    pub viscous: Point<D>,
    pub samples: Vec<WallSample<D>>,
}

impl<const D: usize> BodyForce<D> {
    /// The total force, pressure plus viscous.
    pub fn total(&self) -> Point<D> {
        std::array::from_fn(|d| self.pressure[d] + self.viscous[d])
    }
}

/// How [`WallSampler`] fits the pressure and the velocity gradient at a
/// wall point (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WallFit {
    /// The nearest fluid particle's fit, through the ghosts: first order in
    /// the wall shear where the pressure varies along the wall.
    #[default]
    Ghosts,
    /// A one-sided fit centred on the wall point over the fluid particles:
    /// second order.
    OneSided,
}

impl WallFit {
    /// Every fit, the default first.
    pub const ALL: [Self; 2] = [Self::Ghosts, Self::OneSided];

    /// Parses a [`WallFit::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The name [`WallFit::from_name`] parses.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Ghosts => "ghosts",
            Self::OneSided => "one-sided",
        }
    }

    /// Every [`WallFit::name`], for parameter lists.
    pub const NAMES: [&'static str; 2] = [Self::ALL[0].name(), Self::ALL[1].name()];
}

/// Samples the traction at fixed wall points of a simulation whose cloud
/// does not move (Eulerian): each point's stencil is found once.
#[derive(Clone, Debug)]
pub struct WallSampler<const D: usize> {
    points: Vec<WallPoint<D>>,
    stencils: Stencils<D>,
}

/// The fits of the wall points, one per point.
#[derive(Clone, Debug)]
enum Stencils<const D: usize> {
    /// The fluid particle whose fit each point uses.
    Ghosts(Vec<usize>),
    OneSided(Vec<OneSidedFit<D>>),
}

/// A one-sided fit of a wall point: the fluid particles with the weights of
/// their values in the value and the gradient at the point, for the pressure
/// and temperature; the same for the velocity, whose fit also holds the wall
/// point itself at the velocity of its no-slip wall (`wall`).
#[derive(Clone, Debug)]
struct OneSidedFit<const D: usize> {
    fluid: Vec<(usize, f64, Point<D>)>,
    velocity: Vec<(usize, f64, Point<D>)>,
    wall: Option<(Point<D>, f64, Point<D>)>,
}

/// The velocity of the no-slip wall through `x` (within `1e-9 h` of it), if
/// `x` lies on one.
fn no_slip_velocity<const D: usize>(sim: &Simulation<D>, x: &Point<D>, h: f64) -> Option<Point<D>> {
    sim.boundary()?
        .walls()
        .iter()
        .find_map(|wall| match wall.kind {
            WallKind::NoSlip { velocity, .. } => {
                let distance = wall.surface.signed_distance(x)?;
                (distance.abs() <= 1e-9 * h).then_some(velocity)
            }
            _ => None,
        })
}

impl<const D: usize> WallSampler<D> {
    /// The sampler of `points` on the fluid particles of `sim`, fitting by
    /// `fit`. Errors: no points, a non-unit normal, a non-positive surface
    /// element, a point farther than a support radius (2h) from every fluid
    /// particle, or (one-sided) too few fluid particles around a point for
    /// the basis.
    pub fn new(sim: &Simulation<D>, points: Vec<WallPoint<D>>, fit: WallFit) -> Result<Self> {
        if points.is_empty() {
            return Err(SolverError::invalid(
                "wall_points",
                0,
                "at least one wall point is needed",
            ));
        }
        let mut nearest = Vec::with_capacity(points.len());
        for (b, p) in points.iter().enumerate() {
            nearest.push(nearest_fluid(sim, b, p)?);
        }
        let stencils = match fit {
            WallFit::Ghosts => Stencils::Ghosts(nearest),
            WallFit::OneSided => Stencils::OneSided(
                points
                    .iter()
                    .zip(nearest)
                    .enumerate()
                    .map(|(b, (p, k))| one_sided_fit(sim, b, p, k))
                    .collect::<Result<_>>()?,
            ),
        };
        Ok(Self { points, stencils })
    }

    /// The wall points.
    pub fn points(&self) -> &[WallPoint<D>] {
        &self.points
    }

    /// The pressure and viscous traction at every wall point from the current
    /// states, and their sums over the wall.
    pub fn sample(&self, sim: &Simulation<D>) -> BodyForce<D> {
        let gas = sim.options.gas;
        let at_points = match &self.stencils {
            Stencils::Ghosts(nearest) => ghost_fits(sim, &self.points, nearest),
            Stencils::OneSided(fits) => fits.iter().map(|f| f.evaluate(sim)).collect(),
        };
        let mut pressure = [0.0; D];
        let mut viscous = [0.0; D];
        let mut samples = Vec::with_capacity(self.points.len());
        for (point, (p, value, grad)) in self.points.iter().zip(at_points) {
            let shear = match &sim.options.viscosity {
                Some(visc) => viscous_normal_flux(visc, &gas, &value, &grad, &point.normal).mom,
                None => [0.0; D],
            };
            for d in 0..D {
                pressure[d] -= point.area * p * point.normal[d];
                viscous[d] += point.area * shear[d];
            }
            samples.push(WallSample {
                point: *point,
                p,
                shear,
            });
        }
        BodyForce {
            pressure,
            viscous,
            samples,
        }
    }
}

/// Pressure, velocity and temperature, and their gradient, at a wall point.
type WallValues<const D: usize> = (f64, ThermalState<D>, [ThermalState<D>; D]);

/// The nearest fluid particle of wall point `b`, after checking the point.
fn nearest_fluid<const D: usize>(sim: &Simulation<D>, b: usize, p: &WallPoint<D>) -> Result<usize> {
    let norm: f64 = p.normal.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !((norm - 1.0).abs() < 1e-9 && p.area > 0.0 && p.area.is_finite()) {
        return Err(SolverError::invalid(
            "wall_points",
            b,
            format!(
                "wall point {b} at {:?} needs a unit normal (|n| = {norm}) and a positive \
                 surface element (S = {})",
                p.x, p.area
            ),
        ));
    }
    let dist2 = |i: usize| -> f64 {
        let s = sim.cloud.domain.separation(&p.x, &sim.cloud.x[i]);
        s.iter().map(|c| c * c).sum()
    };
    let k = (0..sim.n_fluid())
        .min_by(|&a, &c| dist2(a).total_cmp(&dist2(c)))
        .ok_or_else(|| SolverError::invalid("particles", 0, "no fluid particles"))?;
    if dist2(k).sqrt() > 2.0 * sim.cloud.h[k] {
        return Err(SolverError::invalid(
            "wall_points",
            b,
            format!(
                "wall point {b} at {:?} is {:.3e} from the nearest fluid particle {k}, \
                 beyond its support radius {:.3e}",
                p.x,
                dist2(k).sqrt(),
                2.0 * sim.cloud.h[k]
            ),
        ));
    }
    Ok(k)
}

/// The fits of the nearest fluid particles, ghosts included, evaluated at
/// the wall points.
fn ghost_fits<const D: usize>(
    sim: &Simulation<D>,
    points: &[WallPoint<D>],
    nearest: &[usize],
) -> Vec<WallValues<D>> {
    let gas = sim.options.gas;
    let geometry = sim.geometry();
    let (nb, ops) = (&geometry.neighbours, &geometry.operators);
    let prims: Vec<Primitive<D>> = sim.states.iter().map(|u| gas.primitive(u)).collect();
    let thermal: Vec<ThermalState<D>> = prims
        .iter()
        .map(|w| ThermalState {
            u: w.u,
            t: gas.temperature(w),
        })
        .collect();
    let m = ops.terms();
    let mut a_prim = vec![Primitive::zero(); m];
    let mut a_thermal = vec![ThermalState::zero(); m];
    points
        .iter()
        .zip(nearest)
        .map(|(point, &k)| {
            let offset = sim.cloud.domain.separation(&sim.cloud.x[k], &point.x);
            ops.coefficients(nb, k, &prims, &mut a_prim);
            ops.coefficients(nb, k, &thermal, &mut a_thermal);
            let p = ops.evaluate(k, &a_prim, &offset, [0; D]).p;
            let value = ops.evaluate(k, &a_thermal, &offset, [0; D]);
            let grad = std::array::from_fn(|d| {
                let mut alpha = [0u8; D];
                alpha[d] = 1;
                ops.evaluate(k, &a_thermal, &offset, alpha)
            });
            (p, value, grad)
        })
        .collect()
}

/// The one-sided fit of wall point `b` over the fluid particles of the
/// support of its nearest fluid particle k.
fn one_sided_fit<const D: usize>(
    sim: &Simulation<D>,
    b: usize,
    p: &WallPoint<D>,
    k: usize,
) -> Result<OneSidedFit<D>> {
    let geometry = sim.geometry();
    let (nb, ops) = (&geometry.neighbours, &geometry.operators);
    let h = sim.cloud.h[k];
    // x_j - x_b = (x_j - x_k) + (x_k - x_b) for the fluid j around k.
    let to_k = sim.cloud.domain.separation(&p.x, &sim.cloud.x[k]);
    let (fluid, mut separations) = nb.seen_from(k, &to_k, sim.n_fluid());
    let refusal = |(term, pivot, weighted): (usize, f64, usize)| {
        SolverError::invalid(
            "wall_points",
            b,
            format!(
                "wall point {b} at {:?}: the one-sided fit over {weighted} points around fluid \
                 particle {k} is singular for a basis of {} terms (term {term}, relative pivot \
                 {pivot:.1e})",
                p.x,
                ops.terms()
            ),
        )
    };
    let with = |weights: Vec<(f64, Point<D>)>| -> Vec<(usize, f64, Point<D>)> {
        fluid
            .iter()
            .zip(weights)
            .map(|(&j, (v, g))| (j, v, g))
            .collect()
    };
    let fluid_fit = with(point_fit(ops.basis(), ops.weight(), &separations, h).map_err(refusal)?);
    let (velocity, wall) = match no_slip_velocity(sim, &p.x, h) {
        Some(u_wall) => {
            separations.push([0.0; D]);
            let mut weights =
                point_fit(ops.basis(), ops.weight(), &separations, h).map_err(refusal)?;
            let (v, g) = weights.pop().expect("the wall point's weights");
            (with(weights), Some((u_wall, v, g)))
        }
        None => (fluid_fit.clone(), None),
    };
    Ok(OneSidedFit {
        fluid: fluid_fit,
        velocity,
        wall,
    })
}

impl<const D: usize> OneSidedFit<D> {
    fn evaluate(&self, sim: &Simulation<D>) -> WallValues<D> {
        let gas = sim.options.gas;
        let mut p = 0.0;
        let mut value = ThermalState::<D>::zero();
        let mut grad = [ThermalState::<D>::zero(); D];
        // `fluid` and `velocity` list the same particles in the same order.
        for (&(j, v, g), &(_, v_u, g_u)) in self.fluid.iter().zip(&self.velocity) {
            let w = gas.primitive(&sim.states[j]);
            let t = gas.temperature(&w);
            p += v * w.p;
            value.t += v * t;
            for d in 0..D {
                grad[d].t += g[d] * t;
            }
            add_velocity(&mut value, &mut grad, &w.u, v_u, &g_u);
        }
        if let Some((u_wall, v, g)) = &self.wall {
            add_velocity(&mut value, &mut grad, u_wall, *v, g);
        }
        (p, value, grad)
    }
}

/// Adds the velocity `u` with value weight `v` and gradient weights `g`.
fn add_velocity<const D: usize>(
    value: &mut ThermalState<D>,
    grad: &mut [ThermalState<D>; D],
    u: &Point<D>,
    v: f64,
    g: &Point<D>,
) {
    for c in 0..D {
        value.u[c] += v * u[c];
        for d in 0..D {
            grad[d].u[c] += g[d] * u[c];
        }
    }
}
