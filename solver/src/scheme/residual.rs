//! The residual of eq. (10), `d(V_i U_i)/dt` and `dV_i/dt` of every
//! particle, in two parallel phases over the [`Geometry`]: one Riemann
//! problem per face, then each particle gathers its faces in a fixed order
//! (the loop bodies are in [`kernel`](super::kernel)); the MLS fits they read
//! are computed first, into buffers kept in [`Rates`] between calls. Each
//! phase runs through [`simd::dispatch`]. Also [`check_state`], the physical
//! range of a state.

use super::geometry::Geometry;
use super::kernel::{FaceStates, Kernel};
use super::options::SchemeOptions;
use super::pairs::Face;
use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::mls::MAX_TERMS;
use crate::physics::{IdealGas, Primitive, State, ThermalState};
use crate::simd;
use rayon::prelude::*;
use std::mem::MaybeUninit;

/// Time derivatives of the evolved quantities of every particle, and the
/// work buffers of the [`residual`] that computed them: a `Rates` kept from
/// one evaluation to the next is refilled without allocating.
#[derive(Clone, Debug, Default)]
pub struct Rates<const D: usize> {
    /// `d(V_i U_i)/dt`.
    pub conserved: Vec<State<D>>,
    /// `dV_i/dt`.
    pub volume: Vec<f64>,
    workspace: Workspace<D>,
}

impl<const D: usize> Rates<D> {
    /// Zero rates for n particles (any `Rates` will do for [`residual`],
    /// which sizes them to its cloud).
    pub fn zeros(n: usize) -> Self {
        Self {
            conserved: vec![State::zero(); n],
            volume: vec![0.0; n],
            workspace: Workspace::default(),
        }
    }

    /// Heap bytes held: the rates, and the fits and face fluxes kept for the
    /// next evaluation.
    pub fn heap_bytes(&self) -> usize {
        use super::geometry::vec_bytes;
        vec_bytes(&self.conserved) + vec_bytes(&self.volume) + self.workspace.heap_bytes()
    }
}

/// The buffers of one residual evaluation, kept between calls: at 32³ the
/// face fluxes alone take 136 MB, and allocating them anew every call cost a
/// page fault per 4 KB, the kernel's zeroing of every page, and the unmapping
/// of all of it, on every stage of every step.
#[derive(Default)]
struct Workspace<const D: usize> {
    fits: FitBuffers<D>,
    /// Each face's flux on its two sides.
    face_flux: Vec<[State<D>; 2]>,
    /// Each face's flux on its i side, when every face is antisymmetric
    /// (the j side takes minus it): half the bytes of `face_flux`.
    face_flux_antisymmetric: Vec<[State<D>; 1]>,
}

impl<const D: usize> Workspace<D> {
    /// Heap bytes held.
    fn heap_bytes(&self) -> usize {
        use super::geometry::vec_bytes;
        let f = &self.fits;
        vec_bytes(&self.face_flux)
            + vec_bytes(&self.face_flux_antisymmetric)
            + vec_bytes(&f.conservative)
            + vec_bytes(&f.primitive)
            + vec_bytes(&f.primitive_values)
            + vec_bytes(&f.thermal)
            + vec_bytes(&f.thermal_fits)
    }
}

/// The MLS fits of one evaluation, M coefficients per particle.
#[derive(Default)]
pub(super) struct FitBuffers<const D: usize> {
    /// Fits of U, or of (rho, u, p) and those values, whichever is reconstructed.
    pub(super) conservative: Vec<State<D>>,
    pub(super) primitive: Vec<Primitive<D>>,
    pub(super) primitive_values: Vec<Primitive<D>>,
    /// Velocity and temperature of every particle and their fits (eq. 17).
    pub(super) thermal: Vec<ThermalState<D>>,
    pub(super) thermal_fits: Vec<ThermalState<D>>,
}

/// A clone starts empty: the buffers hold nothing from one call to the next.
impl<const D: usize> Clone for Workspace<D> {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl<const D: usize> std::fmt::Debug for Workspace<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Workspace {{ {} face fluxes }}",
            self.face_flux.len().max(self.face_flux_antisymmetric.len())
        )
    }
}

/// Evaluates eq. (10) without source terms:
/// `d(V_i U_i)/dt = - sum_j [G_ij - F_H(U_i, w_i)] . A_ij`, less the viscous
/// flux `sum_j [F_E,ij - F_E,i] . A_ij` (eq. 17) when `options.viscosity` is set, and
/// `dV_i/dt = sum_j (w_ij - w_i) . A_ij`, with `w_ij = (w_i + w_j)/2`.
/// Pair form: each face's Riemann flux is computed once, then every particle
/// gathers its faces in a fixed order, so the result does not depend on the
/// number of threads.
pub fn residual<const D: usize>(
    options: &SchemeOptions,
    geometry: &Geometry<D>,
    cloud: &Cloud<D>,
    states: &[State<D>],
    transport: &[Point<D>],
    rates: &mut Rates<D>,
) {
    rates.conserved.resize(cloud.len(), State::zero());
    rates.volume.resize(cloud.len(), 0.0);
    // Fixed-size fits for every basis size, so the hot loop has no dynamic bounds.
    match geometry.operators.terms() {
        2 => residual_sized::<D, 2>(options, geometry, cloud, states, transport, rates),
        3 => residual_sized::<D, 3>(options, geometry, cloud, states, transport, rates),
        4 => residual_sized::<D, 4>(options, geometry, cloud, states, transport, rates),
        6 => residual_sized::<D, 6>(options, geometry, cloud, states, transport, rates),
        10 => residual_sized::<D, 10>(options, geometry, cloud, states, transport, rates),
        _ => residual_sized::<D, MAX_TERMS>(options, geometry, cloud, states, transport, rates),
    }
}

/// [`residual`] for a basis of M terms: a separate loop for fixed particles
/// (w = 0, Eulerian), which skips every transport term, exactly zero there.
fn residual_sized<const D: usize, const M: usize>(
    options: &SchemeOptions,
    geometry: &Geometry<D>,
    cloud: &Cloud<D>,
    states: &[State<D>],
    transport: &[Point<D>],
    rates: &mut Rates<D>,
) {
    if transport.iter().flatten().any(|&w| w != 0.0) {
        residual_fixed::<D, M, true>(options, geometry, cloud, states, transport, rates)
    } else {
        residual_fixed::<D, M, false>(options, geometry, cloud, states, transport, rates)
    }
}

/// Particles or faces per parallel task: enough that the dispatch to the
/// vector path ([`simd::dispatch`]) costs nothing, few enough to balance.
pub(super) const CHUNK: usize = 256;

/// Fills `buffer` with the MLS fit coefficients of every particle for
/// `values`, M per particle, and returns them as one array per particle.
pub(super) fn fits<'b, const D: usize, const M: usize, T: Linear>(
    geometry: &Geometry<D>,
    values: &[T],
    buffer: &'b mut Vec<T>,
) -> &'b [[T; M]] {
    fill(buffer, values.len() * M, CHUNK * M, |first, out| {
        simd::dispatch(FitChunk {
            geometry,
            values,
            first: first / M,
            out: out.as_chunks_mut::<M>().0,
        })
    });
    buffer.as_chunks::<M>().0
}

/// Sets `buffer` to `len` values written chunk by chunk in parallel by
/// `fill(first, chunk)`, which must write every element of its chunk. The
/// buffer's memory is reused, and neither zeroing nor the first touch of a
/// new buffer is left to one thread.
pub(super) fn fill<T: Copy + Send>(
    buffer: &mut Vec<T>,
    len: usize,
    chunk: usize,
    fill: impl Fn(usize, &mut [MaybeUninit<T>]) + Sync,
) {
    buffer.clear();
    buffer.reserve(len);
    buffer.spare_capacity_mut()[..len]
        .par_chunks_mut(chunk)
        .enumerate()
        .for_each(|(c, part)| fill(c * chunk, part));
    // SAFETY: the capacity is at least `len`, and `fill` has written each of
    // the first `len` elements (every `Work` below writes its whole chunk).
    unsafe { buffer.set_len(len) };
}

/// The fits of particles `first..first + out.len()`.
struct FitChunk<'a, const D: usize, const M: usize, T> {
    geometry: &'a Geometry<D>,
    values: &'a [T],
    first: usize,
    out: &'a mut [[MaybeUninit<T>; M]],
}

impl<const D: usize, const M: usize, T: Linear> simd::Work for FitChunk<'_, D, M, T> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let (operators, neighbours) = (&self.geometry.operators, &self.geometry.neighbours);
        for (k, slots) in self.out.iter_mut().enumerate() {
            let a: [T; M] = operators.coefficients_fixed(neighbours, self.first + k, self.values);
            for (slot, v) in slots.iter_mut().zip(a) {
                slot.write(v);
            }
        }
    }
}

fn residual_fixed<const D: usize, const M: usize, const MOVING: bool>(
    options: &SchemeOptions,
    geometry: &Geometry<D>,
    cloud: &Cloud<D>,
    states: &[State<D>],
    transport: &[Point<D>],
    rates: &mut Rates<D>,
) {
    let Rates {
        conserved,
        volume,
        workspace,
    } = rates;
    let kernel = Kernel::<D, M, MOVING>::new(
        options,
        geometry,
        cloud,
        states,
        transport,
        &mut workspace.fits,
    );
    // Phase 1: one Riemann problem per face, its flux for each side; then
    // phase 2: each particle gathers its faces in a fixed order.
    if geometry.antisymmetric {
        workspace.face_flux = Vec::new();
        phases(
            &kernel,
            geometry,
            &mut workspace.face_flux_antisymmetric,
            conserved,
            volume,
        );
    } else {
        workspace.face_flux_antisymmetric = Vec::new();
        phases(
            &kernel,
            geometry,
            &mut workspace.face_flux,
            conserved,
            volume,
        );
    }
}

/// The two phases of [`residual_fixed`], keeping the first `S` fluxes of
/// each face.
fn phases<const D: usize, const M: usize, const MOVING: bool, const S: usize>(
    kernel: &Kernel<'_, D, M, MOVING>,
    geometry: &Geometry<D>,
    face_flux: &mut Vec<[State<D>; S]>,
    conserved: &mut [State<D>],
    volume: &mut [f64],
) {
    let faces = &geometry.faces;
    fill(face_flux, faces.len(), CHUNK, |first, out| {
        simd::dispatch(FaceChunk {
            kernel,
            faces: &faces[first..first + out.len()],
            out,
        })
    });
    let face_flux = &face_flux[..];
    conserved
        .par_chunks_mut(CHUNK)
        .zip(volume.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(c, (conserved, volume))| {
            simd::dispatch(GatherChunk {
                kernel,
                face_flux,
                first: c * CHUNK,
                conserved,
                volume,
            })
        });
}

/// Faces per batch of [`FaceChunk`]: their fits at the midpoints stay in
/// the first-level cache (11 KB in 3D with viscosity).
const FACE_BATCH: usize = 32;

/// The fluxes of a run of faces.
struct FaceChunk<'a, const D: usize, const M: usize, const MOVING: bool, const S: usize> {
    kernel: &'a Kernel<'a, D, M, MOVING>,
    faces: &'a [Face<D>],
    out: &'a mut [MaybeUninit<[State<D>; S]>],
}

impl<const D: usize, const M: usize, const MOVING: bool, const S: usize> simd::Work
    for FaceChunk<'_, D, M, MOVING, S>
{
    type Output = ();
    #[inline(always)]
    fn run(self) {
        // The fits at the midpoints of a batch of faces, then its fluxes: the
        // compiler packs the fits' sums into vector registers when they go to
        // memory, not when they feed the Riemann problem directly.
        let mut batch = [FaceStates::default(); FACE_BATCH];
        let runs = self
            .out
            .chunks_mut(FACE_BATCH)
            .zip(self.faces.chunks(FACE_BATCH));
        for (out, faces) in runs {
            for (sides, face) in batch.iter_mut().zip(faces) {
                self.kernel.face_states(face, sides);
            }
            for ((o, face), sides) in out.iter_mut().zip(faces).zip(&batch) {
                let flux = self.kernel.face_flux(face, sides);
                o.write(std::array::from_fn(|s| flux[s]));
            }
        }
    }
}

/// The rates of particles `first..first + conserved.len()`.
struct GatherChunk<'a, const D: usize, const M: usize, const MOVING: bool, const S: usize> {
    kernel: &'a Kernel<'a, D, M, MOVING>,
    face_flux: &'a [[State<D>; S]],
    first: usize,
    conserved: &'a mut [State<D>],
    volume: &'a mut [f64],
}

impl<const D: usize, const M: usize, const MOVING: bool, const S: usize> simd::Work
    for GatherChunk<'_, D, M, MOVING, S>
{
    type Output = ();
    #[inline(always)]
    fn run(self) {
        for (k, (r, v)) in self
            .conserved
            .iter_mut()
            .zip(self.volume.iter_mut())
            .enumerate()
        {
            (*r, *v) = self.kernel.gather(self.first + k, self.face_flux);
        }
    }
}

/// Checks a state for the physical range; the error names the particle.
pub fn check_state<const D: usize>(
    gas: &IdealGas,
    cloud: &Cloud<D>,
    states: &[State<D>],
    step: usize,
    time: f64,
) -> Result<()> {
    for (i, u) in states.iter().enumerate() {
        check_particle(gas, i, (&cloud.x[i], cloud.volume[i]), u, (step, time))?;
    }
    Ok(())
}

/// [`check_state`] of one particle, number `particle`, at position x with
/// volume v, at `(step, time)`.
pub fn check_particle<const D: usize>(
    gas: &IdealGas,
    particle: usize,
    (x, volume): (&Point<D>, f64),
    u: &State<D>,
    (step, time): (usize, f64),
) -> Result<()> {
    let bad = |field: &'static str, value: f64| SolverError::NonPhysicalState {
        step,
        time,
        particle,
        position: x.to_vec(),
        field,
        value,
        state: u.to_vec(),
    };
    if !u.is_finite() {
        let value = u
            .to_vec()
            .into_iter()
            .find(|v| !v.is_finite())
            .unwrap_or(f64::NAN);
        return Err(bad("state", value));
    }
    if !(u.rho > 0.0) {
        return Err(bad("density", u.rho));
    }
    let p = gas.pressure(u);
    if !(p > 0.0) {
        return Err(bad("pressure", p));
    }
    if !(volume > 0.0 && volume.is_finite()) {
        return Err(bad("volume", volume));
    }
    Ok(())
}
