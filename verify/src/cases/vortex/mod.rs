//! Case `vortex` (Section 4.2, Fig. 11): the isentropic vortex, stationary
//! and convected, Eulerian and Lagrangian, on lattices and a jittered cloud.

mod analysis;
mod gates;
mod plan;
mod report;
mod run;
mod setup;

pub(super) use plan::L;
pub(super) use setup::exact;

use crate::drive::loop_parameters;
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use analysis::Results;
use plan::{levels, Plan};

/// The isentropic vortex of the paper.
pub struct Vortex;

impl Case for Vortex {
    fn name(&self) -> &'static str {
        "vortex"
    }

    fn title(&self) -> &'static str {
        "Isentropic vortex, Eulerian and Lagrangian"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.2, Fig. 11"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| format!("{n}²")).collect();
        format!(
            "N = {}; stationary and convected, Eulerian and Lagrangian, symmetric and strong area; jittered Eulerian stationary; t = 5",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = plan::parameters();
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        Plan::new(ctx).scheme.check_neighbours()
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let plan = Plan::new(ctx);
        // Particle steps: N² particles, steps ~ t_end / (CFL dx / (|u| + c)) with
        // |u| + c ~ 3.2 on dx = 10 / N; six Eulerian and four Lagrangian
        // configurations. Measured cost of
        // a particle step, in thread-seconds on the 2-core development machine:
        // Eulerian ~1e-5, Lagrangian (geometry rebuilt every stage) ~4e-5.
        let work: f64 = plan
            .levels
            .iter()
            .map(|&n| {
                let n = n as f64;
                n * n * plan.t_end * 3.2 * n / (plan.cfl * L)
            })
            .sum();
        Some(work * (6.0 * 1e-5 + 4.0 * 4e-5) / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = Plan::new(ctx);
        let mut runs = Vec::new();
        for cfg in plan.configs() {
            let r = plan
                .levels
                .iter()
                .map(|&n| run::run_one(cfg, n, &plan, ctx))
                .collect::<anyhow::Result<Vec<_>>>()?;
            runs.push((cfg, r));
        }
        let results = Results {
            levels: plan.levels.clone(),
            runs,
        };
        Ok(CaseReport {
            setup: report::setup(&plan, &results),
            choices: report::choices(),
            sections: vec![
                report::orders_section(&plan, &results),
                report::jitter_section(&plan, &results),
                report::maps_section(&plan, &results),
                report::conservation_section(&plan, &results),
                report::performance_section(&results, ctx),
            ],
            gates: gates::gates(&plan, ctx.size, &results),
        })
    }
}
