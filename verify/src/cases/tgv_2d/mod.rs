//! Case `tgv-2d` (Section 4.3, Figs. 12-13): the viscous Taylor-Green vortex
//! at Re = 100, Eulerian and Lagrangian with particle shifting, under the
//! readings of the paper's scheme that issue 22 compares: k = 2 and k = 3,
//! each as the paper states it and with one fix at a time.

mod gates;
mod plan;
mod report;
mod run;
mod setup;

use crate::drive::loop_parameters;
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use plan::{size_plan, Plan};

/// The 2D Taylor-Green vortex of the paper.
pub struct TaylorGreen2d;

impl Case for TaylorGreen2d {
    fn name(&self) -> &'static str {
        "tgv-2d"
    }

    fn title(&self) -> &'static str {
        "2D viscous Taylor-Green vortex, Re = 100"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.3, Figs. 12-13"
    }

    fn describe_size(&self, size: Size) -> String {
        let (levels, t_end) = size_plan(size);
        let l: Vec<String> = levels.iter().map(|n| format!("{n}²")).collect();
        let readings: Vec<String> = plan::size_readings(size)
            .iter()
            .map(|r| r.short_name())
            .collect();
        format!(
            "N = {}, t = 0..{t_end}; Eulerian and Lagrangian+shifting; readings {}",
            l.join(", "),
            readings.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = plan::parameters();
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        let plan = Plan::new(ctx);
        plan.variants()
            .iter()
            .try_for_each(|v| plan.scheme(v).check_neighbours())
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let plan = Plan::new(ctx);
        // Steps are set by the sound speed U / Mach: dt ~ CFL dx Mach / U.
        // Thread-seconds per particle step at sigma 1.5: Eulerian ~1.5e-5,
        // Lagrangian+shifting ~5e-5; the cost grows with the neighbours, sigma².
        let steps: f64 = plan
            .levels
            .iter()
            .map(|&n| (n as f64).powi(3) * plan.t_end * (1.0 + plan.mach) / (plan.cfl * plan.mach))
            .sum();
        let cost: f64 = plan
            .variants()
            .iter()
            .map(|v| {
                let sigma = plan.scheme(v).sigma;
                (if v.lagrangian { 5e-5 } else { 1.5e-5 }) * (sigma / plan::SIGMA).powi(2)
            })
            .sum();
        Some(steps * cost / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = Plan::new(ctx);
        let mut runs = Vec::new();
        for v in plan.variants() {
            let r = plan
                .levels
                .iter()
                .map(|&n| run::run_one(v, n, &plan, ctx))
                .collect::<anyhow::Result<Vec<_>>>()?;
            runs.push((v, v.label(&plan)?, r));
        }
        let gates = gates::gates(&plan, ctx.size, &runs);
        let runs = report::Runs { plan: &plan, runs };
        Ok(CaseReport {
            setup: report::setup(&runs)?,
            choices: report::choices(&plan),
            sections: vec![
                report::readings_section(&runs)?,
                report::errors_section(&runs),
                report::convergence_section(&runs),
                report::maps_section(&runs),
            ],
            gates,
        })
    }
}
