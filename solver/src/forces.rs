//! Forces on a body and the wall pressure (DESIGN.md 3): the traction
//! `-p n + tau . n` (the stress of eq. 5) sampled at points of the wall and
//! summed with their surface elements, `F = sum_b S_b (-p_b n_b + tau_b . n_b)`,
//! n_b the unit normal out of the body (into the fluid). The paper gives no
//! formula; this is a **[choice]**: at each wall point the pressure and the
//! velocity gradient come from the MLS fit (eqs. 12-13, 19-24) of the nearest
//! fluid particle, whose support holds the ghosts behind the wall, evaluated
//! at the wall point.

use crate::boundary::Circle;
use crate::cloud::Point;
use crate::error::{Result, SolverError};
use crate::linear::Linear;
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

/// Samples the traction at fixed wall points of a simulation: each point
/// uses the fit of its nearest fluid particle, found once.
#[derive(Clone, Debug)]
pub struct WallSampler<const D: usize> {
    points: Vec<WallPoint<D>>,
    /// The fluid particle whose fit each point uses.
    nearest: Vec<usize>,
}

impl<const D: usize> WallSampler<D> {
    /// The sampler of `points` on the fluid particles of `sim`. Errors: no
    /// points, a non-unit normal, a non-positive surface element, or a point
    /// farther than a support radius (2h) from every fluid particle.
    pub fn new(sim: &Simulation<D>, points: Vec<WallPoint<D>>) -> Result<Self> {
        if points.is_empty() {
            return Err(SolverError::invalid(
                "wall_points",
                0,
                "at least one wall point is needed",
            ));
        }
        let n_fluid = sim.n_fluid();
        let mut nearest = Vec::with_capacity(points.len());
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
            nearest.push(k);
        }
        Ok(Self { points, nearest })
    }

    /// The wall points.
    pub fn points(&self) -> &[WallPoint<D>] {
        &self.points
    }

    /// The pressure and viscous traction at every wall point from the current
    /// states (fluid and ghosts), and their sums over the wall.
    pub fn sample(&self, sim: &Simulation<D>) -> BodyForce<D> {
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
        let mut pressure = [0.0; D];
        let mut viscous = [0.0; D];
        let mut samples = Vec::with_capacity(self.points.len());
        let mut a_prim = vec![Primitive::zero(); m];
        let mut a_thermal = vec![ThermalState::zero(); m];
        for (point, &k) in self.points.iter().zip(&self.nearest) {
            let offset = sim.cloud.domain.separation(&sim.cloud.x[k], &point.x);
            ops.coefficients(nb, k, &prims, &mut a_prim);
            let p = ops.evaluate(k, &a_prim, &offset, [0; D]).p;
            let shear = match &sim.options.viscosity {
                Some(visc) => {
                    ops.coefficients(nb, k, &thermal, &mut a_thermal);
                    let value = ops.evaluate(k, &a_thermal, &offset, [0; D]);
                    let grad: [ThermalState<D>; D] = std::array::from_fn(|d| {
                        let mut alpha = [0u8; D];
                        alpha[d] = 1;
                        ops.evaluate(k, &a_thermal, &offset, alpha)
                    });
                    viscous_normal_flux(visc, &gas, &value, &grad, &point.normal).mom
                }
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
