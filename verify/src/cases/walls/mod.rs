//! Case `walls` (issue #5, DESIGN.md 3): the wall verification before the
//! cylinder. Start-up plane Couette flow and body-force-driven Poiseuille flow
//! between no-slip walls against their analytic series, the steady linear
//! Couette profile, and uniform flow along slip walls, all with the mirror
//! (ghost) particles of `sphmls::boundary`.

mod gates;
mod plan;
mod report;
mod run;
mod setup;

use crate::drive::loop_parameters;
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use plan::{levels, Plan, HOLD_N, HOLD_STEPS, SMALL_SECONDS_2_THREADS, SPEED, T_VISC};
use sphmls::boundary::WallKind;
use sphmls::RiemannSolver;

/// Couette and Poiseuille channels and a slip-wall free stream.
pub struct Walls;

impl Case for Walls {
    fn name(&self) -> &'static str {
        "walls"
    }

    fn title(&self) -> &'static str {
        "Walls by mirror particles: Couette, Poiseuille and slip-wall free stream"
    }

    fn paper_section(&self) -> &'static str {
        "beyond the paper (issue #5, DESIGN.md 3), before Sections 4.4-4.5"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| n.to_string()).collect();
        format!(
            "Couette and Poiseuille start-up to nu t/H² = {T_VISC} at {} particles across; \
             steady Couette and slip-wall free stream for {HOLD_STEPS} steps",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = plan::parameters();
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        let plan = Plan::new(ctx);
        // The ghosts must complete every support and the no-slip ghosts' fits
        // be buildable: try the coarsest channel, slip and no-slip walls.
        let n = plan
            .levels
            .iter()
            .copied()
            .chain([plan.hold_n])
            .min()
            .unwrap_or(HOLD_N);
        plan.scheme.check_sigma(|scheme| {
            scheme.lattices_2d()?;
            let plan = Plan {
                scheme: *scheme,
                ..plan.clone()
            };
            let no_slip = WallKind::NoSlip {
                velocity: [0.0; 2],
                ghosts: plan.ghosts,
            };
            let walls = |_| [WallKind::Slip, no_slip];
            setup::channel_sim(&plan, n, RiemannSolver::Rusanov, true, walls, |_| SPEED).map(|_| ())
        })
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let small = Plan::new(&Context {
            overrides: Default::default(),
            size: Size::Small,
            ..ctx.clone()
        });
        let scale = Plan::new(ctx).work() / small.work();
        Some(SMALL_SECONDS_2_THREADS * 2.0 * scale / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = Plan::new(ctx);
        let results = run::run_all(&plan, ctx)?;
        let mut sections: Vec<_> = results
            .flows
            .iter()
            .map(|(flow, variants)| report::flow_section(&plan, *flow, variants))
            .collect();
        sections.push(report::convergence_section(&plan, &results));
        sections.push(report::exact_states_section(&plan, &results));
        Ok(CaseReport {
            setup: report::setup(&plan)?,
            choices: report::choices(&plan),
            sections,
            gates: gates::gates(&plan, &results),
        })
    }
}
