//! A problem-description layer: a flow written as a [`Problem`] (domain,
//! cloud, initial state, walls and far fields, scheme, transport, sources,
//! time stepping) and run through the same [`crate::drive::Driver`] as the paper's cases,
//! so it gets progress, `.vtu`/`.pvd` output, checkpoints, `--resume` and a
//! clean stop on Ctrl-C from the command line ([`RunOptions`]).
//!
//! ```no_run
//! use verify::problem::{CloudSpec, Problem, RunOptions};
//! use sphmls::{Domain, Primitive};
//! # fn main() -> anyhow::Result<()> {
//! let opts = RunOptions::from_args("pulse");
//! let n = opts.param("n", 64)?;
//! let solution = Problem::new("pulse", Domain::periodic([0.0; 2], [1.0; 2])?)
//!     .cloud(CloudSpec::Lattice { n: [n, n] })
//!     .initial(|x| Primitive { rho: 1.0, u: [0.1, 0.0], p: 1.0 + 0.01 * (6.3 * x[0]).sin() })
//!     .until(0.5)
//!     .run(&opts)?;
//! println!("mass drift {:e}", solution.mass_drift());
//! # Ok(()) }
//! ```

pub mod cloud_file;
pub mod options;
pub mod riemann;

mod run;

pub use options::RunOptions;
pub use run::{check, Solution};

use crate::drive::End;
use anyhow::{bail, Context as _, Result};
use sphmls::boundary::{NoSlipGhosts, Surface};
use sphmls::parallel::{RankSimulation, Ranks};
use sphmls::time::{body_force, Source};
use sphmls::{
    Cloud, Domain, Point, PolarCloud, Primitive, SchemeOptions, Simulation, State, Transport, Wall,
    WallKind,
};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;

/// Where the particles of a problem come from.
#[derive(Clone, Debug, PartialEq)]
pub enum CloudSpec<const D: usize> {
    /// A cell-centred lattice of `n[d]` particles along axis d ([`Cloud::lattice`]).
    Lattice { n: [usize; D] },
    /// The lattice jittered by `amplitude` spacings, seeded ([`Cloud::jittered`]).
    Jittered {
        n: [usize; D],
        amplitude: f64,
        seed: u64,
    },
    /// Random particles relaxed by `sweeps` repulsion sweeps, a blue-noise
    /// cloud of a periodic box ([`Cloud::relaxed_random`]).
    BlueNoise {
        n: [usize; D],
        sweeps: usize,
        seed: u64,
    },
    /// Positions and volumes read from a CSV or `.vtu` file
    /// ([`cloud_file::read_cloud`]).
    File(PathBuf),
    /// Positions and volumes given in code.
    Points { x: Vec<Point<D>>, volume: Vec<f64> },
}

impl CloudSpec<2> {
    /// The particles of a polar (O-type) cloud around a circular body
    /// ([`PolarCloud::build`]); they fill the box `[-R, R]²` of its outer
    /// radius R, which the problem's domain must hold.
    pub fn polar(polar: &PolarCloud) -> Result<Self> {
        let cloud = polar.build(1.0)?;
        Ok(CloudSpec::Points {
            x: cloud.x,
            volume: cloud.volume,
        })
    }
}

/// How the time steps are sized.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum March {
    /// The global CFL step with this Courant number.
    Cfl(f64),
    /// A fixed step (the run ends after a number of steps, [`Problem::steps`]).
    Fixed(f64),
    /// Local time steps at this Courant number, for steady states (a number
    /// of steps; the clock advances by the smallest particle's step).
    Local(f64),
}

/// What a problem's observer sees after each step: `Break` ends the run
/// there (a steady state reached).
type Observer<const D: usize> = Box<dyn FnMut(&Simulation<D>) -> ControlFlow<()> + Send>;

/// The initial state of a problem.
enum InitialState<const D: usize> {
    /// The state at each position.
    Pointwise(Box<dyn Fn(&Point<D>) -> Primitive<D> + Send + Sync>),
    /// The states of the whole cloud at once, one per particle.
    Field(InitialField<D>),
}

/// The states of a whole cloud, one per particle in the cloud's order.
type InitialField<const D: usize> =
    Box<dyn Fn(&Cloud<D>) -> Result<Vec<Primitive<D>>> + Send + Sync>;

/// A flow to run: build it with the methods below, then [`Problem::run`].
pub struct Problem<const D: usize> {
    name: String,
    domain: Domain<D>,
    cloud: Option<CloudSpec<D>>,
    sigma: f64,
    initial: Option<InitialState<D>>,
    walls: Vec<(Boundary<D>, Arc<dyn Surface<D>>)>,
    options: SchemeOptions,
    transport: Transport<D>,
    source: Option<Source<D>>,
    end: Option<End>,
    march: March,
    observer: Option<Observer<D>>,
}

/// A boundary condition of a problem; far-field states are primitive and
/// turned conservative with the scheme's gas when the problem is built.
#[derive(Clone, Copy, Debug)]
enum Boundary<const D: usize> {
    Kind(WallKind<D>),
    FarField(Primitive<D>),
}

impl<const D: usize> Problem<D> {
    /// A problem named `name` (the file stem of its checkpoint and `.vtu`
    /// files) in `domain`. Defaults: sigma 1.5, the paper's scheme
    /// ([`SchemeOptions::default`]), Eulerian particles, CFL steps of 0.5.
    pub fn new(name: &str, domain: Domain<D>) -> Self {
        Self {
            name: name.to_string(),
            domain,
            cloud: None,
            sigma: 1.5,
            initial: None,
            walls: Vec::new(),
            options: SchemeOptions::default(),
            transport: Transport::Eulerian,
            source: None,
            end: None,
            march: March::Cfl(0.5),
            observer: None,
        }
    }

    /// The particles.
    pub fn cloud(mut self, spec: CloudSpec<D>) -> Self {
        self.cloud = Some(spec);
        self
    }

    /// The smoothing length over the particle spacing, `h = sigma V^(1/D)`.
    pub fn sigma(mut self, sigma: f64) -> Self {
        self.sigma = sigma;
        self
    }

    /// The initial state at each position.
    pub fn initial(
        mut self,
        state: impl Fn(&Point<D>) -> Primitive<D> + Send + Sync + 'static,
    ) -> Self {
        self.initial = Some(InitialState::Pointwise(Box::new(state)));
        self
    }

    /// The initial states of the whole cloud at once, in its order: for a
    /// state that is not a function of position alone (random fields of a
    /// prescribed spectrum, say). In place of [`Problem::initial`].
    pub fn initial_field(
        mut self,
        field: impl Fn(&Cloud<D>) -> Result<Vec<Primitive<D>>> + Send + Sync + 'static,
    ) -> Self {
        self.initial = Some(InitialState::Field(Box::new(field)));
        self
    }

    /// A wall of any [`WallKind`] (a moving no-slip wall, say) on `surface`.
    pub fn wall(mut self, kind: WallKind<D>, surface: impl Surface<D> + 'static) -> Self {
        self.walls.push((Boundary::Kind(kind), Arc::new(surface)));
        self
    }

    /// A no-slip adiabatic wall at rest on `surface`.
    pub fn no_slip(self, surface: impl Surface<D> + 'static) -> Self {
        let kind = WallKind::NoSlip {
            velocity: [0.0; D],
            ghosts: NoSlipGhosts::default(),
        };
        self.wall(kind, surface)
    }

    /// A slip (inviscid) wall on `surface`.
    pub fn slip(self, surface: impl Surface<D> + 'static) -> Self {
        self.wall(WallKind::Slip, surface)
    }

    /// A far field holding the free stream `state` on `surface`.
    pub fn far_field(mut self, surface: impl Surface<D> + 'static, state: Primitive<D>) -> Self {
        self.walls
            .push((Boundary::FarField(state), Arc::new(surface)));
        self
    }

    /// The scheme: basis, flux, viscosity, gas, ...
    pub fn scheme(mut self, options: SchemeOptions) -> Self {
        self.options = options;
        self
    }

    /// How the particles move (Eulerian, Lagrangian, ALE).
    pub fn transport(mut self, transport: Transport<D>) -> Self {
        self.transport = transport;
        self
    }

    /// A source term `S(x, t, U)` per unit volume.
    pub fn source(mut self, source: Source<D>) -> Self {
        self.source = Some(source);
        self
    }

    /// A body force per unit mass `g` ([`body_force`]).
    pub fn body_force(self, g: Point<D>) -> Self {
        self.source(body_force(g))
    }

    /// Runs to the simulated time `t_end`.
    pub fn until(mut self, t_end: f64) -> Self {
        self.end = Some(End::Time(t_end));
        self
    }

    /// Runs `steps` steps (or until the observer ends the run).
    pub fn steps(mut self, steps: usize) -> Self {
        self.end = Some(End::Steps(steps));
        self
    }

    /// How the steps are sized.
    pub fn march(mut self, march: March) -> Self {
        self.march = march;
        self
    }

    /// Calls `observe` after every step; its `Break` ends a run of
    /// [`Problem::steps`] (a steady state). What it records is not in the
    /// checkpoints: a resumed run shows it the steps after the resume only.
    pub fn observe(
        mut self,
        observe: impl FnMut(&Simulation<D>) -> ControlFlow<()> + Send + 'static,
    ) -> Self {
        self.observer = Some(Box::new(observe));
        self
    }

    /// The simulation at t = 0: the cloud, the initial state, the walls.
    pub fn build(&self) -> Result<Simulation<D>> {
        self.build_inner()
            .with_context(|| format!("problem `{}`", self.name))
    }

    /// This rank's share of the simulation at t = 0 on `ranks`
    /// ([`RankSimulation`]): every rank builds the whole initial cloud and
    /// keeps its part. Errors: walls and sources (not available on ranks),
    /// and those of [`Problem::build`].
    pub fn build_on_ranks(&self, ranks: &(impl Ranks + ?Sized)) -> Result<RankSimulation<D>> {
        self.build_on_ranks_inner(ranks)
            .with_context(|| format!("problem `{}`", self.name))
    }

    fn build_on_ranks_inner(&self, ranks: &(impl Ranks + ?Sized)) -> Result<RankSimulation<D>> {
        if !self.walls.is_empty() || self.source.is_some() {
            bail!("walls and sources do not run on several ranks");
        }
        let (cloud, states) = self.initial_states()?;
        let transport = self.transport.clone();
        let sim = RankSimulation::with_transport(&cloud, &states, self.options, transport, ranks)?;
        Ok(sim)
    }

    /// The cloud the problem starts from, as [`Problem::build`] makes it.
    pub fn initial_cloud(&self) -> Result<Cloud<D>> {
        self.make_cloud()
    }

    /// The cloud and its initial conservative states.
    fn initial_states(&self) -> Result<(Cloud<D>, Vec<State<D>>)> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            bail!(
                "the name `{}` must be a file stem of letters, digits, `-`, `_` and `.`",
                self.name
            );
        }
        let Some(initial) = &self.initial else {
            bail!("no initial state: give one with .initial(|x| Primitive {{ .. }})");
        };
        let cloud = self.make_cloud()?;
        let gas = self.options.gas;
        let states = match initial {
            InitialState::Pointwise(state) => cloud
                .x
                .iter()
                .map(|x| gas.conservative(&state(x)))
                .collect(),
            InitialState::Field(field) => {
                let states = field(&cloud)?;
                if states.len() != cloud.len() {
                    bail!(
                        "the initial field gives {} states for {} particles",
                        states.len(),
                        cloud.len()
                    );
                }
                states.iter().map(|w| gas.conservative(w)).collect()
            }
        };
        Ok((cloud, states))
    }

    fn build_inner(&self) -> Result<Simulation<D>> {
        let (cloud, states) = self.initial_states()?;
        let gas = self.options.gas;
        let walls: Vec<Wall<D>> = self
            .walls
            .iter()
            .map(|(bc, surface)| Wall {
                kind: match *bc {
                    Boundary::Kind(kind) => kind,
                    Boundary::FarField(w) => WallKind::FarField {
                        state: gas.conservative(&w),
                    },
                },
                surface: surface.clone(),
            })
            .collect();
        let mut sim = if walls.is_empty() {
            Simulation::new(cloud, states, self.options, self.transport.clone())?
        } else {
            Simulation::with_walls(cloud, states, self.options, self.transport.clone(), walls)?
        };
        sim.source = self.source.clone();
        Ok(sim)
    }

    /// The cloud of the [`CloudSpec`], in the problem's domain.
    fn make_cloud(&self) -> Result<Cloud<D>> {
        let (domain, sigma) = (self.domain.clone(), self.sigma);
        let (x, volume, origin) = match self.cloud.clone() {
            None => bail!("no cloud: give one with .cloud(CloudSpec::..)"),
            Some(CloudSpec::Lattice { n }) => return Ok(Cloud::lattice(domain, n, sigma)?),
            Some(CloudSpec::Jittered { n, amplitude, seed }) => {
                return Ok(Cloud::jittered(domain, n, sigma, amplitude, seed)?)
            }
            Some(CloudSpec::BlueNoise { n, sweeps, seed }) => {
                return Ok(Cloud::relaxed_random(domain, n, sigma, sweeps, seed)?)
            }
            Some(CloudSpec::File(path)) => {
                let (x, volume) = cloud_file::read_cloud(&path)?;
                (x, volume, path.display().to_string())
            }
            Some(CloudSpec::Points { x, volume }) => (x, volume, "the cloud's points".to_string()),
        };
        for (i, p) in x.iter().enumerate() {
            if let Some(d) = (0..D).find(|&d| !(domain.lo[d]..=domain.hi[d]).contains(&p[d])) {
                bail!(
                    "{origin}: particle {i} at {p:?} lies outside the domain [{}, {}] along axis {d}",
                    domain.lo[d],
                    domain.hi[d]
                );
            }
        }
        Ok(Cloud::new(domain, x, volume, sigma)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sphmls::{Circle, Side};
    use std::path::Path;

    const STILL: Primitive<1> = Primitive {
        rho: 1.0,
        u: [0.0],
        p: 1.0,
    };

    /// A 1D pressure pulse on a periodic lattice of 64 particles.
    fn pulse(name: &str) -> Problem<1> {
        let domain = Domain::periodic([0.0], [1.0]).unwrap();
        Problem::new(name, domain)
            .cloud(CloudSpec::Lattice { n: [64] })
            .initial(|x| Primitive {
                p: 1.0 + 0.1 * (-100.0 * (x[0] - 0.5).powi(2)).exp(),
                ..STILL
            })
            .until(0.1)
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("sphmls-problem-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn the_example_cloud_file_is_the_polar_cloud_it_names() -> Result<()> {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/cylinder-o-cloud.csv");
        let polar = PolarCloud::new(40, 0.5, 8.0, 1.0)?;
        assert_eq!(polar.n_rings, 18);
        let Ok(CloudSpec::Points { x, volume }) = CloudSpec::polar(&polar) else {
            bail!("a polar cloud gives points");
        };
        assert_eq!(cloud_file::read_cloud::<2>(&file)?, (x, volume));
        Ok(())
    }

    #[test]
    fn open_edges_misplaced_particles_and_missing_parts_are_refused() -> Result<()> {
        let bounded = Domain::new([0.0], [1.0], [false])?;
        let open = Problem::new("open", bounded.clone())
            .cloud(CloudSpec::Lattice { n: [32] })
            .initial(|_| STILL);
        let e = format!("{:#}", open.build().err().unwrap());
        assert!(
            e.starts_with("problem `open`: ") && e.contains("a bounded axis needs walls"),
            "{e}"
        );
        let outside = CloudSpec::Points {
            x: vec![[0.5], [1.5]],
            volume: vec![0.5, 0.5],
        };
        let e = format!(
            "{:#}",
            Problem::new("out", bounded)
                .cloud(outside)
                .initial(|_| STILL)
                .build()
                .err()
                .unwrap()
        );
        assert!(
            e.contains("particle 1 at [1.5] lies outside the domain [0, 1] along axis 0"),
            "{e}"
        );
        let e = format!(
            "{:#}",
            pulse("no-cloud")
                .cloud(CloudSpec::File("missing.csv".into()))
                .build()
                .err()
                .unwrap()
        );
        assert!(e.contains("missing.csv"), "{e}");
        let e = format!(
            "{:#}",
            Problem::<1>::new("bad name", Domain::periodic([0.0], [1.0])?)
                .build()
                .err()
                .unwrap()
        );
        assert!(e.contains("must be a file stem"), "{e}");
        let opts = RunOptions::new("tests", temp_dir("fixed"), &[]);
        let e = pulse("fixed")
            .march(March::Fixed(1e-3))
            .run(&opts)
            .err()
            .unwrap();
        assert!(e.to_string().contains("need an end in steps"), "{e}");
        Ok(())
    }

    #[test]
    fn an_initial_field_gives_the_pointwise_states_or_is_refused() -> Result<()> {
        let pointwise = pulse("pointwise").build()?;
        let p = |x: &Point<1>| 1.0 + 0.1 * (-100.0 * (x[0] - 0.5).powi(2)).exp();
        let field = pulse("field")
            .initial_field(move |cloud| {
                Ok(cloud
                    .x
                    .iter()
                    .map(|x| Primitive { p: p(x), ..STILL })
                    .collect())
            })
            .build()?;
        assert_eq!(field.states, pointwise.states);
        let short = pulse("short").initial_field(|_| Ok(vec![STILL; 3])).build();
        let e = format!("{:#}", short.err().unwrap());
        assert!(
            e.ends_with("the initial field gives 3 states for 64 particles"),
            "{e}"
        );
        Ok(())
    }

    #[test]
    fn a_body_in_a_far_field_builds_with_its_ghosts() -> Result<()> {
        let polar = PolarCloud::new(24, 0.5, 4.0, 1.0)?;
        let free = Primitive {
            rho: 1.0,
            u: [1.0, 0.0],
            p: 10.0,
        };
        let sim = Problem::new("body", Domain::new([-4.0; 2], [4.0; 2], [false; 2])?)
            .cloud(CloudSpec::polar(&polar)?)
            .initial(move |_| free)
            .slip(Circle::new([0.0; 2], 0.5, Side::Outside)?)
            .far_field(
                Circle::new([0.0; 2], polar.outer_radius(), Side::Inside)?,
                free,
            )
            .build()?;
        assert_eq!(sim.n_fluid(), polar.len());
        assert!(sim
            .boundary()
            .is_some_and(|b| b.walls().len() == 2 && !b.ghosts().is_empty()));
        Ok(())
    }

    #[test]
    fn a_run_checkpoints_resumes_and_refuses_unread_parameters() -> Result<()> {
        let out = temp_dir("resume");
        let mut opts = RunOptions::new("tests", out.clone(), &[("amplitude", "0.1")]);
        opts.checkpoint_every = Some(0.05);
        opts.output_every = Some(0.05);
        assert_eq!(opts.param("amplitude", 0.0)?, 0.1);
        let first = pulse("pulse").run(&opts)?;
        assert!(first.mass_drift().abs() < 1e-13);
        assert!(out.join("tests/checkpoints/pulse.ckpt").is_file());
        assert!(out.join("tests/vtu/pulse.pvd").is_file());
        opts.resume = Some(out.clone());
        let resumed = pulse("pulse").run(&opts)?;
        assert_eq!(
            (resumed.sim.steps, &resumed.sim.states),
            (first.sim.steps, &first.sim.states)
        );
        let unread = RunOptions::new("tests", out.clone(), &[("amplitude", "0.1")]);
        let e = pulse("pulse").run(&unread).err().unwrap();
        assert_eq!(
            e.to_string(),
            "--set amplitude: tests has no such parameter (it reads: )"
        );
        assert!(unread.param::<usize>("amplitude", 1).is_err());
        std::fs::remove_dir_all(&out)?;
        Ok(())
    }

    #[test]
    fn failed_checks_are_an_error_naming_them() {
        use crate::harness::{Criterion, Gate};
        assert!(check(&[Gate::new("a", 1.0, Criterion::AtMost(2.0))]).is_ok());
        let e = check(&[
            Gate::new("a", 1.0, Criterion::AtMost(2.0)),
            Gate::new("b", f64::NAN, Criterion::AtLeast(0.0)),
        ]);
        assert_eq!(e.unwrap_err().to_string(), "1 of 2 checks failed: b");
    }
}
