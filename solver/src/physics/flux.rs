//! The hyperbolic flux with transport velocity w (eq. 4), projected on a normal.

use super::eos::{Primitive, State};

/// `F_H(U, w) . n = F_Euler(U) . n - (w . n) U` for a unit or non-unit normal
/// n, given the primitive form `prim` of `u` and `w_n = w . n`.
#[inline(always)]
pub fn normal_flux<const D: usize>(
    u: &State<D>,
    prim: &Primitive<D>,
    n: &[f64; D],
    w_n: f64,
) -> State<D> {
    let un: f64 = (0..D).map(|d| prim.u[d] * n[d]).sum();
    let rel = un - w_n;
    State {
        rho: u.rho * rel,
        mom: std::array::from_fn(|d| u.mom[d] * rel + prim.p * n[d]),
        energy: u.energy * rel + prim.p * un,
    }
}
