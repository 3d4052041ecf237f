//! Case `hit` (Section 4.6, Figs. 19-21): the decay of compressible
//! isotropic turbulence in the periodic cube [0, 2 pi)³, Eulerian, from a
//! seeded random field with `E(k) ~ k^4 exp(-2 (k / k0)^2)` (eq. 30),
//! k0 = 4, M_t0 = 0.4 (eq. 27), dilatational energy fraction 0.2, the
//! density and temperature fluctuations of eq. (31), and the viscosity that
//! gives Re_lambda0 = 2157 (eq. 28); under the readings of issue 22.

mod gates;
mod plan;
mod report;
mod run;
mod setup;

use crate::cases::params;
use crate::drive::loop_parameters;
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use plan::Plan;
use setup::K0;

/// Decaying isotropic turbulence of the paper.
pub struct Hit;

/// Thread-seconds per particle step of [`Plan::work`], measured on the
/// small size's two k = 2 readings (29.7 s on 2 threads on this 2-core machine).
const THREAD_SECONDS_PER_WORK: f64 = 59.4 / (2.0 * 4096.0 * 125.0);

impl Case for Hit {
    fn name(&self) -> &'static str {
        "hit"
    }

    fn title(&self) -> &'static str {
        "Decay of compressible isotropic turbulence"
    }

    fn paper_section(&self) -> &'static str {
        "Section 4.6, Figs. 19-21"
    }

    fn describe_size(&self, size: Size) -> String {
        let (levels, t_end_tau, quick_steps) = plan::size_plan(size);
        let l: Vec<String> = levels.iter().map(|n| format!("{n}³")).collect();
        let span = match quick_steps {
            Some(s) => format!("{s} steps"),
            None => format!("t/tau = 0..{t_end_tau}"),
        };
        let readings: Vec<String> = plan::size_readings(size)
            .iter()
            .map(|r| r.short_name())
            .collect();
        format!(
            "N = {}, {span}; readings {}{}",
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
        if let Some(n) = ctx.get(&params::N).filter(|&n| n / 2 <= K0 as i64) {
            anyhow::bail!(
                "n = {n} leaves no wavenumber shell k0 <= k < n/2 (k0 = {K0}) for the spectrum \
                 gates; use n >= {}",
                2 * K0 as i64 + 2
            );
        }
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
        let runs = plan
            .variants()
            .into_iter()
            .map(|v| run::run_one(v, &plan, ctx))
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(CaseReport {
            setup: report::setup(&plan, &runs, ctx.ranks.as_ref().map(|r| r.size())),
            choices: report::choices(),
            sections: vec![
                report::readings_section(&plan, &runs),
                report::initial_section(&runs),
                report::runs_section(&runs, ctx.threads),
                report::histories_section(ctx, &runs),
                report::spectrum_section(&runs),
            ],
            gates: gates::gates(&plan, &runs),
        })
    }
}
