//! Case `mls-1d` (Section 4.1, Figs. 5-8): accuracy of the MLS reconstruction
//! of `u = sin(2 pi x)` on [0, 4], its sigma sweep and neighbour counts.

mod gates;
mod plan;
mod report;
mod run;

pub(super) use plan::{study_configs, study_parameters};
pub(super) use report::drop_empty_comparison;

use super::mls_accuracy::{report_study, study};
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use plan::{
    levels, midpoint_quantities, particle_quantities, spacing, sweep_step, threshold_seeds,
    SMALL_SECONDS_2_THREADS, SWEEP_N,
};

/// The 1D MLS accuracy test of the paper.
pub struct Mls1d;

impl Case for Mls1d {
    fn name(&self) -> &'static str {
        "mls-1d"
    }

    fn title(&self) -> &'static str {
        "MLS reconstruction accuracy in 1D"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.1, Figs. 5-8"
    }

    fn describe_size(&self, size: Size) -> String {
        let l = levels(size);
        format!(
            "N = {:?}, bases k = 2, 3, sigma 1.5 and 2.0, uniform and random; sigma sweep [1, 3] step {} at N = {SWEEP_N}; threshold over {} seeds",
            l,
            sweep_step(size),
            threshold_seeds(size)
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        study_parameters()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        // The smallest-sigma search over random clouds takes most of the time.
        let scale = threshold_seeds(ctx.size) as f64 / threshold_seeds(Size::Small) as f64;
        Some(SMALL_SECONDS_2_THREADS * 2.0 * scale / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let levels = levels(ctx.size);
        let (degrees, sigmas) = study_configs(ctx);
        let curves = study::<1>(
            &levels,
            &degrees,
            &sigmas,
            &midpoint_quantities(),
            &particle_quantities(),
        )?;
        let mut sections = report_study(&curves, &levels, spacing, gates::ORDER_MARGIN);
        report::drop_empty_comparison(&mut sections, &sigmas);
        let sweep = run::sigma_sweep(ctx.size)?;
        sections.push(report::sweep_section(ctx.size, &sweep));
        Ok(CaseReport {
            setup: report::setup(&levels),
            choices: report::choices(),
            sections,
            gates: gates::gates(&curves, &levels, &sweep),
        })
    }
}
