//! Forces on a body and the wall pressure (DESIGN.md 3): the traction
//! `-p n + tau . n` (the stress of eq. 5) sampled at points of the wall and
//! summed with their surface elements, `F = sum_b S_b (-p_b n_b + tau_b . n_b)`,
//! n_b the unit normal out of the body (into the fluid). The paper gives no
//! formula; this is a **[choice]**: at each wall point the pressure and the
//! velocity gradient come from a one-sided MLS fit (eqs. 12-13) centred on
//! the wall point, over the fluid particles of the support of the nearest
//! one, ghosts left out; on a no-slip wall the velocity fit also holds the
//! wall point itself at the wall's velocity. The ghosts continue the velocity
//! oddly through the wall, which is exact for a linear profile but turns
//! `u_t = a n + b n²` into `a n + b n |n|`: a fit through them gets the wall
//! shear wrong by O(b h), first order, wherever the pressure varies along the
//! wall (`mu b = dp/ds / 2`; test
//! `wall_shear_stress_of_a_curved_profile_converges_at_second_order`). The
//! one-sided fit is exact for quadratics and second order in the shear.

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

/// Samples the traction at fixed wall points of a simulation whose cloud
/// does not move (Eulerian): each point's one-sided fit is built once.
#[derive(Clone, Debug)]
pub struct WallSampler<const D: usize> {
    points: Vec<WallPoint<D>>,
    /// For each point, the fluid particles of its fit with the weights of
    /// their values in the value and the gradient at the point: pressure and
    /// temperature.
    fits: Vec<Vec<(usize, f64, Point<D>)>>,
    /// The same for the velocity, whose fit also holds the wall point itself
    /// with the velocity of its no-slip wall.
    velocity_fits: Vec<VelocityFit<D>>,
}

/// The velocity fit of a wall point: fluid particles and, on a no-slip wall,
/// the wall's velocity with its weights.
#[derive(Clone, Debug)]
struct VelocityFit<const D: usize> {
    fluid: Vec<(usize, f64, Point<D>)>,
    wall: Option<(Point<D>, f64, Point<D>)>,
}

/// The velocity of the no-slip wall through `x` (within `1e-9 h` of it), if
/// `x` lies on one.
fn no_slip_velocity<const D: usize>(sim: &Simulation<D>, x: &Point<D>, h: f64) -> Option<Point<D>> {
    sim.boundary()?
        .walls()
        .iter()
        .find_map(|wall| match wall.kind {
            WallKind::NoSlip { velocity } => {
                let distance = wall.surface.signed_distance(x)?;
                (distance.abs() <= 1e-9 * h).then_some(velocity)
            }
            _ => None,
        })
}

impl<const D: usize> WallSampler<D> {
    /// The sampler of `points` on the fluid particles of `sim`. Errors: no
    /// points, a non-unit normal, a non-positive surface element, a point
    /// farther than a support radius (2h) from every fluid particle, or too
    /// few fluid particles around a point for the basis of the fits.
    pub fn new(sim: &Simulation<D>, points: Vec<WallPoint<D>>) -> Result<Self> {
        if points.is_empty() {
            return Err(SolverError::invalid(
                "wall_points",
                0,
                "at least one wall point is needed",
            ));
        }
        let n_fluid = sim.n_fluid();
        let geometry = sim.geometry();
        let (nb, ops) = (&geometry.neighbours, &geometry.operators);
        let mut fits = Vec::with_capacity(points.len());
        let mut velocity_fits = Vec::with_capacity(points.len());
        for (b, p) in points.iter().enumerate() {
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
            let k = (0..n_fluid)
                .min_by(|&a, &c| dist2(a).total_cmp(&dist2(c)))
                .ok_or_else(|| SolverError::invalid("particles", 0, "no fluid particles"))?;
            let h = sim.cloud.h[k];
            if dist2(k).sqrt() > 2.0 * h {
                return Err(SolverError::invalid(
                    "wall_points",
                    b,
                    format!(
                        "wall point {b} at {:?} is {:.3e} from the nearest fluid particle {k}, \
                         beyond its support radius {:.3e}",
                        p.x,
                        dist2(k).sqrt(),
                        2.0 * h
                    ),
                ));
            }
            // x_j - x_b = (x_j - x_k) + (x_k - x_b) for the fluid j around k.
            let to_k = sim.cloud.domain.separation(&p.x, &sim.cloud.x[k]);
            let (fluid, separations): (Vec<usize>, Vec<Point<D>>) = nb
                .of(k)
                .iter()
                .zip(nb.separations(k))
                .filter(|(&j, _)| (j as usize) < n_fluid)
                .map(|(&j, s)| (j as usize, std::array::from_fn(|d| s[d] + to_k[d])))
                .unzip();
            let refusal = |(term, pivot, weighted): (usize, f64, usize)| {
                SolverError::invalid(
                    "wall_points",
                    b,
                    format!(
                        "wall point {b} at {:?}: the one-sided fit over {weighted} points around \
                         fluid particle {k} is singular for a basis of {} terms (term {term}, \
                         relative pivot {pivot:.1e})",
                        p.x,
                        ops.terms()
                    ),
                )
            };
            let weights = point_fit(ops.basis(), ops.weight(), &separations, h).map_err(refusal)?;
            let fluid_fit: Vec<(usize, f64, Point<D>)> = fluid
                .iter()
                .zip(weights)
                .map(|(&j, (v, g))| (j, v, g))
                .collect();
            let velocity_fit = match no_slip_velocity(sim, &p.x, h) {
                Some(velocity) => {
                    let mut with_wall = separations;
                    with_wall.push([0.0; D]);
                    let mut weights =
                        point_fit(ops.basis(), ops.weight(), &with_wall, h).map_err(refusal)?;
                    let (v, g) = weights.pop().expect("the wall point's weights");
                    VelocityFit {
                        fluid: fluid
                            .iter()
                            .zip(weights)
                            .map(|(&j, (v, g))| (j, v, g))
                            .collect(),
                        wall: Some((velocity, v, g)),
                    }
                }
                None => VelocityFit {
                    fluid: fluid_fit.clone(),
                    wall: None,
                },
            };
            fits.push(fluid_fit);
            velocity_fits.push(velocity_fit);
        }
        Ok(Self {
            points,
            fits,
            velocity_fits,
        })
    }

    /// The wall points.
    pub fn points(&self) -> &[WallPoint<D>] {
        &self.points
    }

    /// The pressure and viscous traction at every wall point from the
    /// current states of the fluid particles, and their sums over the wall.
    pub fn sample(&self, sim: &Simulation<D>) -> BodyForce<D> {
        let gas = sim.options.gas;
        let mut pressure = [0.0; D];
        let mut viscous = [0.0; D];
        let mut samples = Vec::with_capacity(self.points.len());
        let prims: Vec<Primitive<D>> = sim.states[..sim.n_fluid()]
            .iter()
            .map(|u| gas.primitive(u))
            .collect();
        let fits = self.fits.iter().zip(&self.velocity_fits);
        for (point, (fit, velocity_fit)) in self.points.iter().zip(fits) {
            let mut p = 0.0;
            let mut value = ThermalState::<D>::zero();
            let mut grad = [ThermalState::<D>::zero(); D];
            for &(j, v, g) in fit {
                let t = gas.temperature(&prims[j]);
                p += v * prims[j].p;
                value.t += v * t;
                for d in 0..D {
                    grad[d].t += g[d] * t;
                }
            }
            let velocities = velocity_fit
                .fluid
                .iter()
                .map(|&(j, v, g)| (prims[j].u, v, g))
                .chain(velocity_fit.wall);
            for (u, v, g) in velocities {
                for c in 0..D {
                    value.u[c] += v * u[c];
                    for d in 0..D {
                        grad[d].u[c] += g[d] * u[c];
                    }
                }
            }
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
