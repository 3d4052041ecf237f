//! Conservative variables `U = (rho, rho u, rho E)` (eq. 3) and the ideal-gas
//! equation of state `p = (gamma - 1)(rho E - rho |u|² / 2)` (eq. 6).

use crate::error::{Result, SolverError};
use crate::linear::{axpy_by_components, Components, Linear};

/// The conservative state of eq. (3) in D dimensions. `repr(C)`: D + 2
/// consecutive `f64`s, for [`Components`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct State<const D: usize> {
    /// Density rho.
    pub rho: f64,
    /// Momentum rho u.
    pub mom: [f64; D],
    /// Total energy per unit volume rho E.
    pub energy: f64,
}

impl<const D: usize> State<D> {
    /// The components in the order (rho, rho u, rho E).
    pub fn to_vec(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(D + 2);
        v.push(self.rho);
        v.extend_from_slice(&self.mom);
        v.push(self.energy);
        v
    }

    /// `a * self`.
    #[inline(always)]
    pub fn scaled(&self, a: f64) -> Self {
        Self {
            rho: a * self.rho,
            mom: std::array::from_fn(|d| a * self.mom[d]),
            energy: a * self.energy,
        }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.rho.is_finite() && self.energy.is_finite() && self.mom.iter().all(|m| m.is_finite())
    }
}

// SAFETY: `repr(C)` with `f64` fields only.
unsafe impl<const D: usize> Components for State<D> {}

impl<const D: usize> Linear for State<D> {
    #[inline(always)]
    fn zero() -> Self {
        Self {
            rho: 0.0,
            mom: [0.0; D],
            energy: 0.0,
        }
    }

    axpy_by_components!();
}

/// Primitive variables (rho, u, p). `repr(C)`: D + 2 consecutive `f64`s,
/// for [`Components`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Primitive<const D: usize> {
    pub rho: f64,
    pub u: [f64; D],
    pub p: f64,
}

// SAFETY: `repr(C)` with `f64` fields only.
unsafe impl<const D: usize> Components for Primitive<D> {}

impl<const D: usize> Linear for Primitive<D> {
    #[inline(always)]
    fn zero() -> Self {
        Self {
            rho: 0.0,
            u: [0.0; D],
            p: 0.0,
        }
    }

    axpy_by_components!();
}

/// An ideal gas with ratio of specific heats gamma and gas constant R
/// (`p = rho R T`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdealGas {
    pub gamma: f64,
    pub gas_constant: f64,
}

impl Default for IdealGas {
    /// Air as in the paper: gamma = 7/5, R = 1.
    fn default() -> Self {
        Self {
            gamma: 1.4,
            gas_constant: 1.0,
        }
    }
}

impl IdealGas {
    /// A gas with the given gamma > 1 and R > 0.
    pub fn new(gamma: f64, gas_constant: f64) -> Result<Self> {
        if !(gamma > 1.0 && gamma.is_finite()) {
            return Err(SolverError::invalid(
                "gamma",
                gamma,
                "must be greater than 1",
            ));
        }
        if !(gas_constant > 0.0 && gas_constant.is_finite()) {
            return Err(SolverError::invalid(
                "gas_constant",
                gas_constant,
                "must be positive",
            ));
        }
        Ok(Self {
            gamma,
            gas_constant,
        })
    }

    /// Pressure of a conservative state (eq. 6).
    #[inline(always)]
    pub fn pressure<const D: usize>(&self, u: &State<D>) -> f64 {
        let m2: f64 = u.mom.iter().map(|m| m * m).sum();
        (self.gamma - 1.0) * (u.energy - 0.5 * m2 / u.rho)
    }

    /// Conservative to primitive.
    #[inline(always)]
    pub fn primitive<const D: usize>(&self, u: &State<D>) -> Primitive<D> {
        self.primitive_and_sound_speed(u).0
    }

    /// Conservative to primitive, with the speed of sound, using one division
    /// and one square root (the hot path of every Riemann problem).
    #[inline(always)]
    pub fn primitive_and_sound_speed<const D: usize>(&self, u: &State<D>) -> (Primitive<D>, f64) {
        let inv = 1.0 / u.rho;
        let vel: [f64; D] = std::array::from_fn(|d| u.mom[d] * inv);
        let ke: f64 = (0..D).map(|d| u.mom[d] * vel[d]).sum();
        let p = (self.gamma - 1.0) * (u.energy - 0.5 * ke);
        let c = (self.gamma * p * inv).sqrt();
        (
            Primitive {
                rho: u.rho,
                u: vel,
                p,
            },
            c,
        )
    }

    /// Primitive to conservative.
    #[inline(always)]
    pub fn conservative<const D: usize>(&self, w: &Primitive<D>) -> State<D> {
        let u2: f64 = w.u.iter().map(|v| v * v).sum();
        State {
            rho: w.rho,
            mom: std::array::from_fn(|d| w.rho * w.u[d]),
            energy: w.p / (self.gamma - 1.0) + 0.5 * w.rho * u2,
        }
    }

    /// Speed of sound `c = sqrt(gamma p / rho)`.
    #[inline(always)]
    pub fn sound_speed<const D: usize>(&self, w: &Primitive<D>) -> f64 {
        (self.gamma * w.p / w.rho).sqrt()
    }

    /// Temperature `T = p / (rho R)`.
    #[inline(always)]
    pub fn temperature<const D: usize>(&self, w: &Primitive<D>) -> f64 {
        w.p / (w.rho * self.gas_constant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitive_round_trip() {
        let gas = IdealGas::default();
        let w = Primitive {
            rho: 1.3,
            u: [0.2, -0.7],
            p: 2.1,
        };
        let back = gas.primitive(&gas.conservative(&w));
        assert!((back.rho - w.rho).abs() < 1e-15);
        assert!((back.p - w.p).abs() < 1e-14);
        assert!((back.u[1] - w.u[1]).abs() < 1e-15);
        assert!((gas.sound_speed(&w) - (1.4f64 * 2.1 / 1.3).sqrt()).abs() < 1e-15);
        assert!(IdealGas::new(1.0, 1.0).is_err());
    }
}
