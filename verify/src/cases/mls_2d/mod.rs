//! Case `mls-2d` (Section 4.1, Figs. 9-10): accuracy of the MLS reconstruction
//! of `u = sin(2 pi x) sin(2 pi y)` on [0, 4]², and the 2D neighbour counts.

mod gates;
mod plan;
mod report;

use super::mls_1d::{drop_empty_comparison, study_configs, study_parameters};
use super::mls_accuracy::{report_study, study};
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use plan::{
    levels, midpoint_quantities, particle_quantities, spacing, work, SMALL_SECONDS_2_THREADS,
};

/// The 2D MLS accuracy test of the paper.
pub struct Mls2d;

impl Case for Mls2d {
    fn name(&self) -> &'static str {
        "mls-2d"
    }

    fn title(&self) -> &'static str {
        "MLS reconstruction accuracy in 2D"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.1, Figs. 9-10"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| format!("{n}²")).collect();
        format!(
            "N = {}, bases k = 2, 3, sigma 1.5 and 2.0, uniform and random",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        study_parameters()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let (degrees, sigmas) = study_configs(ctx);
        let scale = work(&levels(ctx.size), &degrees, &sigmas)
            / work(&levels(Size::Small), &[2, 3], &[1.5, 2.0]);
        Some(SMALL_SECONDS_2_THREADS * 2.0 * scale / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let levels = levels(ctx.size);
        let (degrees, sigmas) = study_configs(ctx);
        let curves = study::<2>(
            &levels,
            &degrees,
            &sigmas,
            &midpoint_quantities(),
            &particle_quantities(),
        )?;
        let mut sections = report_study(&curves, &levels, spacing, gates::ORDER_MARGIN);
        drop_empty_comparison(&mut sections, &sigmas);
        sections.push(report::counts_section()?);
        Ok(CaseReport {
            setup: report::setup(&levels),
            choices: report::choices(),
            sections,
            gates: gates::gates(&curves, &levels),
        })
    }
}
