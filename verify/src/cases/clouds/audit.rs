//! The linear stability audit of the `clouds` case: the largest growth rate
//! of a small perturbation of a uniform flow, per reading and cloud, in 2D
//! and 3D, moving and at rest (DESIGN.md 2.2b). Dense eigen-solves where the
//! cloud is small enough, power iteration on the time steps otherwise.

use super::plan::{Reading, DAMPING, SWEEPS};
use crate::harness::{Cell, Figure, LinePlot, Plot, Section, Series, Size, Style, Table};
use rayon::prelude::*;
use sphmls::stability::{discrete_growth_rate, growth_rate, PowerIteration};
use sphmls::{AreaForm, Cloud, Domain, IdealGas, JumpResidual, Primitive, SchemeOptions, State};

/// Jitter amplitudes of the audit, in dx; a relaxed random cloud follows.
const JITTERS: [f64; 5] = [0.0, 0.1, 0.25, 0.35, 0.5];
/// Cloud seed and sizes: 12² and 7³ for the dense solves, 8³ for power iteration.
const SEED: u64 = 7;
const N_2D: usize = 12;
const N_3D_DENSE: usize = 7;
const N_3D: usize = 8;
/// Mach number of the moving flow, u along x, rho = 1, p = 1 / gamma.
const SPEED: f64 = 2.0;
/// Unit spans of the power iteration that stands in for a dense solve that
/// did not converge.
const FALLBACK_SPANS: usize = 20;

/// How a table's rates are computed.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Method {
    /// Dense Jacobian of the semi-discrete residual, eigen-solve.
    Dense,
    /// Power iteration on the SSP-RK3 steps over `spans` unit spans.
    Power { spans: usize },
}

/// One audit table: a flow, a cloud size and a method, rates per reading.
pub(super) struct AuditTable {
    pub title: String,
    pub clouds: Vec<String>,
    pub jitters: Vec<f64>,
    pub rows: Vec<(Reading, Vec<f64>)>,
    /// Cells whose dense solve did not converge (power iteration instead).
    pub fallbacks: Vec<String>,
}

/// One table to compute.
struct Plan {
    dim: usize,
    n: usize,
    moving: bool,
    method: Method,
    degree: usize,
    readings: Vec<Reading>,
    jitters: Vec<f64>,
    relaxed: bool,
}

/// The strong area with midpoint-residual damping, the form that the cubic
/// basis makes unstable.
const MIDPOINT: Reading = Reading {
    area: AreaForm::Strong,
    damping: DAMPING,
    residual: JumpResidual::Midpoint,
};

/// Every area form without damping and with both residual forms.
fn every_reading() -> Vec<Reading> {
    AreaForm::ALL
        .into_iter()
        .flat_map(|area| {
            let plain = Reading {
                area,
                damping: 0.0,
                residual: JumpResidual::Midpoint,
            };
            let damped = JumpResidual::ALL.map(|residual| Reading {
                area,
                damping: DAMPING,
                residual,
            });
            std::iter::once(plain).chain(damped)
        })
        .collect()
}

fn plans(size: Size, degree: usize) -> Vec<Plan> {
    let all = JITTERS.to_vec();
    let quick = size == Size::Quick;
    let dense_2d = |degree, readings| Plan {
        dim: 2,
        n: N_2D,
        moving: true,
        method: Method::Dense,
        degree,
        readings,
        jitters: all.clone(),
        relaxed: true,
    };
    let mut plans = vec![dense_2d(degree, every_reading())];
    let short = [Reading::PAPER, MIDPOINT, Reading::DEFAULT];
    if degree != 3 && !quick {
        let trapezoid = Reading {
            residual: JumpResidual::Trapezoid,
            ..Reading::DEFAULT
        };
        let cubic = vec![
            Reading::PAPER,
            MIDPOINT,
            trapezoid,
            Reading::DEFAULT,
            Reading::CONSERVATIVE,
        ];
        plans.push(dense_2d(3, cubic));
    }
    plans.push(Plan {
        dim: 2,
        n: N_2D,
        moving: false,
        method: Method::Power {
            spans: if quick { 8 } else { 20 },
        },
        degree,
        readings: short.to_vec(),
        jitters: all.clone(),
        relaxed: true,
    });
    let jitters_3d = if quick { vec![0.5] } else { all.clone() };
    for (moving, readings) in [
        (true, vec![Reading::PAPER, Reading::DEFAULT]),
        (false, vec![Reading::DEFAULT]),
    ] {
        plans.push(Plan {
            dim: 3,
            n: N_3D,
            moving,
            method: Method::Power {
                spans: if quick { 4 } else { 12 },
            },
            degree,
            readings: if quick {
                vec![Reading::DEFAULT]
            } else {
                readings
            },
            jitters: jitters_3d.clone(),
            relaxed: !quick,
        });
    }
    if !quick {
        plans.push(Plan {
            dim: 3,
            n: N_3D_DENSE,
            moving: true,
            method: Method::Dense,
            degree,
            readings: vec![Reading::DEFAULT],
            jitters: vec![0.5],
            relaxed: false,
        });
    }
    plans
}

impl Plan {
    fn title(&self) -> String {
        let size = if self.dim == 2 {
            format!("{}²", self.n)
        } else {
            format!("{}³", self.n)
        };
        let flow = if self.moving {
            format!("u = {SPEED} along x (Mach {SPEED})")
        } else {
            "at rest".into()
        };
        let method = match self.method {
            Method::Dense => "dense eigen-solve of the semi-discrete residual".to_string(),
            Method::Power { spans } => {
                format!("power iteration on the SSP-RK3 steps (CFL 0.4) over t = {spans}")
            }
        };
        format!(
            "{}D, {size}, k = {}, {flow}; {method}",
            self.dim, self.degree
        )
    }

    fn cloud_labels(&self) -> Vec<String> {
        let mut labels: Vec<String> = self.jitters.iter().map(|a| format!("+-{a} dx")).collect();
        if self.relaxed {
            labels.push("relaxed random".into());
        }
        labels
    }

    fn rate(
        &self,
        reading: &Reading,
        cloud: usize,
        base: &SchemeOptions,
        sigma: f64,
    ) -> anyhow::Result<Rate> {
        let options = SchemeOptions {
            degree: self.degree,
            ..reading.apply(*base)
        };
        let speed = if self.moving { SPEED } else { 0.0 };
        if self.dim == 2 {
            let domain = Domain::periodic([0.0; 2], [1.0; 2])?;
            let c = self.build([self.n; 2], domain, cloud, sigma)?;
            self.solve(&options, &c, uniform([speed, 0.0]))
        } else {
            let domain = Domain::periodic([0.0; 3], [1.0; 3])?;
            let c = self.build([self.n; 3], domain, cloud, sigma)?;
            self.solve(&options, &c, uniform([speed, 0.0, 0.0]))
        }
    }

    fn build<const D: usize>(
        &self,
        n: [usize; D],
        domain: Domain<D>,
        cloud: usize,
        sigma: f64,
    ) -> anyhow::Result<Cloud<D>> {
        Ok(match self.jitters.get(cloud) {
            Some(&a) => Cloud::jittered(domain, n, sigma, a, SEED)?,
            None => Cloud::relaxed_random(domain, n, sigma, SWEEPS, SEED)?,
        })
    }

    fn solve<const D: usize>(
        &self,
        options: &SchemeOptions,
        cloud: &Cloud<D>,
        base: State<D>,
    ) -> anyhow::Result<Rate> {
        let power = |spans| PowerIteration {
            cfl: 0.4,
            span: 1.0,
            spans,
            seed: SEED,
        };
        Ok(match self.method {
            Method::Dense => match growth_rate(options, cloud, base) {
                Ok(g) => Rate {
                    value: g.rate,
                    fallback: None,
                },
                // The QR iteration can stall on a lattice's repeated eigenvalues.
                Err(e) => Rate {
                    value: discrete_growth_rate(options, cloud, base, &power(FALLBACK_SPANS))?.rate,
                    fallback: Some(e.to_string()),
                },
            },
            Method::Power { spans } => Rate {
                value: discrete_growth_rate(options, cloud, base, &power(spans))?.rate,
                fallback: None,
            },
        })
    }
}

/// One audit cell: the rate, and why the dense solve gave way to power
/// iteration, if it did.
struct Rate {
    value: f64,
    fallback: Option<String>,
}

fn uniform<const D: usize>(u: [f64; D]) -> State<D> {
    let gas = IdealGas::default();
    gas.conservative(&Primitive {
        rho: 1.0,
        u,
        p: 1.0 / gas.gamma,
    })
}

/// Every table of the audit at `size`, for the run's scheme `base` and sigma
/// (the 2D moving one also at k = 3 when the run's degree is lower).
pub(super) fn stability_audit(
    size: Size,
    base: &SchemeOptions,
    sigma: f64,
) -> anyhow::Result<Vec<AuditTable>> {
    plans(size, base.degree)
        .iter()
        .map(|plan| {
            let clouds = plan.cloud_labels();
            let jobs: Vec<(usize, usize)> = (0..plan.readings.len())
                .flat_map(|r| (0..clouds.len()).map(move |c| (r, c)))
                .collect();
            let rates = jobs
                .par_iter()
                .map(|&(r, c)| plan.rate(&plan.readings[r], c, base, sigma))
                .collect::<anyhow::Result<Vec<Rate>>>()?;
            let fallbacks = jobs
                .iter()
                .zip(&rates)
                .filter_map(|(&(r, c), rate)| {
                    let why = rate.fallback.as_ref()?;
                    Some(format!(
                        "{}, {}: {why}",
                        plan.readings[r].label(),
                        clouds[c]
                    ))
                })
                .collect();
            let values: Vec<f64> = rates.iter().map(|r| r.value).collect();
            let rows = plan
                .readings
                .iter()
                .zip(values.chunks(clouds.len()))
                .map(|(reading, r)| (*reading, r.to_vec()))
                .collect();
            Ok(AuditTable {
                title: plan.title(),
                clouds,
                jitters: plan.jitters.clone(),
                rows,
                fallbacks,
            })
        })
        .collect()
}

/// The audit's tables and the figure of the first (the gates on the default
/// reading's largest rate are in [`super::gates`]).
pub(super) fn audit_section(audit: &[AuditTable]) -> Section {
    let mut tables = Vec::new();
    for (index, table) in audit.iter().enumerate() {
        let mut columns = vec!["reading".to_string()];
        columns.extend(table.clouds.iter().cloned());
        let rows = table
            .rows
            .iter()
            .map(|(reading, rates)| {
                let mut row = vec![Cell::Text(reading.label())];
                row.extend(rates.iter().map(|r| Cell::Sci(*r)));
                row
            })
            .collect();
        tables.push(Table {
            name: if index == 0 {
                "growth-rates".into()
            } else {
                format!("growth-rates-{index}")
            },
            caption: format!("Largest growth rate per unit time: {}.", table.title),
            columns,
            rows,
        });
    }
    let fallbacks: Vec<String> = audit
        .iter()
        .flat_map(|t| {
            t.fallbacks
                .iter()
                .map(move |f| format!("{} ({})", f, t.title))
        })
        .collect();
    let mut paragraphs = vec![
            "The largest growth rate per unit time of a small perturbation of a uniform flow, rho = 1, p = 1/gamma, \
             on fixed particles in the unit box. Dense: the largest real part of the eigenvalues of the residual's \
             finite-difference Jacobian (solver `stability::growth_rate`); values below about 1e-7 are its noise. \
             Power iteration: a random perturbation of RMS 1e-8 advanced by the scheme's time steps and renormalised \
             every unit of time, the mean growth over the second half (`stability::discrete_growth_rate`); it \
             converges to the dense rate where a mode grows faster than about 1 / t, and reads a small negative \
             number, the slowest decay it has reached, where none grows."
                .into(),
            "Jump damping takes its residual r = (phi_j - phi_i) - (g_i + g_j) . (x_j - x_i) / 2 with the fits' \
             gradients at the midpoint or at the particles (trapezoid), or the trapezoid plus the Hessian end \
             correction (H_j - H_i)[s, s] / 12 (Hermite, exact on cubic fields). For exact derivatives the first \
             feeds a Fourier mode by the factor 1 - theta / sin(theta) < 0, the second damps it by \
             1 - theta cot(theta) > 0 and the third by 1 - theta cot(theta) - theta² / 3 > 0 (theta: the mode's \
             phase over half the separation)."
                .into(),
    ];
    if !fallbacks.is_empty() {
        paragraphs.push(format!(
            "Dense solves that did not converge, whose cells hold the power iteration's rate over t = \
             {FALLBACK_SPANS} instead: {}.",
            fallbacks.join("; ")
        ));
    }
    Section {
        heading: "Linear stability audit (2D and 3D)".into(),
        paragraphs,
        figures: audit.first().map(growth_figure).into_iter().collect(),
        tables,
    }
}

/// Growth rate against jitter, one curve per reading, from the first table.
fn growth_figure(table: &AuditTable) -> Figure {
    let series = table
        .rows
        .iter()
        .map(|(reading, rates)| Series {
            label: reading.label(),
            points: table
                .jitters
                .iter()
                .copied()
                .zip(rates.iter().map(|r| r.max(1e-12)))
                .collect(),
            style: if reading.damping > 0.0 {
                Style::DashedLine
            } else {
                Style::LineMarkers
            },
        })
        .collect();
    Figure {
        name: "growth-rates".into(),
        caption: format!(
            "Largest growth rate against the jitter amplitude (floored at 1e-12 for the log axis), {}; dashed: with \
             jump damping.",
            table.title
        ),
        plot: Plot::Lines(LinePlot {
            title: "stability audit".into(),
            x_label: "jitter amplitude / dx".into(),
            y_label: "largest Re(lambda)".into(),
            log_x: false,
            log_y: true,
            series,
            slope_triangles: Vec::new(),
        }),
    }
}
