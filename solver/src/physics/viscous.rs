//! The elliptic part of eq. (2): Newtonian stress and Fourier heat flux
//! (eq. 5), with constant or power-law viscosity.

use super::eos::{IdealGas, State};
use crate::error::{Result, SolverError};
use crate::linear::{axpy_by_components, Components, Linear};

/// How the dynamic viscosity depends on temperature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViscosityLaw {
    /// `mu = mu_0`.
    Constant,
    /// `mu = mu_0 (T / T_0)^exponent` (the HIT case uses 0.76).
    PowerLaw {
        reference_temperature: f64,
        exponent: f64,
    },
}

/// Transport properties: `mu(T)`, and `kappa = mu c_p / Pr` with
/// `c_p = gamma R / (gamma - 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viscosity {
    pub mu0: f64,
    pub law: ViscosityLaw,
    pub prandtl: f64,
}

impl Viscosity {
    /// A constant viscosity `mu0 >= 0` with Prandtl number `prandtl > 0`.
    pub fn constant(mu0: f64, prandtl: f64) -> Result<Self> {
        Self::new(mu0, ViscosityLaw::Constant, prandtl)
    }

    /// Checked constructor.
    pub fn new(mu0: f64, law: ViscosityLaw, prandtl: f64) -> Result<Self> {
        if !(mu0 >= 0.0 && mu0.is_finite()) {
            return Err(SolverError::invalid(
                "viscosity",
                mu0,
                "the dynamic viscosity must be >= 0",
            ));
        }
        if !(prandtl > 0.0 && prandtl.is_finite()) {
            return Err(SolverError::invalid(
                "prandtl",
                prandtl,
                "the Prandtl number must be positive",
            ));
        }
        if let ViscosityLaw::PowerLaw {
            reference_temperature,
            exponent,
        } = law
        {
            if !(reference_temperature > 0.0) || !exponent.is_finite() {
                return Err(SolverError::invalid(
                    "viscosity_law",
                    format!("T0 = {reference_temperature}, n = {exponent}"),
                    "the power law needs T0 > 0 and a finite exponent",
                ));
            }
        }
        Ok(Self { mu0, law, prandtl })
    }

    /// `mu(T)`.
    #[inline]
    pub fn mu(&self, temperature: f64) -> f64 {
        match self.law {
            ViscosityLaw::Constant => self.mu0,
            ViscosityLaw::PowerLaw {
                reference_temperature,
                exponent,
            } => self.mu0 * (temperature / reference_temperature).powf(exponent),
        }
    }

    /// Thermal conductivity `kappa = mu c_p / Pr`.
    #[inline]
    pub fn kappa(&self, gas: &IdealGas, mu: f64) -> f64 {
        mu * gas.gamma * gas.gas_constant / ((gas.gamma - 1.0) * self.prandtl)
    }
}

/// The variables whose gradients the viscous flux needs: velocity and
/// temperature. `repr(C)`: D + 1 consecutive `f64`s, for [`Components`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct ThermalState<const D: usize> {
    pub u: [f64; D],
    pub t: f64,
}

// SAFETY: `repr(C)` with `f64` fields only.
unsafe impl<const D: usize> Components for ThermalState<D> {}

impl<const D: usize> Linear for ThermalState<D> {
    #[inline(always)]
    fn zero() -> Self {
        Self {
            u: [0.0; D],
            t: 0.0,
        }
    }
    axpy_by_components!();
}

/// The normal viscous flux `F_E . n = (0, tau . n, (tau . n) . u - q . n)`
/// (eq. 5) from the velocity u, temperature T and their gradients
/// (`grad[d]` holds the derivative along axis d), for any normal n.
#[inline(always)]
pub fn viscous_normal_flux<const D: usize>(
    visc: &Viscosity,
    gas: &IdealGas,
    value: &ThermalState<D>,
    grad: &[ThermalState<D>; D],
    n: &[f64; D],
) -> State<D> {
    let mu = visc.mu(value.t);
    let kappa = visc.kappa(gas, mu);
    let div: f64 = (0..D).map(|d| grad[d].u[d]).sum();
    // (tau . n)_a = mu sum_b (du_a/dx_b + du_b/dx_a) n_b - 2/3 mu div n_a
    let tau_n: [f64; D] = std::array::from_fn(|a| {
        let shear: f64 = (0..D).map(|b| (grad[b].u[a] + grad[a].u[b]) * n[b]).sum();
        mu * (shear - 2.0 / 3.0 * div * n[a])
    });
    let q_n: f64 = -kappa * (0..D).map(|d| grad[d].t * n[d]).sum::<f64>();
    State {
        rho: 0.0,
        mom: tau_n,
        energy: (0..D).map(|d| tau_n[d] * value.u[d]).sum::<f64>() - q_n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shear_flow_stress_and_heat_flux() {
        let gas = IdealGas::default();
        let visc = Viscosity::constant(0.1, 0.7).unwrap();
        // u = (y, 0), T = 2 + 3x: tau_xy = mu, q_x = -3 kappa.
        let value = ThermalState {
            u: [0.5, 0.0],
            t: 2.0,
        };
        let grad = [
            ThermalState {
                u: [0.0, 0.0],
                t: 3.0,
            },
            ThermalState {
                u: [1.0, 0.0],
                t: 0.0,
            },
        ];
        let fy = viscous_normal_flux(&visc, &gas, &value, &grad, &[0.0, 1.0]);
        assert!((fy.mom[0] - 0.1).abs() < 1e-15 && fy.mom[1].abs() < 1e-15);
        let fx = viscous_normal_flux(&visc, &gas, &value, &grad, &[1.0, 0.0]);
        let kappa = 0.1 * 1.4 / (0.4 * 0.7);
        assert!((fx.energy - 3.0 * kappa).abs() < 1e-12);
        assert!(Viscosity::constant(-1.0, 0.7).is_err());
    }
}
