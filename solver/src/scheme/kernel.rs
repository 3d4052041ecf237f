//! The loop bodies of the [`residual`](super::residual()) for one face and
//! one particle: the two sides' states at the midpoint from their MLS fits
//! (eq. 16), with the odd-even jump damping of [`SchemeOptions::jump_damping`];
//! the Riemann flux `G_ij` (eqs. 14-15) and the viscous flux `F_E,ij` from
//! the fits' face gradients (eq. 17); the face speed and volume rate of the
//! ALE transport (DESIGN.md 2.3); and the per-particle term
//! `F_H(U_i, w_i) . sum_j A_ij` of eq. (10).

use super::geometry::Geometry;
use super::options::{FaceGradient, JumpResidual, Reconstruction, SchemeOptions};
use super::pairs::{Face, SIDE_BITS, SIDE_MASK};
use super::residual::{fill, fits, FitBuffers, CHUNK};
use crate::cloud::{Cloud, Point};
use crate::linear::Linear;
use crate::mls::{depends_on_axis, odd_terms};
use crate::physics::{
    normal_flux, viscous_normal_flux, IdealGas, Primitive, RiemannSolver, State, ThermalState,
};

/// What the face and gather loops of one residual evaluation read: the
/// inputs, and the MLS fits of the reconstructed and the viscous variables.
/// Its methods are the loop bodies, `#[inline(always)]` so that
/// [`simd::dispatch`](crate::simd::dispatch) compiles them whole into its
/// vector copy.
pub(super) struct Kernel<'a, const D: usize, const M: usize, const MOVING: bool> {
    options: &'a SchemeOptions,
    geometry: &'a Geometry<D>,
    cloud: &'a Cloud<D>,
    states: &'a [State<D>],
    transport: &'a [Point<D>],
    /// The basis's xi-gradient at xi = 0, a fit's gradient at its particle.
    gradient_at_particle: [[f64; M]; D],
    /// 1 for the basis terms of degree 2, 0 for the others.
    quadratic: [f64; M],
    /// Fit coefficients of U or of (rho, u, p), whichever is reconstructed.
    conservative: &'a [[State<D>; M]],
    primitive: &'a [[Primitive<D>; M]],
    /// The primitive variables of every particle (empty unless reconstructed).
    primitive_values: &'a [Primitive<D>],
    /// Velocity and temperature of every particle and their fits (eq. 17),
    /// empty without viscosity.
    thermal: &'a [ThermalState<D>],
    thermal_fits: &'a [[ThermalState<D>; M]],
}

/// A face's midpoint in the scaled coordinates of both sides (eq. 16): the
/// separation `s = x_j - x_i`, the smoothing lengths, and the basis values
/// there, p for i's fit and q for j's.
struct Midpoint<'f, const D: usize, const M: usize> {
    s: &'f Point<D>,
    hi: f64,
    hj: f64,
    p: [f64; M],
    q: [f64; M],
}

/// The xi-gradients of the basis at a face's midpoint, i's side and j's.
type MidpointGradients<const D: usize, const M: usize> = ([[f64; M]; D], [[f64; M]; D]);

/// One side of a face for the viscous flux: the velocity-temperature fit's
/// value and x-gradient at the midpoint.
type ThermalSide<const D: usize> = (ThermalState<D>, [ThermalState<D>; D]);

/// What a face's fluxes take from the fits at its midpoint (eqs. 16-17):
/// both sides' states and, with viscosity, their velocity-temperature values
/// and gradients, i's side first.
#[derive(Clone, Copy)]
pub(super) struct FaceStates<const D: usize> {
    states: [State<D>; 2],
    thermal: Option<[ThermalSide<D>; 2]>,
}

impl<const D: usize> Default for FaceStates<D> {
    fn default() -> Self {
        Self {
            states: [State::zero(); 2],
            thermal: None,
        }
    }
}

impl<'a, const D: usize, const M: usize, const MOVING: bool> Kernel<'a, D, M, MOVING> {
    pub(super) fn new(
        options: &'a SchemeOptions,
        geometry: &'a Geometry<D>,
        cloud: &'a Cloud<D>,
        states: &'a [State<D>],
        transport: &'a [Point<D>],
        buffers: &'a mut FitBuffers<D>,
    ) -> Self {
        let gas = options.gas;
        let basis = geometry.operators.basis();
        debug_assert!(basis.len() == M);
        let gradient_at_particle = basis.gradient_fixed(&[0.0; D]);
        let quadratic = std::array::from_fn(|t| {
            let degree: u8 = basis.exponents()[t].iter().sum();
            if degree == 2 {
                1.0
            } else {
                0.0
            }
        });
        let FitBuffers {
            conservative,
            primitive,
            primitive_values,
            thermal,
            thermal_fits,
        } = buffers;
        let n = states.len();
        let (conservative, primitive, primitive_values) = match options.reconstruction {
            Reconstruction::Conservative => {
                (fits(geometry, states, conservative), &[][..], &[][..])
            }
            Reconstruction::Primitive => {
                fill(primitive_values, n, CHUNK, |first, out| {
                    for (w, u) in out.iter_mut().zip(&states[first..]) {
                        w.write(gas.primitive(u));
                    }
                });
                let values = &primitive_values[..];
                (&[][..], fits(geometry, values, primitive), values)
            }
        };
        let (thermal, thermal_fits) = match options.viscosity {
            Some(_) => {
                fill(thermal, n, CHUNK, |first, out| {
                    for (w, u) in out.iter_mut().zip(&states[first..]) {
                        let prim = gas.primitive(u);
                        w.write(ThermalState {
                            u: prim.u,
                            t: gas.temperature(&prim),
                        });
                    }
                });
                (&thermal[..], fits(geometry, thermal, thermal_fits))
            }
            None => (&[][..], &[][..]),
        };
        Self {
            options,
            geometry,
            cloud,
            states,
            transport,
            gradient_at_particle,
            quadratic,
            conservative,
            primitive,
            primitive_values,
            thermal,
            thermal_fits,
        }
    }

    /// The two sides' states at the midpoint (eq. 16): particle i's fit where
    /// the basis takes the values p, j's where it takes q, with the odd-even
    /// damping of [`SchemeOptions::jump_damping`].
    #[inline(always)]
    fn reconstruct(&self, i: usize, j: usize, mid: &Midpoint<D, M>) -> [State<D>; 2] {
        match self.options.reconstruction {
            Reconstruction::Conservative => self.damped(self.conservative, self.states, i, j, mid),
            Reconstruction::Primitive => {
                let [l, r] = self.damped(self.primitive, self.primitive_values, i, j, mid);
                [
                    self.options.gas.conservative(&l),
                    self.options.gas.conservative(&r),
                ]
            }
        }
    }

    /// The fits of i and j at the midpoint, each moved by `-+ alpha r / 2`
    /// (see [`SchemeOptions::jump_damping`]).
    #[inline(always)]
    fn damped<T: Linear>(
        &self,
        fits: &[[T; M]],
        values: &[T],
        i: usize,
        j: usize,
        mid: &Midpoint<D, M>,
    ) -> [T; 2] {
        let mut left = combine(&mid.p, &fits[i]);
        let mut right = combine(&mid.q, &fits[j]);
        let alpha = self.options.jump_damping;
        if alpha > 0.0 {
            let (dp_along, dq_along) = self.along_separation(mid);
            let mut r = T::zero();
            r.axpy(1.0, &values[j]);
            r.axpy(-1.0, &values[i]);
            for t in 0..M {
                r.fused_axpy(-0.5 * dp_along[t], &fits[i][t]);
                r.fused_axpy(-0.5 * dq_along[t], &fits[j][t]);
            }
            left.axpy(-0.5 * alpha, &r);
            right.axpy(0.5 * alpha, &r);
        }
        [left, right]
    }

    /// The value and gradient of particle k's velocity-temperature fit where
    /// the basis takes the values p and its xi-gradient dp, for smoothing length h.
    #[inline(always)]
    fn thermal_from(&self, k: usize, p: &[f64; M], dp: &[[f64; M]; D], h: f64) -> ThermalSide<D> {
        let a = &self.thermal_fits[k];
        let value = combine(p, a);
        // A loop, not `array::from_fn`, whose closure the compiler leaves out
        // of line (and so out of the vector path) at this size.
        let inv_h = 1.0 / h;
        let mut grad = [ThermalState::zero(); D];
        for (d, g) in grad.iter_mut().enumerate() {
            *g = combine_axis::<_, D, M>(d, &dp[d], a);
            g.u.iter_mut().for_each(|v| *v *= inv_h);
            g.t *= inv_h;
        }
        (value, grad)
    }

    /// `w_ij . n` with `w_ij = (w_i + w_j)/2`, zero for fixed particles.
    #[inline(always)]
    fn face_speed(&self, i: usize, j: usize, n: &Point<D>) -> f64 {
        if MOVING {
            (0..D)
                .map(|d| 0.5 * (self.transport[i][d] + self.transport[j][d]) * n[d])
                .sum()
        } else {
            0.0
        }
    }

    /// [`FaceGradient::Corrected`]: adds `(delta - mean . e) e` to both
    /// sides' gradients, with `e = s / |s|`, `delta = (phi_j - phi_i) / |s|`
    /// from the particle values and `mean` the two sides' mean gradient, so
    /// that the mean's component along e becomes delta.
    #[inline(always)]
    fn correct_along_separation(
        &self,
        i: usize,
        j: usize,
        s: &Point<D>,
        grad_i: &mut [ThermalState<D>; D],
        grad_j: &mut [ThermalState<D>; D],
    ) {
        let length = s.iter().map(|c| c * c).sum::<f64>().sqrt();
        let e: Point<D> = std::array::from_fn(|d| s[d] / length);
        let mut correction = ThermalState::zero();
        correction.axpy(1.0 / length, &self.thermal[j]);
        correction.axpy(-1.0 / length, &self.thermal[i]);
        for d in 0..D {
            correction.axpy(-0.5 * e[d], &grad_i[d]);
            correction.axpy(-0.5 * e[d], &grad_j[d]);
        }
        for d in 0..D {
            grad_i[d].axpy(e[d], &correction);
            grad_j[d].axpy(e[d], &correction);
        }
    }

    /// `F_E,ij . n = (F_E(U⁻, grad⁻) + F_E(U⁺, grad⁺)) . n / 2` (eq. 17).
    #[inline(always)]
    fn viscous_flux(&self, sides: &Option<[ThermalSide<D>; 2]>, n: &Point<D>) -> Option<State<D>> {
        // No closure (`Option::map`): it would be compiled out of line.
        let ([side_i, side_j], Some(visc)) = (sides.as_ref()?, &self.options.viscosity) else {
            return None;
        };
        let gas = &self.options.gas;
        let mut f = viscous_normal_flux(visc, gas, &side_i.0, &side_i.1, n);
        f.axpy(
            1.0,
            &viscous_normal_flux(visc, gas, &side_j.0, &side_j.1, n),
        );
        Some(f.scaled(0.5))
    }

    /// The basis at the midpoint of separation s in i's scaled coordinates;
    /// j's are the mirror image when `h_j = h_i` (eq. 16).
    #[inline(always)]
    fn midpoint<'f>(&self, s: &'f Point<D>, hi: f64, hj: f64) -> Midpoint<'f, D, M> {
        let basis = self.geometry.operators.basis();
        let xi: Point<D> = std::array::from_fn(|d| 0.5 * s[d] / hi);
        let p: [f64; M] = basis.eval_fixed(&xi);
        let q: [f64; M] = if hj == hi {
            let odd = const { odd_terms(D) };
            std::array::from_fn(|t| if odd[t] { -p[t] } else { p[t] })
        } else {
            let xj: Point<D> = std::array::from_fn(|d| -0.5 * s[d] / hj);
            basis.eval_fixed(&xj)
        };
        Midpoint { s, hi, hj, p, q }
    }

    /// The xi-gradients of the basis at the midpoint, for the viscous face
    /// gradients and the damping's jump.
    #[inline(always)]
    fn gradients(&self, mid: &Midpoint<D, M>) -> MidpointGradients<D, M> {
        let (s, hi, hj) = (mid.s, mid.hi, mid.hj);
        let basis = self.geometry.operators.basis();
        let xi: Point<D> = std::array::from_fn(|d| 0.5 * s[d] / hi);
        let dp = basis.gradient_fixed(&xi);
        let dq = if hj == hi {
            // The gradient of an even term is odd and that of an odd one even.
            let odd = const { odd_terms(D) };
            std::array::from_fn(|d| {
                std::array::from_fn(|t| if odd[t] { dp[d][t] } else { -dp[d][t] })
            })
        } else {
            let xj: Point<D> = std::array::from_fn(|d| -0.5 * s[d] / hj);
            basis.gradient_fixed(&xj)
        };
        (dp, dq)
    }

    /// The derivatives of both sides' basis along `x_j - x_i` that the
    /// damping's jump residual takes (see [`JumpResidual`]).
    #[inline(always)]
    fn along_separation(&self, mid: &Midpoint<D, M>) -> ([f64; M], [f64; M]) {
        let (s, hi, hj) = (mid.s, mid.hi, mid.hj);
        let residual = self.options.jump_residual;
        let (dp, dq) = match residual {
            JumpResidual::Midpoint => self.gradients(mid),
            _ => (self.gradient_at_particle, self.gradient_at_particle),
        };
        let mut dp_along = [0.0; M];
        let mut dq_along = [0.0; M];
        for d in 0..D {
            for t in 0..M {
                dp_along[t] += dp[d][t] * s[d] / hi;
                dq_along[t] += dq[d][t] * s[d] / hj;
            }
        }
        if residual == JumpResidual::Hermite {
            // A quadratic term at s / h is 4 times its value at the
            // midpoint, s / 2h: (H_j - H_i)[s, s] / 12 in the units of
            // the gradient terms, which enter r with the factor -1/2.
            for t in 0..M {
                dp_along[t] += 4.0 / 3.0 * self.quadratic[t] * mid.p[t];
                dq_along[t] -= 4.0 / 3.0 * self.quadratic[t] * mid.q[t];
            }
        }
        (dp_along, dq_along)
    }

    /// Sets `sides` to the fits of both sides at the face's midpoint, what
    /// [`face_flux`](Self::face_flux) takes (the velocity-temperature sides
    /// only with viscosity, else `None`). Written field by field: a whole
    /// `FaceStates` built in registers and stored cost a shuffle per value.
    #[inline(always)]
    pub(super) fn face_states(&self, face: &Face<D>, sides: &mut FaceStates<D>) {
        let (i, j) = (face.i as usize, face.j as usize);
        let mid = self.midpoint(&face.separation, self.cloud.h[i], self.cloud.h[j]);
        sides.states = self.reconstruct(i, j, &mid);
        if self.options.viscosity.is_some() {
            let (dp, dq) = self.gradients(&mid);
            let mut side_i = self.thermal_from(i, &mid.p, &dp, mid.hi);
            let mut side_j = self.thermal_from(j, &mid.q, &dq, mid.hj);
            if self.options.face_gradient == FaceGradient::Corrected {
                self.correct_along_separation(i, j, mid.s, &mut side_i.1, &mut side_j.1);
            }
            sides.thermal = Some([side_i, side_j]);
        }
    }

    /// The face's flux for each side, `-(G_ij - F_E,ij) . n |A|` (eq. 10),
    /// from its [`face_states`](Self::face_states). An antisymmetric face
    /// leaves the second unused: j gathers minus the first (slot side
    /// [`REVERSED`](super::pairs::REVERSED)).
    #[inline(always)]
    pub(super) fn face_flux(&self, face: &Face<D>, sides: &FaceStates<D>) -> [State<D>; 2] {
        let (i, j) = (face.i as usize, face.j as usize);
        let [left, right] = &sides.states;
        let viscous_sides = &sides.thermal;
        let (riemann, gas) = (self.options.riemann, &self.options.gas);
        let mut out = [State::zero(); 2];
        if face.magnitude_i > 0.0 {
            let n = &face.normal_i;
            let fe = self.viscous_flux(viscous_sides, n);
            let w_n = self.face_speed(i, j, n);
            out[0] = side_flux(riemann, gas, left, right, n, w_n, fe, face.magnitude_i);
        }
        if !face.antisymmetric() {
            let far = face.far_side(&self.geometry.far_sides);
            if far.magnitude > 0.0 {
                let n = &far.normal;
                let fe = self.viscous_flux(viscous_sides, n);
                let w_n = self.face_speed(i, j, n);
                out[1] = side_flux(riemann, gas, right, left, n, w_n, fe, far.magnitude);
            }
        }
        out
    }

    /// Particle i's rates `d(V_i U_i)/dt` and `dV_i/dt`: its faces' fluxes in
    /// a fixed order, plus `F_H(U_i, w_i) . sum_j A_ij` and, with viscosity,
    /// `-F_E,i . sum_j A_ij` from i's own values and its fit's gradient at x_i.
    #[inline(always)]
    pub(super) fn gather<const S: usize>(
        &self,
        i: usize,
        face_flux: &[[State<D>; S]],
    ) -> (State<D>, f64) {
        let geometry = self.geometry;
        let gas = &self.options.gas;
        let wi = self.transport[i];
        let mut acc = State::zero();
        let mut dv = 0.0;
        for k in geometry.pair_offsets[i]..geometry.pair_offsets[i + 1] {
            let packed = geometry.pair_slot[k];
            let (f, side) = ((packed >> SIDE_BITS) as usize, packed & SIDE_MASK);
            debug_assert!(
                side != 1 || S == 2,
                "a side-1 slot on an antisymmetric geometry"
            );
            // One multiply-add with the sign, not a branch per side: adding
            // -1 times the flux is subtracting it, bit for bit.
            let (column, sign) = match side {
                0 => (0, 1.0),
                1 => (S - 1, 1.0),
                _ => (0, -1.0),
            };
            acc.axpy(sign, &face_flux[f][column]);
            if MOVING {
                // The partner, n_ij and |A_ij| of the slot, from its face.
                let face = &geometry.faces[f];
                let (j, n, magnitude) = if side == 0 {
                    (face.j, face.normal_i, face.magnitude_i)
                } else {
                    let far = face.far_side(&geometry.far_sides);
                    (face.i, far.normal, far.magnitude)
                };
                let wj = &self.transport[j as usize];
                let dw_n: f64 = (0..D).map(|d| (0.5 * (wi[d] + wj[d]) - wi[d]) * n[d]).sum();
                dv += magnitude * dw_n;
            }
        }
        let sum = geometry.area_sum[i];
        let w_sum: f64 = if MOVING {
            (0..D).map(|d| wi[d] * sum[d]).sum()
        } else {
            0.0
        };
        let own = normal_flux(
            &self.states[i],
            &gas.primitive(&self.states[i]),
            &sum,
            w_sum,
        );
        acc.axpy(1.0, &own);
        if let Some(visc) = &self.options.viscosity {
            let a = &self.thermal_fits[i];
            let inv_h = 1.0 / self.cloud.h[i];
            let grad: [ThermalState<D>; D] = std::array::from_fn(|d| {
                let mut g = a[1 + d];
                g.u.iter_mut().for_each(|v| *v *= inv_h);
                g.t *= inv_h;
                g
            });
            acc.axpy(
                -1.0,
                &viscous_normal_flux(visc, gas, &self.thermal[i], &grad, &sum),
            );
        }
        (acc, dv)
    }
}

/// One side's share of a face in eq. (10): `-(G - F_E) . n |A|`, from the
/// Riemann flux `G(U⁻, U⁺; n, w . n)` and the viscous flux `F_E . n` if any.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn side_flux<const D: usize>(
    riemann: RiemannSolver,
    gas: &IdealGas,
    left: &State<D>,
    right: &State<D>,
    n: &Point<D>,
    w_n: f64,
    viscous: Option<State<D>>,
    magnitude: f64,
) -> State<D> {
    let mut f = riemann.flux(gas, left, right, n, w_n).scaled(-1.0);
    if let Some(fe) = viscous {
        f.axpy(1.0, &fe);
    }
    f.scaled(magnitude)
}

/// `sum_t dp_t a_t` for `dp = ∂p/∂xi_d`, over the terms that depend on
/// xi_d only ([`depends_on_axis`]): the same value as [`combine`] with the
/// structural zeros left out.
#[inline(always)]
fn combine_axis<T: Linear, const D: usize, const M: usize>(
    d: usize,
    dp: &[f64; M],
    coeffs: &[T; M],
) -> T {
    let depends = const { depends_on_axis(D) };
    let mut v = T::zero();
    for t in 0..M {
        if depends[d][t] {
            v.fused_axpy(dp[t], &coeffs[t]);
        }
    }
    v
}

#[inline(always)]
fn combine<T: Linear, const M: usize>(p: &[f64; M], coeffs: &[T; M]) -> T {
    let mut v = T::zero();
    for t in 0..M {
        v.fused_axpy(p[t], &coeffs[t]);
    }
    v
}
