//! Steady viscous flow past a circular cylinder at Re = 20 and Mach 0.2,
//! below the Reynolds numbers of the paper (40, 100, 185), on a cloud read
//! from a point-cloud file: `data/cylinder-o-cloud.csv` holds the positions
//! and volumes of an O-type cloud around the body (radius 0.5) out to
//! radius 8 (`--set cloud=FILE` reads another: CSV `x,y,volume` or a `.vtu`
//! of sphmls, whose particles must lie between the two circles). The body
//! is a no-slip wall, the outer circle a far field holding the free stream
//! (rho = 1, u = (1, 0)); both are mirror-particle walls of the solver.
//! Local time steps (CFL 0.4) march the impulsive start to a steady state,
//! with the scheme of the paper's cylinder-40 case (strong area,
//! corrected face gradient, jump damping 0.5, low-Mach Rusanov flux).
//!
//! Checks: the run stays physical; the drag coefficient lies in a broad
//! band around the measured C_D = 2.05 at Re = 20 (Tritton 1959; Dennis &
//! Chang 1970 give 2.05), [1.6, 3.2], wide for a coarse cloud whose far
//! field is 8 radii away; the lift vanishes by symmetry; and the density
//! residual fell by two orders (600 steps; `--set steps=N` for more).
//!
//! ```sh
//! cargo run --release --example body_from_file -- --set steps=2000 --output-every 1
//! ```

use anyhow::Result;
use sphmls::forces::{circle_points, WallFit, WallSampler};
use sphmls::physics::Viscosity;
use sphmls::{
    AreaForm, Circle, Domain, FaceGradient, Primitive, RiemannSolver, SchemeOptions, Side,
};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use verify::harness::{Criterion, Gate};
use verify::problem::{check, CloudSpec, March, Problem, RunOptions};

/// Body radius, far-field radius, Reynolds and Mach numbers of the flow.
const RADIUS: f64 = 0.5;
const OUTER: f64 = 8.0;
const RE: f64 = 20.0;
const MACH: f64 = 0.2;
/// Wall points of the drag, one per particle around the body of the
/// shipped cloud: a point midway between two particles would take the fit
/// of the first by index and break the flow's symmetry.
const WALL_POINTS: usize = 40;

fn main() -> Result<()> {
    let opts = RunOptions::from_args("body_from_file");
    let default_cloud =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/data/cylinder-o-cloud.csv");
    let cloud: PathBuf = opts.param("cloud", default_cloud)?;
    let steps: usize = opts.param("steps", 600)?;
    let free = Primitive {
        rho: 1.0,
        u: [1.0, 0.0],
        p: 1.0 / (1.4 * MACH * MACH),
    };
    let scheme = SchemeOptions {
        area: AreaForm::Strong,
        face_gradient: FaceGradient::Corrected,
        jump_damping: 0.5,
        riemann: RiemannSolver::RusanovLowMach,
        viscosity: Some(Viscosity::constant(2.0 * RADIUS / RE, 0.72)?),
        ..Default::default()
    };
    // The density residual of each step: RMS of the change of rho.
    let residual = Arc::new(Mutex::new(Vec::new()));
    let (record, mut last) = (residual.clone(), Vec::<f64>::new());
    let body = Circle::new([0.0, 0.0], RADIUS, Side::Outside)?;
    let solution = Problem::new(
        "cylinder-re20",
        Domain::new([-OUTER; 2], [OUTER; 2], [false; 2])?,
    )
    .cloud(CloudSpec::File(cloud))
    .scheme(scheme)
    .initial(move |_| free)
    .no_slip(body)
    .far_field(Circle::new([0.0, 0.0], OUTER, Side::Inside)?, free)
    .march(March::Local(0.4))
    .steps(steps)
    .observe(move |sim| {
        let rho: Vec<f64> = sim.fluid_states().iter().map(|u| u.rho).collect();
        if last.len() == rho.len() {
            let sum: f64 = rho.iter().zip(&last).map(|(a, b)| (a - b).powi(2)).sum();
            record.lock().unwrap().push((sum / rho.len() as f64).sqrt());
        }
        last = rho;
        ControlFlow::Continue(())
    })
    .run(&opts)?;
    let sampler = WallSampler::new(
        &solution.sim,
        circle_points(&body, WALL_POINTS)?,
        WallFit::default(),
    )?;
    let force = sampler.sample(&solution.sim).total();
    let scale = 0.5 * free.rho * free.u[0].powi(2) * 2.0 * RADIUS;
    let (cd, cl) = (force[0] / scale, force[1] / scale);
    let residual = residual.lock().unwrap();
    let fall = residual.last().unwrap_or(&f64::NAN) / residual.first().unwrap_or(&f64::NAN);
    println!(
        "{} particles, {} local steps, {:.2} s: C_D = {cd:.4}, C_L = {cl:.2e}, residual fell to {fall:.2e} of the first",
        solution.sim.n_fluid(),
        solution.sim.steps,
        solution.wall_seconds
    );
    check(&[
        Gate::new(
            "drag coefficient C_D",
            cd,
            Criterion::Within {
                expected: 2.4,
                tolerance: 0.8,
            },
        ),
        Gate::new("|lift coefficient C_L|", cl.abs(), Criterion::AtMost(1e-6)),
        Gate::new(
            "density residual, last over first",
            fall,
            Criterion::AtMost(1e-2),
        ),
    ])
}
