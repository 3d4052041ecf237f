//! Case `clouds` (beyond the paper, DESIGN.md 2.2b): the isentropic vortex on
//! clouds that are not lattices (jittered by +-0.25, 0.35, 0.5 dx, and a
//! relaxed random cloud), the linear stability audit of every area form with
//! and without jump damping, conservation, and Lagrangian particles without
//! shifting.

mod audit;
mod gates;
mod plan;
mod report;
mod run;

use super::common::{self, Scheme};
use crate::drive::loop_parameters;
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use audit::stability_audit;
use plan::{levels, SIGMA};
use sphmls::AreaForm;

/// The isentropic vortex on irregular clouds.
pub struct Clouds;

impl Case for Clouds {
    fn name(&self) -> &'static str {
        "clouds"
    }

    fn title(&self) -> &'static str {
        "Irregular clouds: stability, accuracy and conservation off the lattice"
    }

    fn paper_section(&self) -> &'static str {
        "beyond the paper (DESIGN.md 2.2b)"
    }

    fn describe_size(&self, size: Size) -> String {
        let l: Vec<String> = levels(size).iter().map(|n| format!("{n}²")).collect();
        format!(
            "convected vortex, N = {}, on a lattice, clouds jittered by +-0.25/0.35/0.5 dx and a relaxed random cloud; stability audit in 2D (12²) and 3D (7³, 8³)",
            l.join(", ")
        )
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = vec![common::sigma(SIGMA), common::degree()];
        p.extend(loop_parameters());
        p
    }

    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        Scheme::new(ctx, SIGMA).check_neighbours()
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let scheme = Scheme::new(ctx, SIGMA);
        let levels = levels(ctx.size);
        let runs = plan::runs(&levels);
        let results = runs
            .iter()
            .map(|&(reading, kind, n, lag)| {
                Ok((
                    (reading, kind, n, lag),
                    run::run_one(ctx, &scheme, reading, kind, n, lag)?,
                ))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let base = scheme.options(AreaForm::Symmetric);
        let audit = stability_audit(ctx.size, &base, scheme.sigma)?;
        Ok(report::report(&levels, &results, &audit, &scheme))
    }
}
