//! The section of cylinder-40: Table 1, the wall C_p (Fig. 16) beside the
//! paper and the digitised curves, both wall fits, the stagnation line, the
//! residual and drag histories, and the speed field (Fig. 15).

use crate::cases::cylinder::analysis::{curve_difference, first_point_excess, nearest_cp};
use crate::cases::cylinder::plan::Plan;
use crate::cases::cylinder::reference::{
    cell, digitised_cp, paper_row, reference_rows, PaperRow, TABLE1,
};
use crate::cases::cylinder::run::Run;
use crate::harness::{
    Cell, Context, FieldPlot, Figure, LinePlot, Plot, Section, Series, Style, Table,
};
use std::f64::consts::PI;

/// Section "Table 1 and C_p (Fig. 16)" of the steady runs `runs` of `plan`.
pub fn section(ctx: &Context, plan: &Plan, runs: &[Run]) -> anyhow::Result<Section> {
    let table1 = reference_rows(TABLE1)?;
    let paper = paper_row(&table1)?;
    let digitised = digitised_cp(ctx, 40.0);
    let note = if digitised.is_empty() {
        "The digitised curves of the reference directory were not found: their comparison is skipped."
    } else {
        "Digitised curves from the reference directory, read at run time."
    };
    let mut tables = vec![table1_table(plan, runs, &table1)];
    tables.extend(difference_table(runs, &digitised));
    tables.push(wall_fit_table(plan, runs));
    Ok(Section {
        heading: "Table 1 and C_p (Fig. 16)".into(),
        paragraphs: vec![summary(runs), note.into(), stagnation_note(runs)],
        tables,
        figures: vec![
            cp_figure(runs, &paper, digitised),
            residual_figure(runs),
            drag_history_figure(runs),
            stagnation_figure(plan, runs),
            speed_figure(super::shown(plan, runs)),
        ],
    })
}

/// The final coefficients and residual of every run.
fn summary(runs: &[Run]) -> String {
    let parts: Vec<String> = runs
        .iter()
        .map(|r| {
            format!(
                "{}: C_D = {:.4} (pressure {:.4}, viscous {:.4}), C_L = {:.2e}, residual {:.1e} after {} steps",
                r.label(),
                r.final_coefficients.cd(),
                r.final_coefficients.cd_pressure,
                r.final_coefficients.cd_viscous,
                r.final_coefficients.cl,
                r.residual.last().map_or(f64::NAN, |p| p.1),
                r.steps
            )
        })
        .collect();
    parts.join(". ") + "."
}

/// Table 1: the runs' C_D, C_p(0) and C_p(pi) above the rows of `table1`.
fn table1_table(plan: &Plan, runs: &[Run], table1: &[Vec<String>]) -> Table {
    let mut rows: Vec<Vec<Cell>> = runs
        .iter()
        .map(|r| {
            vec![
                Cell::Text(format!(
                    "this run, {} around, Mach {}, {}",
                    plan.n_theta,
                    plan.mach,
                    r.label()
                )),
                Cell::Fixed(r.final_coefficients.cd(), 4),
                Cell::Fixed(r.cp_at(0.0), 4),
                Cell::Fixed(r.cp_at(PI), 4),
            ]
        })
        .collect();
    for row in table1 {
        rows.push(row.iter().map(|v| cell(v)).collect());
    }
    Table {
        name: "table1".into(),
        caption: "C_D, C_p(0) (base) and C_p(pi) (front) beside the paper's Table 1.".into(),
        columns: ["method", "C_D", "C_p(0)", "C_p(pi)"]
            .map(String::from)
            .to_vec(),
        rows,
    }
}

/// The runs' C_p(theta) against each digitised curve; `None` without any.
fn difference_table(runs: &[Run], digitised: &[(String, Vec<(f64, f64)>)]) -> Option<Table> {
    let mut rows = Vec::new();
    for (l, pts) in digitised {
        for r in runs {
            if let Some((rms, max, n)) = curve_difference(&r.cp, pts) {
                rows.push(vec![
                    Cell::Text(r.label()),
                    Cell::Text(l.clone()),
                    Cell::Int(n as i64),
                    Cell::Fixed(rms, 4),
                    Cell::Fixed(max, 4),
                ]);
            }
        }
    }
    (!rows.is_empty()).then(|| Table {
        name: "cp-difference".into(),
        caption: "C_p(theta) of each run against the digitised curves, at the curves' points \
                  (the run's wall values interpolated linearly in theta)."
            .into(),
        columns: ["run", "reference", "points", "RMS |dC_p|", "max |dC_p|"]
            .map(String::from)
            .to_vec(),
        rows,
    })
}

/// The forces of every run's final state by the chosen and the other wall fit.
fn wall_fit_table(plan: &Plan, runs: &[Run]) -> Table {
    let mut rows = Vec::new();
    for r in runs {
        let chosen = (plan.wall_fit, &r.final_coefficients, &r.cp[..]);
        let other = r
            .other_fit
            .as_ref()
            .map(|o| (o.fit, &o.coefficients, &o.cp[..]));
        for (fit, c, cp) in std::iter::once(chosen).chain(other) {
            rows.push(vec![
                Cell::Text(r.label()),
                Cell::Text(fit.name().into()),
                Cell::Fixed(c.cd(), 4),
                Cell::Fixed(c.cd_pressure, 4),
                Cell::Fixed(c.cd_viscous, 4),
                Cell::Fixed(nearest_cp(cp, 0.0), 4),
                Cell::Fixed(nearest_cp(cp, PI), 4),
            ]);
        }
    }
    Table {
        name: "wall-fits".into(),
        caption: format!(
            "The forces of each run's final state by both wall fits (the flow is the same; Table 1 and the \
             gates use `{}`).",
            plan.wall_fit.name()
        ),
        columns: [
            "run",
            "wall fit",
            "C_D",
            "pressure",
            "viscous",
            "C_p(0)",
            "C_p(pi)",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    }
}

/// The first-point excess on the stagnation line of every run.
fn stagnation_note(runs: &[Run]) -> String {
    let excess: Vec<String> = runs
        .iter()
        .filter_map(|r| {
            let e = first_point_excess(&r.stagnation_line)?;
            Some(format!("{} {e:+.4}", r.label()))
        })
        .collect();
    format!(
        "Near the front stagnation point (the stagnation-line figure) the first particle off the wall holds a \
         pressure above the straight line through the next two: C_p excess {}. The ghost fit, whose pressure \
         ghosts are even, reads the wall pressure close to that first particle's; the one-sided fit extrapolates \
         the excess to the wall.",
        excess.join(", ")
    )
}

/// A line plot with linear x axes.
fn line_plot(title: &str, x_label: &str, y_label: &str, log_y: bool, series: Vec<Series>) -> Plot {
    Plot::Lines(LinePlot {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        log_x: false,
        log_y,
        series,
        slope_triangles: Vec::new(),
    })
}

/// Fig. 16: the wall C_p of every run, the paper's Table 1 values and the
/// `digitised` curves.
fn cp_figure(runs: &[Run], paper: &PaperRow, digitised: Vec<(String, Vec<(f64, f64)>)>) -> Figure {
    let mut series: Vec<Series> = runs
        .iter()
        .map(|r| Series {
            label: format!("SPH-MLS {}", r.label()),
            points: r.cp.clone(),
            style: Style::LineMarkers,
        })
        .collect();
    series.push(Series {
        label: "paper, Table 1".into(),
        points: vec![(0.0, paper.cp_base), (PI, paper.cp_front)],
        style: Style::Markers,
    });
    for (label, points) in digitised {
        series.push(Series {
            label,
            points,
            style: Style::DashedLine,
        });
    }
    Figure {
        name: "fig16-cp".into(),
        caption: "Wall pressure coefficient against theta from the rear stagnation point.".into(),
        plot: line_plot(
            "C_p at Re = 40",
            "theta (rad, 0 = base)",
            "C_p",
            false,
            series,
        ),
    }
}

/// The density residual of the local steps.
fn residual_figure(runs: &[Run]) -> Figure {
    let series = runs
        .iter()
        .map(|r| Series {
            label: r.label(),
            points: r.residual.clone(),
            style: Style::Line,
        })
        .collect();
    Figure {
        name: "residual".into(),
        caption:
            "Density residual (RMS of d rho/dt over the fluid, relative to the first step) of the \
                  local time steps."
                .into(),
        plot: line_plot("steady-state residual", "step", "residual", true, series),
    }
}

/// C_D over the local steps.
fn drag_history_figure(runs: &[Run]) -> Figure {
    let series = runs
        .iter()
        .map(|r| Series {
            label: r.label(),
            points: r.history.iter().map(|(t, c)| (*t, c.cd())).collect(),
            style: Style::Line,
        })
        .collect();
    Figure {
        name: "drag-history".into(),
        caption: "C_D during the local time steps.".into(),
        plot: line_plot("C_D", "step", "C_D", false, series),
    }
}

/// C_p on the upstream axis, and the wall values of both fits at distance 0.
fn stagnation_figure(plan: &Plan, runs: &[Run]) -> Figure {
    let mut series: Vec<Series> = runs
        .iter()
        .map(|r| Series {
            label: format!("particles, {}", r.label()),
            points: r.stagnation_line.clone(),
            style: Style::LineMarkers,
        })
        .collect();
    for r in runs {
        let wall_values = std::iter::once((plan.wall_fit, r.cp_at(PI)))
            .chain(r.other_fit.as_ref().map(|o| (o.fit, nearest_cp(&o.cp, PI))));
        for (fit, cp) in wall_values {
            series.push(Series {
                label: format!("wall, {} fit, {}", fit.name(), r.label()),
                points: vec![(0.0, cp)],
                style: Style::Markers,
            });
        }
    }
    Figure {
        name: "stagnation-line".into(),
        caption: "C_p of the fluid particles on the upstream axis against their distance from the \
                  wall, and the wall values C_p(pi) of both wall fits (at distance 0)."
            .into(),
        plot: line_plot(
            "C_p on the stagnation line",
            "distance from the wall / D",
            "C_p",
            false,
            series,
        ),
    }
}

/// Fig. 15: the speed field near the body of run `r`.
fn speed_figure(r: &Run) -> Figure {
    Figure {
        name: "fig15-speed".into(),
        caption: format!("Speed |u|/U near the body ({}).", r.label()),
        plot: Plot::Field(FieldPlot {
            title: "|u| / U".into(),
            value_label: "|u|/U".into(),
            points: r
                .speed
                .iter()
                .copied()
                .filter(|p| p.0 > -2.0 && p.0 < 5.0 && p.1.abs() < 2.5)
                .collect(),
            bounds: (-2.0, 5.0, -2.5, 2.5),
        }),
    }
}
