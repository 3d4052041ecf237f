//! Time integration: third-order SSP Runge-Kutta (Gottlieb-Shu, the paper's
//! ref. [39]) on `(V U, V, x)` (DESIGN.md 2.4), with the CFL time step.
//! With walls ([`Simulation::with_walls`], Eulerian only) the particles
//! `n_fluid..` are ghosts (DESIGN.md 3): refreshed before every stage, never
//! updated, and left out of dt, totals and the state checks.

use crate::ale::Transport;
use crate::analysis::diagnostics::{totals, Totals};
use crate::boundary::{Boundary, Wall};
use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::physics::State;
use crate::scheme::{check_state, residual, Geometry, Rates, SchemeOptions};
use std::ops::ControlFlow;
use std::sync::Arc;

/// A source term `S(x, t, U)` per unit volume (eq. 2): body forces and
/// manufactured sources.
pub type Source<const D: usize> = Arc<dyn Fn(&Point<D>, f64, &State<D>) -> State<D> + Send + Sync>;

/// A body force per unit mass g: `S = (0, rho g, rho g . u)`.
pub fn body_force<const D: usize>(g: Point<D>) -> Source<D> {
    Arc::new(move |_x, _t, u: &State<D>| State {
        rho: 0.0,
        mom: std::array::from_fn(|d| u.rho * g[d]),
        energy: (0..D).map(|d| u.mom[d] * g[d]).sum(),
    })
}

/// Safety factor of the viscous time-step limit
/// `dt <= VISCOUS_NUMBER dx² / max(mu / rho, gamma mu / (rho Pr))`.
pub const VISCOUS_NUMBER: f64 = 0.25;

/// A running simulation: the cloud, the state of every particle, and the
/// geometry built on the current positions.
#[derive(Clone)]
pub struct Simulation<const D: usize> {
    pub options: SchemeOptions,
    pub transport: Transport<D>,
    /// Source term, if any.
    pub source: Option<Source<D>>,
    pub cloud: Cloud<D>,
    /// Conservative state U_i of each particle.
    pub states: Vec<State<D>>,
    pub time: f64,
    pub steps: usize,
    geometry: Geometry<D>,
    /// Walls and their ghosts, particles `n_fluid..` (DESIGN.md 3).
    boundary: Option<Boundary<D>>,
    /// The rates of the last stage, kept so that every stage of every step
    /// reuses the residual's work buffers.
    rates: Rates<D>,
}

/// The time of each stage, in steps from the start of the step.
pub(crate) const STAGE_TIMES: [f64; 3] = [0.0, 1.0, 0.5];

/// The SSP-RK3 stages as `U^(k) = a U^n + b (U^(k-1) + dt L(U^(k-1)))`.
pub(crate) const STAGES: [(f64, f64); 3] = [(0.0, 1.0), (0.75, 0.25), (1.0 / 3.0, 2.0 / 3.0)];

impl<const D: usize> Simulation<D> {
    /// A simulation of `states` on `cloud`; the initial state is checked.
    /// Every axis of the domain must be periodic: a bounded axis needs walls
    /// or a far field ([`Simulation::with_walls`]), without which the supports
    /// at its edges are cut and the scheme is inconsistent there.
    pub fn new(
        cloud: Cloud<D>,
        states: Vec<State<D>>,
        options: SchemeOptions,
        transport: Transport<D>,
    ) -> Result<Self> {
        check_periodic(&cloud)?;
        Self::assemble(cloud, states, options, transport)
    }

    /// [`Simulation::new`] without the periodicity check.
    fn assemble(
        cloud: Cloud<D>,
        states: Vec<State<D>>,
        options: SchemeOptions,
        transport: Transport<D>,
    ) -> Result<Self> {
        check_inputs(&cloud, &states, &options)?;
        let geometry = Geometry::build(&cloud, &options)?;
        Ok(Self {
            options,
            transport,
            source: None,
            cloud,
            states,
            time: 0.0,
            steps: 0,
            geometry,
            boundary: None,
            rates: Rates::default(),
        })
    }

    /// A simulation of the fluid `cloud` and `states` bounded by `walls`
    /// (DESIGN.md 3): the ghosts of [`Boundary::mirror`] are appended as
    /// particles `n_fluid..`, their states refreshed from their partners
    /// before every stage and never updated. Walls do not move, so the
    /// transport must be Eulerian. Errors: a particle behind a wall, or a
    /// support left incomplete ([`Boundary::check_supports`]).
    pub fn with_walls(
        cloud: Cloud<D>,
        states: Vec<State<D>>,
        options: SchemeOptions,
        transport: Transport<D>,
        walls: Vec<Wall<D>>,
    ) -> Result<Self> {
        if transport.moves() {
            return Err(SolverError::invalid(
                "transport",
                transport.name(),
                "walls are implemented for Eulerian (fixed) particles only",
            ));
        }
        if states.len() != cloud.len() {
            return Err(SolverError::invalid(
                "states",
                states.len(),
                format!("one state per fluid particle is needed ({})", cloud.len()),
            ));
        }
        check_state(&options.gas, &cloud, &states, 0, 0.0)?;
        let (mut boundary, full) = Boundary::mirror(walls, &cloud)?;
        let states = boundary.with_ghost_states(&states);
        let mut sim = Self::assemble(full, states, options, transport)?;
        boundary.check_supports(&sim.cloud, &sim.geometry.neighbours)?;
        boundary.fit_wall_curvature(&sim.cloud, &sim.geometry.neighbours)?;
        boundary.refresh(&mut sim.states);
        sim.boundary = Some(boundary);
        Ok(sim)
    }

    /// The walls and ghosts, if any.
    pub fn boundary(&self) -> Option<&Boundary<D>> {
        self.boundary.as_ref()
    }

    /// Number of fluid particles: all particles but the ghosts.
    pub fn n_fluid(&self) -> usize {
        self.boundary
            .as_ref()
            .map_or(self.cloud.len(), |b| b.n_fluid())
    }

    /// The states of the fluid particles (without the ghosts).
    pub fn fluid_states(&self) -> &[State<D>] {
        &self.states[..self.n_fluid()]
    }

    /// Conserved totals over the fluid particles.
    pub fn totals(&self) -> Totals<D> {
        totals(&self.cloud, self.fluid_states())
    }

    /// The geometry (neighbours, MLS operators, areas) of the current positions.
    pub fn geometry(&self) -> &Geometry<D> {
        &self.geometry
    }

    /// Heap bytes of the geometry, the states and the residual's buffers
    /// (those of the last evaluation; none before the first step).
    pub fn heap_bytes(&self) -> usize {
        self.geometry.heap_bytes()
            + self.rates.heap_bytes()
            + self.states.capacity() * std::mem::size_of::<State<D>>()
    }

    /// The convective time step `CFL min_i dx_i / (|u_i - w_i| + c_i)`,
    /// `dx_i = V_i^(1/D)` (DESIGN.md 2.4), and the viscous limit.
    pub fn stable_dt(&self, cfl: f64) -> f64 {
        self.stable_dts(cfl)
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    }

    /// The stable step of each fluid particle, `CFL dx_i / (|u_i - w_i| + c_i)`
    /// and `VISCOUS_NUMBER dx_i² / max(nu_i, gamma nu_i / Pr)`, whichever is
    /// smaller: their minimum is [`Simulation::stable_dt`], the steps
    /// themselves those of [`Simulation::step_local`].
    pub fn stable_dts(&self, cfl: f64) -> Vec<f64> {
        let w = self.transport.velocities(
            &self.cloud,
            &self.geometry.neighbours,
            &self.states,
            self.time,
        );
        self.fluid_states()
            .iter()
            .enumerate()
            .map(|(i, u)| particle_dt(&self.options, cfl, u, &w[i], self.cloud.spacing(i)))
            .collect()
    }

    /// The rates of eq. (10) at the current state, with the transport velocities.
    pub fn rates(&self) -> (Rates<D>, Vec<Point<D>>) {
        let w = self.transport.velocities(
            &self.cloud,
            &self.geometry.neighbours,
            &self.states,
            self.time,
        );
        let mut rates = Rates::zeros(self.cloud.len());
        residual(
            &self.options,
            &self.geometry,
            &self.cloud,
            &self.states,
            &w,
            &mut rates,
        );
        self.add_source(&self.cloud, &self.states, self.time, &mut rates);
        let n_fluid = self.n_fluid();
        rates.conserved[n_fluid..].fill(State::zero());
        rates.volume[n_fluid..].fill(0.0);
        (rates, w)
    }

    /// Adds `V_i S(x_i, t, U_i)` to the rates.
    fn add_source(&self, cloud: &Cloud<D>, states: &[State<D>], time: f64, rates: &mut Rates<D>) {
        if let Some(source) = &self.source {
            for (i, rate) in rates.conserved.iter_mut().enumerate() {
                rate.axpy(cloud.volume[i], &source(&cloud.x[i], time, &states[i]));
            }
        }
    }

    /// Advances one SSP-RK3 step of size dt. On error the simulation keeps
    /// the state it had before the step.
    pub fn step(&mut self, dt: f64) -> Result<()> {
        self.advance(dt, None)
    }

    /// One SSP-RK3 step with local time stepping, for steady problems only
    /// (DESIGN.md 2.4): every fluid particle advances with its own stable
    /// step of [`Simulation::stable_dts`], so the far field, where the cloud
    /// is coarse, converges as fast as the fine cloud near a body. The states
    /// between steps are not a solution at any one time (the clock advances
    /// by the smallest step); a steady state, where the rates vanish, is the
    /// same as with a global step. Eulerian only. Returns the smallest step.
    pub fn step_local(&mut self, cfl: f64) -> Result<f64> {
        if !(cfl > 0.0 && cfl.is_finite()) {
            return Err(SolverError::invalid("cfl", cfl, "must be positive"));
        }
        if self.transport.moves() {
            return Err(SolverError::invalid(
                "transport",
                self.transport.name(),
                "local time stepping needs fixed (Eulerian) particles",
            ));
        }
        let dts = self.stable_dts(cfl);
        let dt = dts.iter().copied().fold(f64::INFINITY, f64::min);
        self.advance(dt, Some(&dts))?;
        Ok(dt)
    }

    /// The step of [`Simulation::step`]; with `local`, fluid particle i
    /// advances by `local[i]` instead of dt.
    fn advance(&mut self, dt: f64, local: Option<&[f64]>) -> Result<()> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SolverError::invalid(
                "dt",
                dt,
                "the time step must be positive and finite",
            ));
        }
        if self.boundary.is_some() && self.transport.moves() {
            return Err(SolverError::invalid(
                "transport",
                self.transport.name(),
                "walls are implemented for Eulerian (fixed) particles only",
            ));
        }
        let n = self.cloud.len();
        let n_fluid = self.n_fluid();
        let start_q: Vec<State<D>> = self
            .states
            .iter()
            .zip(&self.cloud.volume)
            .map(|(u, v)| u.scaled(*v))
            .collect();
        let mut cloud = self.cloud.clone();
        let mut states = self.states.clone();
        let mut moved: Option<Geometry<D>> = None;
        let mut rates = std::mem::take(&mut self.rates);
        // Unwrapped displacement of each particle from its start position.
        let mut displacement = vec![[0.0; D]; n];
        for (k, &(a, b)) in STAGES.iter().enumerate() {
            let time = self.time + STAGE_TIMES[k] * dt;
            if let Some(b) = &self.boundary {
                b.refresh(&mut states);
            }
            let geometry = moved.as_ref().unwrap_or(&self.geometry);
            let w = self
                .transport
                .velocities(&cloud, &geometry.neighbours, &states, time);
            residual(&self.options, geometry, &cloud, &states, &w, &mut rates);
            self.add_source(&cloud, &states, time, &mut rates);
            for i in 0..n_fluid {
                let dt = local.map_or(dt, |l| l[i]);
                let start = (&start_q[i], self.cloud.volume[i]);
                let rate = (&rates.conserved[i], rates.volume[i]);
                (states[i], cloud.volume[i]) =
                    stage_update((a, b), dt, start, (&states[i], cloud.volume[i]), rate);
                for d in 0..D {
                    displacement[i][d] = b * (displacement[i][d] + dt * w[i][d]);
                }
            }
            cloud.update_smoothing_lengths();
            if self.transport.moves() {
                for (i, x) in cloud.x.iter_mut().enumerate() {
                    let start = self.cloud.x[i];
                    *x = self
                        .cloud
                        .domain
                        .wrap(&std::array::from_fn(|d| start[d] + displacement[i][d]));
                }
            }
            check_state(
                &self.options.gas,
                &cloud,
                &states[..n_fluid],
                self.steps + 1,
                time,
            )?;
            if self.transport.moves() {
                // The first stage's geometry is the step's start, kept for a
                // failed step; the later stages refill the one built here.
                match &mut moved {
                    Some(geometry) => geometry.rebuild(&cloud, &self.options)?,
                    None => moved = Some(Geometry::build(&cloud, &self.options)?),
                }
            }
        }
        if let Some(b) = &self.boundary {
            b.refresh(&mut states);
        }
        self.cloud = cloud;
        self.states = states;
        self.rates = rates;
        if let Some(g) = moved {
            self.geometry = g;
        }
        self.time += dt;
        self.steps += 1;
        Ok(())
    }

    /// Advances to `t_end` with CFL time steps (the last one shortened to land
    /// on t_end), calling `observe` after every step.
    pub fn run_until(
        &mut self,
        t_end: f64,
        cfl: f64,
        mut observe: impl FnMut(&Self),
    ) -> Result<()> {
        self.advance_until(t_end, cfl, |sim| {
            observe(sim);
            ControlFlow::Continue(())
        })
        .map(|_| ())
    }

    /// [`Simulation::run_until`] that `observe` may stop between two steps by
    /// returning `ControlFlow::Break`; returns whether t_end was reached. The
    /// steps taken are those of an uninterrupted run, so continuing later
    /// (in this process or from a checkpoint) gives the same states.
    pub fn advance_until(
        &mut self,
        t_end: f64,
        cfl: f64,
        mut observe: impl FnMut(&Self) -> ControlFlow<()>,
    ) -> Result<bool> {
        if !(cfl > 0.0 && cfl.is_finite()) {
            return Err(SolverError::invalid("cfl", cfl, "must be positive"));
        }
        while before_end(self.time, t_end) {
            let dt = self.stable_dt(cfl).min(t_end - self.time);
            self.step(dt)?;
            if observe(self).is_break() {
                return Ok(!before_end(self.time, t_end));
            }
        }
        Ok(true)
    }

    /// Replaces the state of a simulation built as at the start of a run
    /// (same options, transport and initial cloud) with a saved one, e.g.
    /// from a [`Checkpoint`](crate::output::checkpoint::Checkpoint). Moving particles
    /// get their geometry rebuilt on the saved positions, as the step that
    /// produced them did; fixed (Eulerian) nodes keep the geometry of the
    /// initial nodes, which the saved positions must equal.
    pub fn restore(
        &mut self,
        cloud: Cloud<D>,
        states: Vec<State<D>>,
        time: f64,
        steps: usize,
    ) -> Result<()> {
        let n = self.cloud.len();
        let lengths = [cloud.len(), cloud.volume.len(), cloud.h.len(), states.len()];
        if lengths.iter().any(|&l| l != n) {
            return Err(SolverError::invalid(
                "particles",
                format!("{lengths:?}"),
                format!("positions, volumes, h and states must number {n}, as in this run"),
            ));
        }
        if cloud.domain != self.cloud.domain || cloud.sigma != self.cloud.sigma {
            return Err(SolverError::invalid(
                "cloud",
                format!("sigma {} in {:?}", cloud.sigma, cloud.domain),
                format!(
                    "this run has sigma {} in {:?}",
                    self.cloud.sigma, self.cloud.domain
                ),
            ));
        }
        if !self.transport.moves() && cloud.x != self.cloud.x {
            return Err(SolverError::invalid(
                "positions",
                "moved nodes",
                "Eulerian nodes must stay at the positions this run starts from",
            ));
        }
        if !(time >= 0.0 && time.is_finite()) {
            return Err(SolverError::invalid(
                "time",
                time,
                "must be finite and >= 0",
            ));
        }
        check_state(&self.options.gas, &cloud, &states, steps, time)?;
        if self.transport.moves() {
            self.geometry = Geometry::build(&cloud, &self.options)?;
        }
        self.cloud = cloud;
        self.states = states;
        self.time = time;
        self.steps = steps;
        Ok(())
    }
}

/// The stable step of one particle of state u moving at w, spacing dx:
/// `CFL dx / (|u - w| + c)`, and `VISCOUS_NUMBER dx² / max(nu, gamma nu / Pr)`
/// with viscosity, whichever is smaller.
pub(crate) fn particle_dt<const D: usize>(
    options: &SchemeOptions,
    cfl: f64,
    u: &State<D>,
    w: &Point<D>,
    dx: f64,
) -> f64 {
    let gas = &options.gas;
    let prim = gas.primitive(u);
    let rel: f64 = (0..D)
        .map(|d| (prim.u[d] - w[d]).powi(2))
        .sum::<f64>()
        .sqrt();
    let speed = rel + gas.sound_speed(&prim);
    let mut dt = cfl * dx / speed;
    if let Some(visc) = &options.viscosity {
        let mu = visc.mu(gas.temperature(&prim));
        let diffusivity = (mu / prim.rho) * (gas.gamma / visc.prandtl).max(1.0);
        if diffusivity > 0.0 {
            dt = dt.min(VISCOUS_NUMBER * dx * dx / diffusivity);
        }
    }
    dt
}

/// One SSP-RK3 stage `(a, b)` of one particle's `(V U, V)`:
/// `Q = a Q^n + b (Q^(k-1) + dt dQ/dt)` with `Q = V U` and likewise for V,
/// from its start of step `(U^n, V^n)`, its last stage `(U, V)` and its
/// rates; returns the new `(U, V)`.
pub(crate) fn stage_update<const D: usize>(
    (a, b): (f64, f64),
    dt: f64,
    (start_q, start_v): (&State<D>, f64),
    (u, v_prev): (&State<D>, f64),
    (rate, rate_v): (&State<D>, f64),
) -> (State<D>, f64) {
    let mut q = u.scaled(v_prev);
    q.axpy(dt, rate);
    let mut q_new = start_q.scaled(a);
    q_new.axpy(b, &q);
    let v_new = a * start_v + b * (v_prev + dt * rate_v);
    (q_new.scaled(1.0 / v_new), v_new)
}

/// Whether `time` is short of `t_end` (to a relative 1e-12, the round-off of
/// the sum of the steps): the loop condition of [`Simulation::advance_until`].
pub(crate) fn before_end(time: f64, t_end: f64) -> bool {
    time < t_end * (1.0 - 1e-12)
}

/// Every axis of the domain must be periodic ([`Simulation::new`]).
pub(crate) fn check_periodic<const D: usize>(cloud: &Cloud<D>) -> Result<()> {
    if let Some(d) = (0..D).find(|&d| !cloud.domain.periodic[d]) {
        return Err(SolverError::invalid(
            "domain",
            format!("axis {d}"),
            "a bounded axis needs walls or a far field on it (Simulation::with_walls); make it periodic or add them",
        ));
    }
    Ok(())
}

/// The checks of a run's start: the options' damping, one state per
/// particle, every state physical.
pub(crate) fn check_inputs<const D: usize>(
    cloud: &Cloud<D>,
    states: &[State<D>],
    options: &SchemeOptions,
) -> Result<()> {
    if !(options.jump_damping >= 0.0 && options.jump_damping.is_finite()) {
        return Err(SolverError::invalid(
            "jump_damping",
            options.jump_damping,
            "the odd-even damping must be finite and >= 0",
        ));
    }
    if states.len() != cloud.len() {
        return Err(SolverError::invalid(
            "states",
            states.len(),
            format!(
                "one state per particle is needed ({} particles)",
                cloud.len()
            ),
        ));
    }
    check_state(&options.gas, cloud, states, 0, 0.0)
}
