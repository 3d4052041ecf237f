//! Cases `cylinder-40`, `cylinder-100` and `cylinder-185` (Sections 4.4-4.5,
//! Figs. 14-18, Tables 1-2): compressible viscous flow past a circular
//! cylinder of radius R = 0.5 on a polar (O-type) cloud, Eulerian, no-slip
//! adiabatic wall by mirror particles and a free-stream far field on the
//! outer circle (`sphmls::boundary`), forces from `sphmls::forces`.
//! Re = 40 is run to a steady state with local time stepping; Re = 100 and
//! 185 from a perturbed start until the wake sheds. Every run goes through
//! [`crate::drive`]; the clock of a steady run, which its output and
//! checkpoint times count, advances by the smallest local step.
//!
//! Rooms: [`plan`] (sizes, parameters, work), [`setup`] (free stream,
//! scheme, cloud), [`run`] (one run and its checkpointed record),
//! [`analysis`] (what the runs measure), [`reference`] (Tables 1-2, the
//! digitised curves), [`gates`] (every criterion) and [`report`]. The
//! measurements behind the choices are in `NOTES.md` beside this file.

mod analysis;
mod gates;
mod plan;
mod readings;
mod reference;
mod report;
mod run;
mod setup;

use crate::drive::loop_parameters;
use crate::harness::{Case, CaseReport, Context, ParamSpec, Size};
use anyhow::bail;
use plan::{Plan, PARTICLE_STEPS_PER_SECOND_2_THREADS, STEADY_CFL, UNSTEADY_CFL};
use setup::set_up;
use sphmls::forces::{WallFit, WallSampler};

/// One of the three cylinder cases.
pub struct Cylinder {
    re: f64,
}

/// The three registered cases.
pub fn cases() -> [Cylinder; 3] {
    [
        Cylinder { re: 40.0 },
        Cylinder { re: 100.0 },
        Cylinder { re: 185.0 },
    ]
}

impl Cylinder {
    /// Whether the case runs to a steady state (below the onset of shedding).
    fn steady(&self) -> bool {
        self.re < 47.0
    }

    /// The Courant number unless `--set cfl=`: local steps when steady.
    fn default_cfl(&self) -> f64 {
        if self.steady() {
            STEADY_CFL
        } else {
            UNSTEADY_CFL
        }
    }
}

impl Case for Cylinder {
    fn name(&self) -> &'static str {
        match self.re as i64 {
            40 => "cylinder-40",
            100 => "cylinder-100",
            _ => "cylinder-185",
        }
    }

    fn title(&self) -> &'static str {
        match self.re as i64 {
            40 => "Steady flow past a cylinder at Re = 40",
            100 => "Vortex shedding behind a cylinder at Re = 100",
            _ => "Vortex shedding behind a cylinder at Re = 185",
        }
    }

    fn paper_section(&self) -> &'static str {
        if self.steady() {
            "Section 4.4, Figs. 14-16, Table 1"
        } else {
            "Section 4.5, Figs. 17-18, Table 2"
        }
    }

    fn describe_size(&self, size: Size) -> String {
        plan::describe_size(self, size)
    }

    fn parameters(&self) -> Vec<ParamSpec> {
        let mut p = plan::parameters(self);
        p.extend(loop_parameters());
        p
    }

    /// Refuses a sigma too small for a reading's degree on this size's
    /// cloud: the set-up builds the polar cloud, its ghosts, the MLS fits of
    /// all of them, the Taylor terms of the no-slip ghosts and the wall fits
    /// of the forces.
    fn validate(&self, ctx: &Context) -> anyhow::Result<()> {
        let plan = Plan::new(self, ctx);
        for &reading in &plan.readings {
            plan.scheme(reading).check_sigma(|scheme| {
                let plan = Plan {
                    sigma: Some(scheme.sigma),
                    ..plan.clone()
                };
                let (sim, sampler, _) = set_up(self.re, &plan, reading, false)?;
                for fit in [WallFit::Ghosts, WallFit::OneSided] {
                    WallSampler::new(&sim, sampler.points().to_vec(), fit)?;
                }
                Ok(())
            })?;
        }
        Ok(())
    }

    fn estimated_seconds(&self, ctx: &Context) -> Option<f64> {
        let steps = plan::work(self, &Plan::new(self, ctx)).ok()?;
        Some(steps / PARTICLE_STEPS_PER_SECOND_2_THREADS * 2.0 / ctx.threads.max(1) as f64)
    }

    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport> {
        let plan = Plan::new(self, ctx);
        let (mut runs, mut failures) = (Vec::new(), Vec::new());
        for &reading in &plan.readings {
            match run::run_one(self, &plan, reading, ctx)? {
                Ok(run) => runs.push(run),
                Err(failure) => failures.push(failure),
            }
        }
        if runs.is_empty() {
            let why: Vec<String> = failures.iter().map(|f| f.error.clone()).collect();
            bail!("every reading went non-physical: {}", why.join("; "));
        }
        let (sim, _, polar) = set_up(self.re, &plan, runs[0].reading, false)?;
        let cloud = report::cloud_section(&polar, &runs, setup::cloud_points(&sim));
        let case_section = if self.steady() {
            report::steady::section(ctx, &plan, &runs)?
        } else {
            report::shedding::section(self, &plan, &runs)?
        };
        Ok(CaseReport {
            setup: report::setup(self, &plan, &polar, (&runs, &failures))?,
            choices: report::choices(&plan),
            sections: vec![
                report::readings::section(self, &plan, (&runs, &failures))?,
                cloud,
                case_section,
            ],
            gates: gates::gates(self, &plan, (&runs, &failures))?,
        })
    }
}
