//! The exact solution of the Riemann problem of the 1D Euler equations for
//! an ideal gas (Toro, *Riemann Solvers and Numerical Methods for Fluid
//! Dynamics*, ch. 4): a Newton iteration for the star pressure p*, then the
//! self-similar solution sampled at `s = x / t`. For shock-tube examples.

use anyhow::{bail, Result};
use sphmls::Primitive;

/// The exact solution of one Riemann problem: left and right states, gamma,
/// and the star-region pressure and velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactRiemann {
    gamma: f64,
    left: Primitive<1>,
    right: Primitive<1>,
    p_star: f64,
    u_star: f64,
}

/// `f_K(p)` of Toro (4.6)-(4.7) and its derivative, for the state `w`.
fn pressure_function(gamma: f64, w: &Primitive<1>, p: f64) -> (f64, f64) {
    let c = (gamma * w.p / w.rho).sqrt();
    if p > w.p {
        let a = 2.0 / ((gamma + 1.0) * w.rho);
        let b = (gamma - 1.0) / (gamma + 1.0) * w.p;
        let root = (a / (p + b)).sqrt();
        ((p - w.p) * root, root * (1.0 - 0.5 * (p - w.p) / (b + p)))
    } else {
        let ratio = p / w.p;
        let f = 2.0 * c / (gamma - 1.0) * (ratio.powf((gamma - 1.0) / (2.0 * gamma)) - 1.0);
        (f, ratio.powf(-(gamma + 1.0) / (2.0 * gamma)) / (w.rho * c))
    }
}

impl ExactRiemann {
    /// Solves the problem of `left` and `right` for the ratio of specific
    /// heats `gamma`. Errors: a non-physical state, or data that create a
    /// vacuum (Toro's pressure positivity condition, 4.40).
    pub fn new(gamma: f64, left: Primitive<1>, right: Primitive<1>) -> Result<Self> {
        for (side, w) in [("left", &left), ("right", &right)] {
            if !(w.rho > 0.0 && w.p > 0.0 && w.u[0].is_finite()) {
                bail!("the {side} state {w:?} needs a positive density and pressure");
            }
        }
        let sound = |w: &Primitive<1>| (gamma * w.p / w.rho).sqrt();
        let du = right.u[0] - left.u[0];
        if 2.0 * (sound(&left) + sound(&right)) / (gamma - 1.0) <= du {
            bail!("the states {left:?} and {right:?} create a vacuum");
        }
        let mut p = (0.5 * (left.p + right.p)).max(1e-12);
        for _ in 0..100 {
            let (fl, dl) = pressure_function(gamma, &left, p);
            let (fr, dr) = pressure_function(gamma, &right, p);
            let next = (p - (fl + fr + du) / (dl + dr)).max(1e-14);
            let change = 2.0 * (next - p).abs() / (next + p);
            p = next;
            if change < 1e-14 {
                let (fl, _) = pressure_function(gamma, &left, p);
                let (fr, _) = pressure_function(gamma, &right, p);
                let u_star = 0.5 * (left.u[0] + right.u[0]) + 0.5 * (fr - fl);
                return Ok(Self {
                    gamma,
                    left,
                    right,
                    p_star: p,
                    u_star,
                });
            }
        }
        bail!("the Newton iteration for p* did not converge for {left:?} and {right:?}")
    }

    /// The pressure and velocity of the star region.
    pub fn star(&self) -> (f64, f64) {
        (self.p_star, self.u_star)
    }

    /// The state at `s = x / t` (Toro 4.5), the diaphragm at x = 0.
    pub fn sample(&self, s: f64) -> Primitive<1> {
        if s <= self.u_star {
            self.side(&self.left, s, 1.0)
        } else {
            let mirrored = |w: &Primitive<1>| Primitive { u: [-w.u[0]], ..*w };
            let w = self.side(&mirrored(&self.right), -s, -1.0);
            mirrored(&w)
        }
    }

    /// The solution left of the contact for the (left) state `w`, at `s`;
    /// the right side is the mirror image (`sign` = -1 mirrors u*).
    fn side(&self, w: &Primitive<1>, s: f64, sign: f64) -> Primitive<1> {
        let g = self.gamma;
        let (p_star, u_star) = (self.p_star, sign * self.u_star);
        let c = (g * w.p / w.rho).sqrt();
        let star = |rho: f64| Primitive {
            rho,
            u: [u_star],
            p: p_star,
        };
        if p_star > w.p {
            let ratio = p_star / w.p;
            let shock = w.u[0] - c * ((g + 1.0) / (2.0 * g) * ratio + (g - 1.0) / (2.0 * g)).sqrt();
            let k = (g - 1.0) / (g + 1.0);
            return if s <= shock {
                *w
            } else {
                star(w.rho * (ratio + k) / (ratio * k + 1.0))
            };
        }
        let c_star = c * (p_star / w.p).powf((g - 1.0) / (2.0 * g));
        if s <= w.u[0] - c {
            *w
        } else if s >= u_star - c_star {
            star(w.rho * (p_star / w.p).powf(1.0 / g))
        } else {
            let cf = 2.0 / (g + 1.0) * (c + (g - 1.0) / 2.0 * (w.u[0] - s));
            let rho = w.rho * (cf / c).powf(2.0 / (g - 1.0));
            Primitive {
                rho,
                u: [2.0 / (g + 1.0) * (c + (g - 1.0) / 2.0 * w.u[0] + s)],
                p: w.p * (cf / c).powf(2.0 * g / (g - 1.0)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(rho: f64, u: f64, p: f64) -> Primitive<1> {
        Primitive { rho, u: [u], p }
    }

    #[test]
    fn star_states_match_toro_table_4_3() {
        // Toro, Table 4.3: tests 1 (Sod), 2 (123 problem) and 3.
        let cases = [
            (
                state(1.0, 0.0, 1.0),
                state(0.125, 0.0, 0.1),
                0.30313,
                0.92745,
            ),
            (state(1.0, -2.0, 0.4), state(1.0, 2.0, 0.4), 0.00189, 0.0),
            (
                state(1.0, 0.0, 1000.0),
                state(1.0, 0.0, 0.01),
                460.894,
                19.5975,
            ),
        ];
        for (left, right, p, u) in cases {
            let (p_star, u_star) = ExactRiemann::new(1.4, left, right).unwrap().star();
            assert!(
                (p_star - p).abs() < 5e-5 * p.max(1.0),
                "p* = {p_star}, Toro {p}"
            );
            assert!(
                (u_star - u).abs() < 5e-5 * u.abs().max(1.0),
                "u* = {u_star}, Toro {u}"
            );
        }
    }

    #[test]
    fn sod_profile_has_toro_star_densities_and_far_states() {
        let sod = ExactRiemann::new(1.4, state(1.0, 0.0, 1.0), state(0.125, 0.0, 0.1)).unwrap();
        // Toro, Table 4.3: rho*L = 0.42632, rho*R = 0.26557.
        assert!((sod.sample(0.5).rho - 0.42632).abs() < 5e-5);
        assert!((sod.sample(1.2).rho - 0.26557).abs() < 5e-5);
        assert_eq!(sod.sample(-2.0), state(1.0, 0.0, 1.0));
        assert_eq!(sod.sample(2.0), state(0.125, 0.0, 0.1));
        // Inside the rarefaction, continuous at its head.
        let head = -(1.4f64).sqrt();
        assert!((sod.sample(head + 1e-9).rho - 1.0).abs() < 1e-6);
        assert!(ExactRiemann::new(1.4, state(1.0, -20.0, 0.1), state(1.0, 20.0, 0.1)).is_err());
        assert!(ExactRiemann::new(1.4, state(-1.0, 0.0, 1.0), state(1.0, 0.0, 1.0)).is_err());
    }
}
