//! The progress of one run: a bar on a terminal, a plain line every 30 s
//! otherwise, a line per step with `-v`, nothing with `-q`; and where the
//! run ends ([`End`]), which the bar measures against.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use super::Stepper;
use crate::harness::Verbosity;

/// Where a run ends, for its progress line and bar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// At this simulated time.
    Time(f64),
    /// After this many steps (counted from the start of the run).
    Steps(usize),
}

impl End {
    /// The share of the run done at `sim`'s time and step, in [0, 1].
    fn fraction<const D: usize>(self, sim: &impl Stepper<D>) -> f64 {
        let done = match self {
            End::Time(t_end) => sim.time() / t_end,
            End::Steps(steps) => sim.steps() as f64 / steps.max(1) as f64,
        };
        done.clamp(0.0, 1.0)
    }

    /// `t = .. / ..` or `step .. / ..`, for the progress line.
    fn describe<const D: usize>(self, sim: &impl Stepper<D>) -> String {
        match self {
            End::Time(t_end) => format!(
                "t = {} / {}, step {}",
                short(sim.time()),
                short(t_end),
                sim.steps()
            ),
            End::Steps(steps) => {
                format!("step {} / {steps}, t = {}", sim.steps(), short(sim.time()))
            }
        }
    }
}

/// What a run shows of its progress, and how fast it goes.
pub struct Progress {
    stem: String,
    end: End,
    verbosity: Verbosity,
    /// The fluid particles, which the rate counts.
    particles: usize,
    bar: Option<ProgressBar>,
    clock: Instant,
    last_line: Instant,
    first_step: usize,
}

impl Progress {
    /// The progress of the run `stem` of `particles` fluid particles to `end`.
    pub fn new(stem: &str, end: End, verbosity: Verbosity, particles: usize) -> Self {
        Progress {
            stem: stem.to_string(),
            end,
            verbosity,
            particles,
            bar: None,
            clock: Instant::now(),
            last_line: Instant::now(),
            first_step: 0,
        }
    }

    /// Announces the run from `sim`'s time and step (a resumed run's).
    pub fn begin<const D: usize>(&mut self, sim: &impl Stepper<D>) {
        self.first_step = sim.steps();
        self.clock = Instant::now();
        let span = match self.end {
            End::Time(t_end) => format!("from t = {} to {}", short(sim.time()), short(t_end)),
            End::Steps(steps) => format!("from step {} to {steps}", sim.steps()),
        };
        match self.verbosity {
            Verbosity::Quiet => {}
            Verbosity::Normal if std::io::stderr().is_terminal() => {
                let style = ProgressStyle::with_template(
                    "{prefix} [{bar:25}] {msg} [{elapsed_precise}, left {eta}]",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> ");
                let bar = ProgressBar::new(1000).with_style(style);
                bar.set_prefix(self.stem.clone());
                self.bar = Some(bar);
            }
            _ => println!(
                "      run {} ({} particles) {span}",
                self.stem, self.particles
            ),
        }
    }

    /// Particle steps per second since the start of this process's part.
    fn rate(&self, steps: usize) -> f64 {
        let wall = self.clock.elapsed().as_secs_f64().max(1e-9);
        (self.particles * (steps - self.first_step)) as f64 / wall
    }

    /// Shows the step that took `sim` to its time with step size `dt`.
    pub fn step<const D: usize>(&mut self, sim: &impl Stepper<D>, dt: f64) {
        let status = format!(
            "{}, {:.2e} particle-steps/s",
            self.end.describe(sim),
            self.rate(sim.steps())
        );
        match (&self.bar, self.verbosity) {
            (_, Verbosity::Quiet) => {}
            (_, Verbosity::Verbose) => {
                let e = sim.extremes();
                println!(
                    "      {} step {} t = {:.6e} dt = {dt:.3e} min rho = {:.4e} min p = {:.4e} max Mach = {:.3}",
                    self.stem, sim.steps(), sim.time(), e.min_density, e.min_pressure, e.max_mach
                );
            }
            (Some(bar), _) => {
                bar.set_position((1000.0 * self.end.fraction(sim)) as u64);
                bar.set_message(status);
            }
            (None, _) => {
                if self.last_line.elapsed() > Duration::from_secs(30) {
                    self.last_line = Instant::now();
                    println!("      {}: {status}", self.stem);
                }
            }
        }
    }

    /// Leaves the bar where it stands: the run was interrupted.
    pub fn interrupted(&self) {
        if let Some(bar) = &self.bar {
            bar.abandon();
        }
    }

    /// Shows that the run stopped on the solver's `error`.
    pub fn blew_up(&mut self, error: &impl std::fmt::Display) {
        match (self.bar.take(), self.verbosity) {
            (Some(bar), _) => bar.abandon_with_message(format!("stopped: {error}")),
            (None, Verbosity::Quiet) => {}
            (None, _) => println!("      stopped {}: {error}", self.stem),
        }
    }

    /// Closes the run that reached its end at `sim`.
    pub fn finish<const D: usize>(&self, sim: &impl Stepper<D>) {
        match (&self.bar, self.verbosity) {
            (Some(bar), _) => bar.finish_and_clear(),
            (None, Verbosity::Quiet) => {}
            (None, _) => println!(
                "      done {}: t = {} after {} steps, {:.2e} particle-steps/s",
                self.stem,
                short(sim.time()),
                sim.steps(),
                self.rate(sim.steps())
            ),
        }
    }
}

/// A time in a few significant digits.
fn short(t: f64) -> String {
    let s = format!("{t:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
