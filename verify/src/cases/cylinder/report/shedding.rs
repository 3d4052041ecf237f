//! The section of cylinder-100 and cylinder-185: the shedding statistics
//! beside the paper's Table 2, the C_D and C_L histories (Fig. 17) and the
//! vorticity (Fig. 18).

use crate::cases::cylinder::analysis::{shedding, Coefficients, Shedding};
use crate::cases::cylinder::gates::{is_gated_shedding, paper_scale};
use crate::cases::cylinder::plan::Plan;
use crate::cases::cylinder::reference::{
    cell, paper_shedding, reference_rows, table2_column, TABLE2,
};
use crate::cases::cylinder::run::Run;
use crate::cases::cylinder::Cylinder;
use crate::harness::{Cell, FieldPlot, Figure, LinePlot, Plot, Section, Series, Style, Table};
use sphmls::RiemannSolver;

/// Section "Table 2, forces and wake (Figs. 17-18)" of the runs `runs` of
/// `case` as `plan`.
pub fn section(case: &Cylinder, plan: &Plan, runs: &[Run]) -> anyhow::Result<Section> {
    let table2 = reference_rows(TABLE2)?;
    let mut rows = Vec::new();
    let mut parts = Vec::new();
    for r in runs {
        let s = shedding(&r.history);
        parts.push(statistics(plan, r, s.as_ref()));
        let mut row = vec![Cell::Text(format!(
            "this run, {} around, Mach {}, {}",
            plan.n_theta,
            plan.mach,
            r.label()
        ))];
        row.extend(match &s {
            Some(s) => vec![
                Cell::Fixed(s.mean_cd, 4),
                Cell::Fixed(s.cl_amplitude, 4),
                Cell::Fixed(s.cl_rms, 4),
                Cell::Fixed(s.strouhal, 4),
            ],
            None => vec![Cell::Text("-".into()); 4],
        });
        rows.push(row);
        // A run that does not shed says so in its statistics.
        if let Some(s) = s
            .as_ref()
            .filter(|_| paper_scale(plan) && !is_gated_shedding(plan, r))
        {
            parts.push(not_gated(plan, r, s, paper_shedding(&table2, case.re)?));
        }
    }
    rows.extend(paper_rows(&table2, table2_column(case.re)));
    let shown = super::shown(plan, runs);
    Ok(Section {
        heading: "Table 2, forces and wake (Figs. 17-18)".into(),
        paragraphs: vec![parts.join(". ") + "."],
        tables: vec![Table {
            name: "table2".into(),
            caption: format!(
                "Mean C_D, C_L amplitude and rms, Strouhal number at Re = {} beside the paper's Table 2.",
                case.re
            ),
            columns: ["method", "mean C_D", "C_L amplitude", "C_L rms", "St"]
                .map(String::from)
                .to_vec(),
            rows,
        }],
        figures: vec![
            history_figure(case, runs, Coefficients::cd, "C_D"),
            history_figure(case, runs, |c| c.cl, "C_L"),
            vorticity_figure(case, shown),
        ],
    })
}

/// The shedding statistics `s` of run `r`, or that it did not shed.
fn statistics(plan: &Plan, r: &Run, s: Option<&Shedding>) -> String {
    match s {
        Some(s) => format!(
            "{}: {} periods in t U/D = [{:.1}, {:.1}], mean C_D = {:.4} (pressure {:.4}, viscous {:.4}), C_L +-{:.4} (rms {:.4}), St = {:.4}; C_L amplitude of the first and last period {:.4} and {:.4} ({})",
            r.label(),
            s.periods,
            s.window.0,
            s.window.1,
            s.mean_cd,
            s.mean_cd - s.mean_cd_viscous,
            s.mean_cd_viscous,
            s.cl_amplitude,
            s.cl_rms,
            s.strouhal,
            s.period_amplitudes.0,
            s.period_amplitudes.1,
            if s.saturated() {
                "saturated: within 5 %"
            } else {
                "not saturated: the statistics are of the growing transient"
            }
        ),
        None => format!(
            "{}: no shedding period by t U/D = {} (final C_D = {:.4}, C_L = {:.2e})",
            r.label(),
            plan.t_end,
            r.final_coefficients.cd(),
            r.final_coefficients.cl
        ),
    }
}

/// How far a shedding run that is not gated lies from the paper's mean C_D
/// and St, `(cd, st)`.
fn not_gated(plan: &Plan, r: &Run, s: &Shedding, (cd, st): (f64, f64)) -> String {
    let rusanov = if r.reading.riemann() == RiemannSolver::Rusanov {
        format!(
            "; the Rusanov dissipation, scaled by the sound speed, damps the wake at Mach {}",
            plan.mach
        )
    } else {
        String::new()
    };
    format!(
        "{}, not gated (DESIGN.md 2.2a; the gates hold the default reading of the low-Mach flux): mean C_D \
         {:+.1} % and St {:+.1} % from the paper's {cd} and {st}{rusanov}",
        r.label(),
        100.0 * (s.mean_cd / cd - 1.0),
        100.0 * (s.strouhal / st - 1.0),
    )
}

/// The rows of Table 2 at the Reynolds number whose mean C_D is column
/// `col`: Re = 100 gives the amplitude, Re = 185 the rms.
fn paper_rows(table2: &[Vec<String>], col: usize) -> Vec<Vec<Cell>> {
    table2
        .iter()
        .map(|row| {
            let v = |k: usize| row.get(k).map_or(Cell::Text("-".into()), |s| cell(s));
            let (amp, rms) = if col == 1 {
                (v(2), Cell::Text("-".into()))
            } else {
                (Cell::Text("-".into()), v(col + 1))
            };
            vec![v(0), v(col), amp, rms, v(col + 2)]
        })
        .collect()
}

/// Fig. 17: the coefficient `f`, called `name`, of every run against t U/D.
fn history_figure(
    case: &Cylinder,
    runs: &[Run],
    f: fn(&Coefficients) -> f64,
    name: &str,
) -> Figure {
    Figure {
        name: format!("fig17-{}", name.to_lowercase().replace('_', "")),
        caption: format!("{name} against t U/D."),
        plot: Plot::Lines(LinePlot {
            title: format!("{name}, Re = {}", case.re),
            x_label: "t U / D".into(),
            y_label: name.into(),
            log_x: false,
            log_y: false,
            series: runs
                .iter()
                .map(|r| Series {
                    label: r.label(),
                    points: r.history.iter().map(|(t, c)| (*t, f(c))).collect(),
                    style: Style::Line,
                })
                .collect(),
            slope_triangles: Vec::new(),
        }),
    }
}

/// Fig. 18: the vorticity of run `r` at its end.
fn vorticity_figure(case: &Cylinder, r: &Run) -> Figure {
    Figure {
        name: "fig18-vorticity".into(),
        caption: format!("Vorticity omega D/U at the end of the run ({}).", r.label()),
        plot: Plot::Field(FieldPlot {
            title: format!("vorticity, Re = {}", case.re),
            value_label: "omega D/U".into(),
            points: r
                .vorticity
                .iter()
                .copied()
                .filter(|p| p.0 > -2.0 && p.0 < 10.0 && p.1.abs() < 3.0)
                .map(|(x, y, w)| (x, y, w.clamp(-5.0, 5.0)))
                .collect(),
            bounds: (-2.0, 10.0, -3.0, 3.0),
        }),
    }
}
