//! What the cylinder cases measure: drag and lift coefficients, the wall
//! C_p (Fig. 16, Table 1), the stagnation line, the vorticity (Fig. 18), the
//! mirror asymmetry, the shedding statistics (Table 2) and the difference of
//! two C_p curves.

use super::plan::{RADIUS, RHO, SPEED, UNIT};
use sphmls::forces::{BodyForce, WallFit, WallSampler};
use sphmls::physics::ThermalState;
use sphmls::{IdealGas, Linear, Simulation};

/// Half of `rho U² D`, the scale of C_D, C_L; `rho U² / 2` that of C_p.
fn dynamic_pressure() -> f64 {
    0.5 * RHO * SPEED * SPEED
}

/// Drag and lift coefficients, pressure and viscous parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coefficients {
    pub cd_pressure: f64,
    pub cd_viscous: f64,
    pub cl: f64,
}

impl Coefficients {
    /// The coefficients of the body force `f`.
    pub fn of(f: &BodyForce<2>) -> Self {
        let scale = dynamic_pressure() * 2.0 * RADIUS;
        let t = f.total();
        Coefficients {
            cd_pressure: f.pressure[0] / scale,
            cd_viscous: f.viscous[0] / scale,
            cl: t[1] / scale,
        }
    }

    /// The drag coefficient, pressure and viscous parts together.
    pub fn cd(&self) -> f64 {
        self.cd_pressure + self.cd_viscous
    }
}

/// `C_p(theta)` on the wall, theta from the rear stagnation point (the
/// positive x axis), for theta in [0, pi].
pub fn pressure_coefficient(f: &BodyForce<2>, p_inf: f64) -> Vec<(f64, f64)> {
    f.samples
        .iter()
        .filter_map(|s| {
            let theta = s.point.x[1].atan2(s.point.x[0]);
            (theta >= -1e-12).then(|| (theta.abs(), (s.p - p_inf) / dynamic_pressure()))
        })
        .collect()
}

/// The drag, lift and wall C_p of one state by one wall fit.
pub struct WallForces {
    pub fit: WallFit,
    pub coefficients: Coefficients,
    pub cp: Vec<(f64, f64)>,
}

impl WallForces {
    /// The forces of `sim` at the wall points of `sampler`, fitted by `fit`.
    pub fn of(
        sim: &Simulation<2>,
        sampler: &WallSampler<2>,
        fit: WallFit,
        p_inf: f64,
    ) -> anyhow::Result<Self> {
        let f = WallSampler::new(sim, sampler.points().to_vec(), fit)?.sample(sim);
        Ok(WallForces {
            fit,
            coefficients: Coefficients::of(&f),
            cp: pressure_coefficient(&f, p_inf),
        })
    }
}

/// The wall point nearest to `theta` (radians from the rear stagnation point)
/// in a `C_p(theta)` curve.
pub fn nearest_cp(cp: &[(f64, f64)], theta: f64) -> f64 {
    cp.iter()
        .min_by(|a, b| (a.0 - theta).abs().total_cmp(&(b.0 - theta).abs()))
        .map_or(f64::NAN, |p| p.1)
}

/// The largest mirror asymmetry of the fluid about y = 0 (the polar cloud is
/// symmetric: particle k of a ring mirrors particle n - k), relative to the
/// free stream: density, u, and v (odd).
pub fn asymmetry(sim: &Simulation<2>, n_theta: usize, gas: &IdealGas) -> f64 {
    let fluid = sim.fluid_states();
    let mut worst: f64 = 0.0;
    for (i, u) in fluid.iter().enumerate() {
        let (ring, k) = (i / n_theta, i % n_theta);
        let j = ring * n_theta + (n_theta - k) % n_theta;
        let (a, b) = (gas.primitive(u), gas.primitive(&fluid[j]));
        worst = worst
            .max((a.rho - b.rho).abs() / RHO)
            .max((a.u[0] - b.u[0]).abs() / SPEED)
            .max((a.u[1] + b.u[1]).abs() / SPEED);
    }
    worst
}

/// (distance from the wall / D, C_p) of the fluid particles on the upstream
/// axis (y = 0, x < 0) within half a diameter of the wall, nearest first.
pub fn stagnation_line(sim: &Simulation<2>, p_inf: f64) -> Vec<(f64, f64)> {
    let gas = sim.options.gas;
    let mut line: Vec<(f64, f64)> = sim
        .cloud
        .x
        .iter()
        .zip(sim.fluid_states())
        .filter(|(x, _)| x[0] < 0.0 && x[1].abs() <= 1e-9 && -x[0] - RADIUS < 0.5 * UNIT)
        .map(|(x, u)| {
            (
                (-x[0] - RADIUS) / UNIT,
                (gas.pressure(u) - p_inf) / dynamic_pressure(),
            )
        })
        .collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    line
}

/// How far the first particle's C_p on a line of particles lies above the
/// straight line through the second and the third (zero for a linear profile).
pub fn first_point_excess(line: &[(f64, f64)]) -> Option<f64> {
    let [(d1, c1), (d2, c2), (d3, c3)] = line.get(..3)? else {
        return None;
    };
    Some(c1 - (c2 + (c3 - c2) * (d1 - d2) / (d3 - d2)))
}

/// The vorticity `dv/dx - du/dy` of every fluid particle from its MLS fit.
fn vorticity(sim: &Simulation<2>) -> Vec<f64> {
    let gas = sim.options.gas;
    let g = sim.geometry();
    let values: Vec<ThermalState<2>> = sim
        .states
        .iter()
        .map(|u| {
            let w = gas.primitive(u);
            ThermalState { u: w.u, t: 0.0 }
        })
        .collect();
    let m = g.operators.terms();
    let mut a = vec![ThermalState::zero(); m];
    (0..sim.n_fluid())
        .map(|i| {
            g.operators.coefficients(&g.neighbours, i, &values, &mut a);
            (a[1].u[1] - a[2].u[0]) / sim.cloud.h[i]
        })
        .collect()
}

/// (x, y, vorticity D/U) of the fluid particles (Fig. 18).
pub fn vorticity_field(sim: &Simulation<2>) -> Vec<(f64, f64, f64)> {
    let omega = vorticity(sim);
    sim.cloud
        .x
        .iter()
        .zip(&omega)
        .map(|(x, w)| (x[0], x[1], w * 2.0 * RADIUS / SPEED))
        .collect()
}

/// (x, y, |u|/U) of the fluid particles (Fig. 15).
pub fn speed_field(sim: &Simulation<2>, gas: &IdealGas) -> Vec<(f64, f64, f64)> {
    sim.fluid_states()
        .iter()
        .zip(&sim.cloud.x)
        .map(|(u, x)| {
            let w = gas.primitive(u);
            (x[0], x[1], w.u[0].hypot(w.u[1]) / SPEED)
        })
        .collect()
}

/// Mean C_D, C_L amplitude and rms, and the Strouhal number from the lift
/// signal over whole periods: between the first and the last upward zero
/// crossing of C_L - mean in the second half of the run (Table 2).
#[derive(Debug)]
pub struct Shedding {
    pub mean_cd: f64,
    /// The viscous part of `mean_cd` (the rest is the pressure part).
    pub mean_cd_viscous: f64,
    pub cl_amplitude: f64,
    pub cl_rms: f64,
    pub strouhal: f64,
    pub periods: usize,
    pub window: (f64, f64),
    /// Half the peak-to-peak C_L of the window's first and of its last
    /// period: equal once the shedding has saturated, the last larger while
    /// it still grows (the statistics then belong to the transient).
    pub period_amplitudes: (f64, f64),
}

impl Shedding {
    /// Whether the last period's lift amplitude is within 5 % of the first's.
    pub fn saturated(&self) -> bool {
        let (first, last) = self.period_amplitudes;
        (last - first).abs() <= 0.05 * first
    }
}

/// Lift amplitude below which the zero crossings of C_L are the ripples of a
/// decaying perturbation, not shedding (the paper's amplitudes are 0.3-0.45).
const MIN_SHEDDING_AMPLITUDE: f64 = 0.01;

/// The [`Shedding`] statistics of a force history; `None` with fewer than
/// two upward crossings or a lift amplitude below [`MIN_SHEDDING_AMPLITUDE`]
/// (no shedding yet).
pub fn shedding(history: &[(f64, Coefficients)]) -> Option<Shedding> {
    let t_last = history.last()?.0;
    let tail: Vec<&(f64, Coefficients)> =
        history.iter().filter(|(t, _)| *t >= 0.5 * t_last).collect();
    let mean_cl = tail.iter().map(|(_, c)| c.cl).sum::<f64>() / tail.len().max(1) as f64;
    let mut ups = Vec::new();
    for w in tail.windows(2) {
        let (a, b) = (w[0].1.cl - mean_cl, w[1].1.cl - mean_cl);
        if a < 0.0 && b >= 0.0 {
            ups.push(w[0].0 + (w[1].0 - w[0].0) * (-a) / (b - a));
        }
    }
    if ups.len() < 2 {
        return None;
    }
    let (t0, t1) = (ups[0], *ups.last()?);
    let periods = ups.len() - 1;
    let amplitude_within = |a: f64, b: f64| {
        let (lo, hi) = tail
            .iter()
            .filter(|(t, _)| *t >= a && *t <= b)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, c)| {
                (l.min(c.cl), h.max(c.cl))
            });
        0.5 * (hi - lo)
    };
    let cl_amplitude = amplitude_within(t0, t1);
    if cl_amplitude < MIN_SHEDDING_AMPLITUDE {
        return None;
    }
    let window: Vec<&Coefficients> = tail
        .iter()
        .filter(|(t, _)| *t >= t0 && *t <= t1)
        .map(|(_, c)| c)
        .collect();
    let n = window.len() as f64;
    Some(Shedding {
        mean_cd: window.iter().map(|c| c.cd()).sum::<f64>() / n,
        mean_cd_viscous: window.iter().map(|c| c.cd_viscous).sum::<f64>() / n,
        cl_amplitude,
        cl_rms: (window.iter().map(|c| c.cl * c.cl).sum::<f64>() / n).sqrt(),
        // St = f D / U with t in units of D / U.
        strouhal: periods as f64 / (t1 - t0),
        periods,
        window: (t0, t1),
        period_amplitudes: (
            amplitude_within(ups[0], ups[1]),
            amplitude_within(ups[periods - 1], ups[periods]),
        ),
    })
}

/// A curve's value at `x` by linear interpolation between its points (sorted
/// by x); `None` outside them.
fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let k = points.partition_point(|p| p.0 < x);
    if k == 0 {
        return (points.first()?.0 == x).then(|| points[0].1);
    }
    let (a, b) = (points[k - 1], *points.get(k)?);
    Some(a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))
}

/// How far a run's C_p(theta) lies from a digitised reference curve: the RMS
/// and the largest |difference| at the reference's points inside the run's
/// angles, and how many points that is; `None` when no point is inside.
pub fn curve_difference(run: &[(f64, f64)], reference: &[(f64, f64)]) -> Option<(f64, f64, usize)> {
    let mut sorted = run.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let diffs: Vec<f64> = reference
        .iter()
        .filter_map(|&(theta, cp)| Some((interpolate(&sorted, theta)? - cp).abs()))
        .collect();
    if diffs.is_empty() {
        return None;
    }
    let rms = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
    let max = diffs.iter().copied().fold(0.0, f64::max);
    Some((rms, max, diffs.len()))
}

#[cfg(test)]
pub mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn first_point_excess_is_zero_on_a_line_and_finds_a_raised_first_point() {
        let line = [(0.01, 1.2), (0.03, 1.1), (0.06, 0.95), (0.1, 0.7)];
        assert!(first_point_excess(&line).unwrap().abs() < 1e-12);
        let raised = [(0.01, 1.3), (0.03, 1.1), (0.06, 0.95)];
        assert!((first_point_excess(&raised).unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(first_point_excess(&line[..2]), None);
    }

    #[test]
    fn curve_difference_interpolates_the_run_at_the_reference_points() {
        // The run holds C_p = theta at 0, 1, 2 (unsorted); the reference
        // lies 0.1 above at 0.5 and 0.3 below at 1.5; its point at 3 is
        // outside the run's angles and is left out.
        let run = [(2.0, 2.0), (0.0, 0.0), (1.0, 1.0)];
        let reference = [(0.5, 0.6), (1.5, 1.2), (3.0, 0.0)];
        let (rms, max, n) = curve_difference(&run, &reference).unwrap();
        assert_eq!(n, 2);
        assert!((rms - (0.05f64).sqrt()).abs() < 1e-12, "rms {rms}");
        assert!((max - 0.3).abs() < 1e-12, "max {max}");
        assert_eq!(interpolate(&[(0.0, 1.0), (1.0, 3.0)], 0.0), Some(1.0));
        assert_eq!(interpolate(&[(0.0, 1.0), (1.0, 3.0)], 1.0), Some(3.0));
        assert_eq!(interpolate(&[(0.0, 1.0), (1.0, 3.0)], -0.1), None);
        assert_eq!(curve_difference(&run, &[(5.0, 1.0)]), None);
    }

    /// A lift signal `a(t) sin(2 pi St t)` sampled every 0.01 D/U to
    /// t U/D = 100, with drag `1.35 + 0.02 cos(4 pi St t)`.
    pub fn signal(strouhal: f64, amplitude: impl Fn(f64) -> f64) -> Vec<(f64, Coefficients)> {
        (0..=10_000)
            .map(|k| {
                let t = 0.01 * k as f64;
                let phase = 2.0 * PI * strouhal * t;
                let c = Coefficients {
                    cd_pressure: 1.0 + 0.02 * (2.0 * phase).cos(),
                    cd_viscous: 0.35,
                    cl: amplitude(t) * phase.sin(),
                };
                (t, c)
            })
            .collect()
    }

    #[test]
    fn shedding_statistics_of_a_saturated_lift_signal() {
        let s = shedding(&signal(0.165, |_| 0.3)).unwrap();
        assert!((s.strouhal / 0.165 - 1.0).abs() < 1e-3, "{s:?}");
        assert!((s.cl_amplitude / 0.3 - 1.0).abs() < 1e-3, "{s:?}");
        assert!((s.cl_rms / (0.3 / 2f64.sqrt()) - 1.0).abs() < 1e-2, "{s:?}");
        assert!((s.mean_cd - 1.35).abs() < 1e-3, "{s:?}");
        assert!((s.mean_cd_viscous - 0.35).abs() < 1e-12, "{s:?}");
        // Upward crossings in t U/D in [50, 100]: k / St for k = 9..=16.
        assert_eq!(s.periods, 7, "{s:?}");
        assert!(s.window.0 >= 50.0 && s.window.1 <= 100.0, "{s:?}");
        assert!(s.saturated(), "{s:?}");
    }

    #[test]
    fn a_growing_lift_signal_is_not_saturated_and_a_ripple_is_no_shedding() {
        let s = shedding(&signal(0.14, |t| 0.01 * (0.03 * t).exp())).unwrap();
        assert!(s.period_amplitudes.1 > 1.5 * s.period_amplitudes.0, "{s:?}");
        assert!(!s.saturated(), "{s:?}");
        assert!(shedding(&signal(0.14, |_| 0.005)).is_none());
    }
}
