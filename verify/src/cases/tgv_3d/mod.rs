//! Case `tgv-3d` (Section 4.7, Figs. 22-24): the 3D Taylor-Green vortex in
//! the periodic cube [0, 2 pi)³, Eulerian, inviscid (eq. 32) and at
//! Re = 1600 (eq. 33), under the readings of the paper's scheme that issue
//! 22 compares. The Re = 1600 runs are compared with the 512³ spectral DNS.

mod dns;
mod gates;
mod plan;
mod ranked;
mod report;
mod run;
mod setup;

use crate::drive::loop_parameters;
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use plan::Plan;

/// The 3D Taylor-Green vortex of the paper.
pub struct TaylorGreen3d;

/// Thread-seconds per unit of [`Plan::work`], measured on the small size's
/// two k = 2 readings (121 s on 2 threads on this 2-core machine).
const THREAD_SECONDS_PER_WORK: f64 = 242.0 / (4.0 * 65536.0 * 12.5);

impl Case for TaylorGreen3d {
    fn name(&self) -> &'static str {
        "tgv-3d"
    }

    fn title(&self) -> &'static str {
        "3D Taylor-Green vortex, inviscid and Re = 1600"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.7, Figs. 22-24"
    }

    fn describe_size(&self, size: Size) -> String {
        let (levels, t_end, _) = plan::size_plan(size);
        let l: Vec<String> = levels.iter().map(|n| format!("{n}³")).collect();
        let readings: Vec<String> = plan::size_readings(size)
            .iter()
            .map(|r| r.short_name())
            .collect();
        format!(
            "N = {}, t = 0..{t_end}; inviscid and Re = 1600; readings {}{}",
            l.join(", "),
            readings.join(", "),
            if size == Size::Paper {
                " (64³ with --set n=64)"
            } else {
                ""
            }
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = plan::parameters();
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        let plan = Plan::new(ctx);
        plan.readings
            .iter()
            .try_for_each(|&r| plan.scheme(r).check_neighbours_3d())
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        Some(Plan::new(ctx).work() * THREAD_SECONDS_PER_WORK / ctx.threads.max(1) as f64)
    }

    fn estimated_bytes(&self, ctx: &Context) -> Option<f64> {
        let plan = Plan::new(ctx);
        let degree = plan.readings.iter().map(|r| r.degree).max()?;
        let n = self.estimated_particles(ctx)? as f64;
        Some(n * crate::harness::bytes_per_3d_particle(degree))
    }

    fn estimated_particles(&self, ctx: &Context) -> Option<usize> {
        let n = Plan::new(ctx).levels.into_iter().max()?;
        Some(n * n * n)
    }

    fn runs_on_ranks(&self) -> bool {
        true
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = Plan::new(ctx);
        let mut runs = Vec::new();
        for v in plan.variants() {
            for &n in &plan.levels {
                runs.push(run::run_one(v, n, &plan, ctx)?);
            }
        }
        let dns = dns::values()?;
        let series = dns::series(ctx)?;
        Ok(CaseReport {
            setup: report::setup(&plan, &runs, ctx.ranks.as_ref().map(|r| r.size())),
            choices: report::choices(),
            sections: vec![
                report::readings_section(&plan, &runs, &dns),
                report::runs_section(&runs, &plan, ctx.threads),
                report::peak_section(&plan, &runs, &dns),
                report::histories_section(ctx, &runs, series.as_deref()),
                report::q_section(&plan, &runs),
            ],
            gates: gates::gates(&plan, &runs, &dns),
        })
    }
}
