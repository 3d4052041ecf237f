//! Numerical fluxes `G(U⁻, U⁺; n, w . n)` at an integration point.

use super::eos::{IdealGas, Primitive, State};
use super::flux::normal_flux;

/// The Riemann solver of the convective flux `G_ij`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RiemannSolver {
    /// Rusanov (eqs. 14-15), as in the paper:
    /// `G = (F_n(U⁻) + F_n(U⁺))/2 - S* (U⁺ - U⁻)/2`,
    /// `S* = max over both states of |(u - w) . n| + c`.
    #[default]
    Rusanov,
    /// Rusanov on states whose velocity jump is scaled by
    /// `z = min(1, max(M⁻, M⁺))` (Thornber et al., JCP 227, 2008; DESIGN.md
    /// 2.2a, beyond the paper): `u± = (u⁻ + u⁺)/2 ± z (u⁺ - u⁻)/2`, density
    /// and pressure untouched.
    RusanovLowMach,
}

impl RiemannSolver {
    /// Every solver, the paper's first.
    pub const ALL: [Self; 2] = [Self::Rusanov, Self::RusanovLowMach];

    /// Parses a [`RiemannSolver::name`], or `low-mach` for the low-Mach one.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "low-mach" => Some(Self::RusanovLowMach),
            _ => Self::ALL.into_iter().find(|r| r.name() == name),
        }
    }

    /// The name [`RiemannSolver::from_name`] accepts.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Rusanov => "rusanov",
            Self::RusanovLowMach => "rusanov-low-mach",
        }
    }

    /// Every [`RiemannSolver::name`], for parameter lists.
    pub const NAMES: [&'static str; 2] = [Self::ALL[0].name(), Self::ALL[1].name()];

    /// How a reading and the reports name it (eqs. 14-15).
    pub const fn label(self) -> &'static str {
        match self {
            Self::Rusanov => "Rusanov",
            Self::RusanovLowMach => "low-Mach Rusanov",
        }
    }

    /// The numerical flux through a face of unit normal `n` moving with normal
    /// velocity `w_n`, from the left (`U⁻`, i's side) and right (`U⁺`) states.
    #[inline(always)]
    pub fn flux<const D: usize>(
        self,
        gas: &IdealGas,
        left: &State<D>,
        right: &State<D>,
        n: &[f64; D],
        w_n: f64,
    ) -> State<D> {
        let (mut pl, cl) = gas.primitive_and_sound_speed(left);
        let (mut pr, cr) = gas.primitive_and_sound_speed(right);
        let (mut ul, mut ur) = (*left, *right);
        if self == Self::RusanovLowMach {
            let ml = pl.u.iter().map(|v| v * v).sum::<f64>().sqrt() / cl;
            let mr = pr.u.iter().map(|v| v * v).sum::<f64>().sqrt() / cr;
            let z = ml.max(mr).min(1.0);
            if z < 1.0 {
                let (vl, vr) = (pl.u, pr.u);
                for d in 0..D {
                    let mean = 0.5 * (vl[d] + vr[d]);
                    let half_jump = 0.5 * z * (vr[d] - vl[d]);
                    pl.u[d] = mean - half_jump;
                    pr.u[d] = mean + half_jump;
                }
                ul = gas.conservative(&pl);
                ur = gas.conservative(&pr);
            }
        }
        rusanov(&ul, &pl, cl, &ur, &pr, cr, n, w_n)
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rusanov<const D: usize>(
    ul: &State<D>,
    pl: &Primitive<D>,
    cl: f64,
    ur: &State<D>,
    pr: &Primitive<D>,
    cr: f64,
    n: &[f64; D],
    w_n: f64,
) -> State<D> {
    let fl = normal_flux(ul, pl, n, w_n);
    let fr = normal_flux(ur, pr, n, w_n);
    let unl: f64 = (0..D).map(|d| pl.u[d] * n[d]).sum();
    let unr: f64 = (0..D).map(|d| pr.u[d] * n[d]).sum();
    // The low-Mach correction leaves density and pressure, hence c, untouched.
    let s = ((unl - w_n).abs() + cl).max((unr - w_n).abs() + cr);
    State {
        rho: 0.5 * (fl.rho + fr.rho) - 0.5 * s * (ur.rho - ul.rho),
        mom: std::array::from_fn(|d| {
            0.5 * (fl.mom[d] + fr.mom[d]) - 0.5 * s * (ur.mom[d] - ul.mom[d])
        }),
        energy: 0.5 * (fl.energy + fr.energy) - 0.5 * s * (ur.energy - ul.energy),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consistent_and_symmetric() {
        let gas = IdealGas::default();
        let a = gas.conservative(&Primitive {
            rho: 1.1,
            u: [0.3, -0.2],
            p: 0.9,
        });
        let b = gas.conservative(&Primitive {
            rho: 0.8,
            u: [-0.1, 0.4],
            p: 1.2,
        });
        let n = [0.6, 0.8];
        for solver in [RiemannSolver::Rusanov, RiemannSolver::RusanovLowMach] {
            // Consistency: G(U, U) = F_n(U).
            let g = solver.flux(&gas, &a, &a, &n, 0.1);
            let f = normal_flux(&a, &gas.primitive(&a), &n, 0.1);
            assert!((g.rho - f.rho).abs() < 1e-15 && (g.energy - f.energy).abs() < 1e-14);
            // Conservation: G(a, b; n) = -G(b, a; -n).
            let g1 = solver.flux(&gas, &a, &b, &n, 0.1);
            let g2 = solver.flux(&gas, &b, &a, &[-0.6, -0.8], -0.1);
            assert!((g1.rho + g2.rho).abs() < 1e-14);
            assert!((g1.mom[0] + g2.mom[0]).abs() < 1e-14);
            assert!((g1.energy + g2.energy).abs() < 1e-14);
        }
    }

    #[test]
    fn low_mach_correction_reduces_velocity_dissipation() {
        let gas = IdealGas::default();
        let a = gas.conservative(&Primitive {
            rho: 1.0,
            u: [0.1, 0.0],
            p: 1.0,
        });
        let b = gas.conservative(&Primitive {
            rho: 1.0,
            u: [0.0, 0.1],
            p: 1.0,
        });
        let n = [1.0, 0.0];
        let central = normal_flux(&a, &gas.primitive(&a), &n, 0.0).mom[1] * 0.5
            + normal_flux(&b, &gas.primitive(&b), &n, 0.0).mom[1] * 0.5;
        let full = RiemannSolver::Rusanov.flux(&gas, &a, &b, &n, 0.0).mom[1];
        let low = RiemannSolver::RusanovLowMach
            .flux(&gas, &a, &b, &n, 0.0)
            .mom[1];
        assert!((low - central).abs() < 0.2 * (full - central).abs());
    }
}
