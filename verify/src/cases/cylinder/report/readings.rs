//! Section "Which reading reproduces the paper" (issue 22): every reading
//! run, finished or not, beside the paper's Table 1 (Re = 40) or Table 2
//! (the shedding cases), the default readings marked.

use crate::cases::cylinder::analysis::shedding;
use crate::cases::cylinder::plan::Plan;
use crate::cases::cylinder::readings::Reading;
use crate::cases::cylinder::reference::{
    paper_row, paper_shedding, reference_rows, TABLE1, TABLE2,
};
use crate::cases::cylinder::run::{Failure, Run};
use crate::cases::cylinder::Cylinder;
use crate::harness::{Cell, Section, Table};
use std::f64::consts::PI;

/// The section of the finished `runs` and the `failures` of `case` as `plan`.
pub fn section(
    case: &Cylinder,
    plan: &Plan,
    (runs, failures): (&[Run], &[Failure]),
) -> anyhow::Result<Section> {
    let (columns, paper) = if case.steady() {
        let p = paper_row(&reference_rows(TABLE1)?)?;
        (["C_D", "C_p(pi)"], [p.cd, p.cp_front])
    } else {
        let (cd, st) = paper_shedding(&reference_rows(TABLE2)?, case.re)?;
        (["mean C_D", "St"], [cd, st])
    };
    let mut rows = Vec::new();
    for &reading in &plan.readings {
        let mut row = vec![
            Cell::Text(reading.short_name()),
            Cell::Text(if plan.is_default(reading) { "yes" } else { "" }.into()),
        ];
        if let Some(r) = runs.iter().find(|r| r.reading == reading) {
            row.push(Cell::Text(format!("ran {} steps", r.steps)));
            for (value, expected) in measured(case, r).into_iter().zip(paper) {
                row.extend([
                    Cell::Fixed(value, 4),
                    Cell::Fixed(100.0 * (value / expected - 1.0), 1),
                ]);
            }
        } else if let Some(f) = failures.iter().find(|f| f.reading == reading) {
            row.push(Cell::Text(failed(case, f)));
            row.extend((0..4).map(|_| Cell::Text("-".into())));
        }
        rows.push(row);
    }
    let mut header = vec!["reading".to_string(), "default".into(), "outcome".into()];
    for c in columns {
        header.extend([c.to_string(), format!("{c} error %")]);
    }
    Ok(Section {
        heading: "Which reading reproduces the paper".into(),
        paragraphs: vec![intro(plan, columns, paper)],
        tables: vec![Table {
            name: "readings".into(),
            caption: format!(
                "Every reading of this run beside the paper's {} = {:.4} and {} = {:.4}; the gates hold the default readings.",
                columns[0], paper[0], columns[1], paper[1]
            ),
            columns: header,
            rows,
        }],
        figures: Vec::new(),
    })
}

/// The run's numbers of the paper's table: C_D and C_p(pi) at Re = 40,
/// mean C_D and St when shedding (NaN without a shedding period).
fn measured(case: &Cylinder, r: &Run) -> [f64; 2] {
    if case.steady() {
        [r.final_coefficients.cd(), r.cp_at(PI)]
    } else {
        shedding(&r.history).map_or([f64::NAN; 2], |s| [s.mean_cd, s.strouhal])
    }
}

/// What the rows are: the paper's scheme at k = 2 and 3, one fix at a time
/// (the ablation) and the fixes.
fn intro(plan: &Plan, columns: [&str; 2], paper: [f64; 2]) -> String {
    format!(
        "Each reading is the paper's scheme (`paper`: symmetric area, the fits' face gradient, the Rusanov flux, \
         no jump damping, odd no-slip ghosts) at basis degree k with the fixes named after it on; `fixes` is the \
         strong area, the corrected face gradient, jump damping ({}) and the Taylor ghosts. The default readings \
         ({}) are held to the paper's {} = {} and {} = {}; the others are reported. A run that went non-physical \
         says after how many steps.",
        damping(plan),
        names(&plan.defaults),
        columns[0],
        paper[0],
        columns[1],
        paper[1]
    )
}

/// `alpha 0.5, midpoint residual at k = 2; 0.1, hermite residual at k = 3`:
/// the jump damping of each degree run.
fn damping(plan: &Plan) -> String {
    let mut degrees: Vec<usize> = plan.readings.iter().map(|r| r.degree).collect();
    degrees.sort_unstable();
    degrees.dedup();
    let parts: Vec<String> = degrees
        .iter()
        .map(|&k| {
            let (alpha, residual) = plan.damping(k);
            format!("alpha {alpha}, {} residual at k = {k}", residual.name())
        })
        .collect();
    parts.join("; ")
}

/// `non-physical after N local steps` (steady) or `at t U/D = ..`.
fn failed(case: &Cylinder, f: &Failure) -> String {
    if case.steady() {
        format!("non-physical after {} local steps", f.steps)
    } else {
        format!("non-physical at t U/D = {:.2}", f.time)
    }
}

/// The names of `readings`, joined.
fn names(readings: &[Reading]) -> String {
    let names: Vec<String> = readings.iter().map(|r| r.short_name()).collect();
    names.join(", ")
}
