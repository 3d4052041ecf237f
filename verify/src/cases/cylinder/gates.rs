//! Every criterion of cylinder-40, cylinder-100 and cylinder-185, on one
//! page, in the order the report lists them:
//!
//! - every finished run: C_D is finite and at least [`MIN_CD`];
//! - every default reading: it ran to its end (a non-physical state fails
//!   it; the other readings' failures are reported, not gated);
//! - Re = 40, every finished run: the mirror asymmetry of the fluid about
//!   y = 0 is at most [`MAX_ASYMMETRY`] (the cloud and the start are
//!   symmetric);
//! - Re = 40 at the paper's resolution ([`paper_scale`]), the default
//!   readings: C_D within [`CD_RELATIVE`] and C_p(pi) within
//!   [`CP_FRONT_RELATIVE`] of the paper's Table 1;
//! - Re = 100 and 185 at the paper's resolution, the default reading of the
//!   [`GATED_FLUX`] only (DESIGN.md 2.2a): mean C_D and the Strouhal number
//!   within [`SHEDDING_RELATIVE`] of the paper's Table 2. A run that does
//!   not shed reads NaN there, which fails both.
//!
//! The expected values are the paper's rows of `reference-data/`
//! ([`super::reference`]).

use super::analysis::shedding;
use super::plan::Plan;
use super::reference::{paper_row, paper_shedding, reference_rows, TABLE1, TABLE2};
use super::run::{Failure, Run};
use super::Cylinder;
use crate::harness::{Criterion, Gate};
use sphmls::RiemannSolver;
use std::f64::consts::PI;

/// Points around from which the runs are held to the paper's numbers: the
/// paper's 120.
pub const PAPER_N_THETA: usize = 120;
/// Mach number up to which the runs are held to the paper's numbers: the
/// paper's 0.1.
pub const PAPER_MACH: f64 = 0.1;
/// Least final C_D of every run.
const MIN_CD: f64 = 0.0;
/// Largest mirror asymmetry about y = 0 of a steady run, relative to the
/// free stream.
const MAX_ASYMMETRY: f64 = 1e-8;
/// Relative tolerance of C_D against Table 1.
const CD_RELATIVE: f64 = 0.03;
/// Relative tolerance of C_p(pi) against Table 1.
const CP_FRONT_RELATIVE: f64 = 0.05;
/// Relative tolerance of mean C_D and St against Table 2.
const SHEDDING_RELATIVE: f64 = 0.03;
/// The flux held to Table 2; the Rusanov run is reported beside it.
pub const GATED_FLUX: RiemannSolver = RiemannSolver::RusanovLowMach;

/// Whether `plan` runs at the paper's resolution and Mach number, where the
/// runs are held to its tables.
pub fn paper_scale(plan: &Plan) -> bool {
    plan.n_theta >= PAPER_N_THETA && plan.mach <= PAPER_MACH
}

/// The gates of the finished `runs` and the `failures` of `case` as `plan`.
pub fn gates(
    case: &Cylinder,
    plan: &Plan,
    (runs, failures): (&[Run], &[Failure]),
) -> anyhow::Result<Vec<Gate>> {
    let mut gates: Vec<Gate> = runs
        .iter()
        .map(|r| {
            Gate::new(
                format!("{}: drag coefficient is finite and positive", r.label()),
                r.final_coefficients.cd(),
                Criterion::AtLeast(MIN_CD),
            )
        })
        .collect();
    gates.extend(
        failures
            .iter()
            .filter(|f| plan.is_default(f.reading))
            .map(|f| {
                Gate::new(
                    format!(
                        "{}: share of the run before a non-physical state",
                        f.reading.short_name()
                    ),
                    f.completed,
                    Criterion::AtLeast(1.0),
                )
            }),
    );
    if case.steady() {
        gates.extend(steady_gates(plan, runs)?);
    } else {
        gates.extend(shedding_gates(case, plan, runs)?);
    }
    Ok(gates)
}

/// Re = 40: the symmetry of every run, and Table 1 at the paper's scale for
/// the default readings.
fn steady_gates(plan: &Plan, runs: &[Run]) -> anyhow::Result<Vec<Gate>> {
    let paper = paper_row(&reference_rows(TABLE1)?)?;
    let mut gates = Vec::new();
    for r in runs {
        let label = r.label();
        gates.push(Gate::new(
            format!("{label}: mirror asymmetry about y = 0"),
            r.asymmetry,
            Criterion::AtMost(MAX_ASYMMETRY),
        ));
        if paper_scale(plan) && plan.is_default(r.reading) {
            gates.push(Gate::new(
                format!("{label}: C_D against the paper's {:.3}", paper.cd),
                r.final_coefficients.cd(),
                Criterion::WithinRelative {
                    expected: paper.cd,
                    relative: CD_RELATIVE,
                },
            ));
            gates.push(Gate::new(
                format!("{label}: C_p(pi) against the paper's {:.3}", paper.cp_front),
                r.cp_at(PI),
                Criterion::WithinRelative {
                    expected: paper.cp_front,
                    relative: CP_FRONT_RELATIVE,
                },
            ));
        }
    }
    Ok(gates)
}

/// Re = 100 and 185: Table 2 for the default reading of the [`GATED_FLUX`]
/// at the paper's scale.
fn shedding_gates(case: &Cylinder, plan: &Plan, runs: &[Run]) -> anyhow::Result<Vec<Gate>> {
    if !paper_scale(plan) {
        return Ok(Vec::new());
    }
    let (cd, st) = paper_shedding(&reference_rows(TABLE2)?, case.re)?;
    let mut gates = Vec::new();
    for r in runs.iter().filter(|r| is_gated_shedding(plan, r)) {
        // A run that does not shed reads NaN, which fails its gates.
        let (mean_cd, strouhal) =
            shedding(&r.history).map_or((f64::NAN, f64::NAN), |s| (s.mean_cd, s.strouhal));
        for (name, measured, expected) in
            [("mean C_D", mean_cd, cd), ("Strouhal number", strouhal, st)]
        {
            gates.push(Gate::new(
                format!("{}: {name}", r.label()),
                measured,
                Criterion::WithinRelative {
                    expected,
                    relative: SHEDDING_RELATIVE,
                },
            ));
        }
    }
    Ok(gates)
}

/// Whether the shedding run `r` is held to Table 2: a default reading of the
/// [`GATED_FLUX`].
pub fn is_gated_shedding(plan: &Plan, r: &Run) -> bool {
    plan.is_default(r.reading) && r.reading.riemann() == GATED_FLUX
}

#[cfg(test)]
mod tests {
    use super::super::analysis::tests::signal;
    use super::super::analysis::Coefficients;
    use super::super::plan::{default_readings, PAPER_OUTER_RADIUS, SIGMA, UNSTEADY_CFL};
    use super::super::readings::{Fix, Fixes, Reading};
    use super::super::report::shedding;
    use super::*;
    use crate::cases::common::Scheme;
    use crate::harness::Size;
    use sphmls::forces::WallFit;

    /// The default reading of `riemann`.
    fn default_of(riemann: RiemannSolver) -> Reading {
        let low_mach = riemann == RiemannSolver::RusanovLowMach;
        Reading::new(2, Fixes::FIXES.set(Fix::LowMach, low_mach))
    }

    /// A paper-size run of `reading` with the force `history`.
    fn shedding_run(reading: Reading, history: Vec<(f64, Coefficients)>) -> Run {
        Run {
            reading,
            final_coefficients: history.last().map_or(Coefficients::default(), |h| h.1),
            history,
            residual: Vec::new(),
            cp: Vec::new(),
            other_fit: None,
            stagnation_line: Vec::new(),
            asymmetry: 0.0,
            steps: 0,
            wall: 0.0,
            speed: Vec::new(),
            vorticity: Vec::new(),
            particles: 10800,
            ghosts: 0,
        }
    }

    fn paper_plan() -> Plan {
        Plan {
            n_theta: 120,
            outer_radius: PAPER_OUTER_RADIUS,
            n_rings: None,
            mach: 0.1,
            steps: 0,
            t_end: 100.0,
            jump_damping: None,
            jump_residual: None,
            wall_fit: WallFit::Ghosts,
            cfl: UNSTEADY_CFL,
            readings: default_readings(Size::Paper, false),
            defaults: default_readings(Size::Paper, false),
            sigma: None,
            scheme: Scheme::defaults(SIGMA),
        }
    }

    #[test]
    fn shedding_gates_hold_the_low_mach_flux_and_fail_a_wake_that_does_not_shed() {
        let case = Cylinder { re: 100.0 };
        let gates_and_text = |runs: &[Run]| {
            let plan = paper_plan();
            let gates = shedding_gates(&case, &plan, runs).unwrap();
            let section = shedding::section(&case, &plan, runs).unwrap();
            (gates, section.paragraphs.join(" "))
        };
        // The Rusanov flux sheds 20 % slow: reported, not gated.
        let (shed, text) = gates_and_text(&[
            shedding_run(default_of(RiemannSolver::Rusanov), signal(0.1336, |_| 0.2)),
            shedding_run(
                default_of(RiemannSolver::RusanovLowMach),
                signal(0.165, |_| 0.3),
            ),
        ]);
        assert_eq!(shed.len(), 2, "{shed:?}");
        assert!(
            shed.iter()
                .all(|g| g.passed() && g.name.starts_with("k = 2 fixes+low-mach")),
            "{shed:?}"
        );
        assert!(
            text.contains("k = 2 fixes, not gated") && text.contains("St -19.2 %"),
            "{text}"
        );
        // A low-Mach wake that does not shed fails both gates; a Rusanov
        // one is reported without a NaN deviation.
        let (steady, text) = gates_and_text(&[
            shedding_run(default_of(RiemannSolver::Rusanov), signal(0.165, |_| 0.001)),
            shedding_run(
                default_of(RiemannSolver::RusanovLowMach),
                signal(0.165, |_| 0.001),
            ),
        ]);
        assert_eq!(steady.len(), 2, "{steady:?}");
        assert!(steady.iter().all(|g| !g.passed()), "{steady:?}");
        assert!(
            text.contains("no shedding period") && !text.contains("NaN"),
            "{text}"
        );
    }
}
