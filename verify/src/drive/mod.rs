//! The time loop of one simulation of a case, with what the command line
//! asks around it: ParaView output (`output_every`), checkpoints
//! (`checkpoint_every`), resuming (`--resume`), a clean stop on Ctrl-C, and
//! progress (a bar on a terminal, plain lines otherwise, per-step lines with
//! `-v`).
//!
//! Each simulation of a case has a file stem that names it among the case's
//! runs. Its files go under the case folder: `checkpoints/<stem>.ckpt` and
//! `vtu/<stem>.pvd` with `vtu/<stem>/<stem>-<k>.vtu`. A run that reached its
//! end leaves a final checkpoint when checkpoints are on, so a resumed case
//! loads it instead of running again. Output and checkpoints are written
//! after the first step that reaches their time: they never change the steps
//! a run takes, so a resumed run takes the steps of an uninterrupted one.
//!
//! A run ends at a simulated time ([`End::Time`], CFL steps) or after a
//! number of steps ([`End::Steps`], CFL, fixed or the case's own steps,
//! which may end it earlier). With walls, only the fluid particles count:
//! the ghosts are neither in the particle count nor in the per-step
//! diagnostics nor in the `.vtu` files.
//!
//! A checkpoint carries the driver's record of the run and the case's data
//! ([`CaseData`]) as a [`payload::Payload`] of its own version.
//!
//! On several ranks ([`OnRanks`]) every rank runs the loop alike: the
//! checkpoint is gathered on rank 0, which writes it in the format of a
//! single-process run (so it resumes in one process or on any number of
//! ranks), each output is a `.pvtu` index with a `.vtu` piece per rank, and
//! a Ctrl-C on any rank stops every rank at the same step.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use sphmls::checkpoint::Checkpoint;
use sphmls::{Simulation, SolverError};

pub mod payload;
mod progress;
mod stepper;
pub use payload::CaseData;
use payload::Payload;
pub use progress::End;
use progress::Progress;
pub use stepper::{OnRanks, Stepper};

use crate::harness::{Busy, Context, Param, ParamKind, ParamSpec, RunControl};
use crate::outdir::write_atomic;
use crate::report::COMMIT;

/// What separates a run's label from the commit of the binary that wrote
/// its checkpoint; a checkpoint of another commit still resumes.
const COMMIT_SEPARATOR: &str = " · verify ";

/// Simulated time between ParaView outputs of every run.
pub const OUTPUT_EVERY: Param<f64> = Param::new("output_every");
/// Simulated time between checkpoints of every run.
pub const CHECKPOINT_EVERY: Param<f64> = Param::new("checkpoint_every");

/// The parameters every case with a time loop accepts.
pub fn loop_parameters() -> Vec<ParamSpec> {
    vec![
        ParamSpec {
            name: OUTPUT_EVERY.name(),
            help:
                "simulated time between ParaView (.vtu) outputs of every run, also `--output-every`",
            kind: ParamKind::Float {
                default: 1.0,
                min: 1e-9,
                max: f64::INFINITY,
            },
            unset: Some("no .vtu output"),
        },
        ParamSpec {
            name: CHECKPOINT_EVERY.name(),
            help: "simulated time between checkpoints of every run, also `--checkpoint-every`",
            kind: ParamKind::Float {
                default: 1.0,
                min: 1e-9,
                max: f64::INFINITY,
            },
            unset: Some("a checkpoint only when Ctrl-C stops a run"),
        },
    ]
}

/// A run stopped on request (Ctrl-C, SIGTERM) after writing its checkpoint.
#[derive(Debug)]
pub struct Interrupted {
    pub checkpoint: PathBuf,
    pub time: f64,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "interrupted at t = {:.6e}; state saved in {}",
            self.time,
            self.checkpoint.display()
        )
    }
}

impl std::error::Error for Interrupted {}

/// How a call of [`Driver::advance`] ended, short of an error.
#[derive(Debug)]
pub enum Outcome {
    /// The target time or step was reached, or the case's step ended the
    /// run ([`Driver::advance_steps_with`]).
    Reached,
    /// The state left the physical range; the simulation holds the last good
    /// state, and the last checkpoint on disk is intact.
    BlewUp(SolverError),
}

/// How [`Driver::advance_steps`] sizes each step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepSize {
    /// The CFL time step of the current state with this CFL number.
    Cfl(f64),
    /// A fixed time step.
    Fixed(f64),
}

/// Time-loop bookkeeping of one simulation.
pub struct Driver {
    stem: String,
    label: String,
    checkpoint: PathBuf,
    vtu_dir: PathBuf,
    /// The extension of the output files: `vtu`, `pvtu` on several ranks.
    extension: &'static str,
    output_every: Option<f64>,
    checkpoint_every: Option<f64>,
    next_output: f64,
    next_checkpoint: f64,
    /// `(time, file relative to vtu/)` of every output so far.
    outputs: Vec<(f64, String)>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    progress: Progress,
    clock: Instant,
    /// Wall seconds that earlier processes spent on this run, as recorded in
    /// the checkpoint it resumed from (0 for a fresh run).
    earlier_wall: f64,
    /// The case's sum of `earlier_wall` over its runs ([`crate::harness::RunControl::resumed_wall`]).
    resumed_wall: std::sync::Arc<std::sync::Mutex<f64>>,
    /// Held from the start of the run to its end, so that a Ctrl-C between
    /// two calls of the time loop (while the case samples its state) stops
    /// the run at the next call with a checkpoint instead of ending the
    /// process without one.
    _busy: Busy,
    /// Counts the run and its blow-up for the runner.
    control: RunControl,
}

impl Driver {
    /// Starts the run `stem` of `case` on `sim` (built as at its start),
    /// which ends at `end`. `label` describes the run and its settings; a
    /// checkpoint of another label is refused. With `--resume`, a checkpoint
    /// of this run is loaded into `sim` and the case's data it holds returned.
    pub fn start<const D: usize, S: Stepper<D>>(
        ctx: &Context,
        case: &str,
        stem: &str,
        label: String,
        sim: &mut S,
        end: End,
    ) -> Result<(Self, Option<CaseData>)> {
        let dir = ctx.case_dir(case);
        let output_every = ctx.get(&OUTPUT_EVERY);
        let checkpoint_every = ctx.get(&CHECKPOINT_EVERY);
        let checkpoint = dir.join("checkpoints").join(format!("{stem}.ckpt"));
        let mut driver = Driver {
            _busy: Busy::start(),
            stem: stem.to_string(),
            label,
            checkpoint,
            vtu_dir: dir.join("vtu"),
            extension: sim.output_extension(),
            output_every,
            checkpoint_every,
            next_output: 0.0,
            next_checkpoint: checkpoint_every.unwrap_or(f64::INFINITY),
            outputs: Vec::new(),
            stop: ctx.control.stop.clone(),
            progress: Progress::new(stem, end, ctx.control.verbosity, sim.particles()),
            clock: Instant::now(),
            earlier_wall: 0.0,
            resumed_wall: ctx.control.resumed_wall.clone(),
            control: ctx.control.clone(),
        };
        ctx.control.count_run();
        let mut extra = None;
        if let Some(root) = &ctx.control.resume_from {
            let path = root
                .join(case)
                .join("checkpoints")
                .join(format!("{stem}.ckpt"));
            let saved = everywhere(sim, driver.saved_checkpoint::<D>(&path))?;
            if let Some((saved, payload)) = saved {
                sim.restore(saved, &path)?;
                extra = Some(driver.take_record(payload));
                let brought = match sim.writes() {
                    true => driver.bring_outputs(&root.join(case).join("vtu")),
                    false => Ok(()),
                };
                everywhere(sim, brought)?;
            }
        }
        driver.progress.begin(sim);
        if driver.output_every.is_some() && sim.time() >= driver.next_output {
            driver.output(sim)?;
        }
        Ok((driver, extra))
    }

    /// The checkpoint of this run at `path` and its payload, if there is
    /// one; a file that is no checkpoint, or one of another run (its label),
    /// is refused.
    fn saved_checkpoint<const D: usize>(
        &self,
        path: &Path,
    ) -> Result<Option<(Checkpoint<D>, Payload)>> {
        if path.exists() && !path.is_file() {
            bail!("{} is not a checkpoint file", path.display());
        }
        if !path.exists() {
            return Ok(None);
        }
        let saved = Checkpoint::<D>::read(path)?;
        let saved_label = saved
            .label
            .split(COMMIT_SEPARATOR)
            .next()
            .unwrap_or_default();
        if saved_label != self.label {
            bail!(
                "checkpoint {} belongs to `{}`, not to this run `{}`: resume with the \
                 parameters it was written with, or run without --resume",
                path.display(),
                saved.label,
                self.label
            );
        }
        let payload = Payload::decode(&saved.extra, path)?;
        Ok(Some((saved, payload)))
    }

    /// Wall seconds that processes before this one spent on the run (it
    /// resumed from their checkpoint); 0 for a run that started afresh.
    /// With the time since [`Driver::start`] it makes the whole run's time.
    pub fn earlier_wall_seconds(&self) -> f64 {
        self.earlier_wall
    }

    /// The payload of a checkpoint now: the driver's record and the case's `data`.
    fn payload(&self, data: CaseData) -> Payload {
        Payload {
            wall_seconds: self.earlier_wall + self.clock.elapsed().as_secs_f64(),
            next_output: self.next_output,
            next_checkpoint: self.next_checkpoint,
            output_times: self.outputs.iter().map(|(t, _)| *t).collect(),
            case: data,
        }
    }

    /// Loads the driver's record of a resumed checkpoint's `payload`; returns the case's data.
    fn take_record(&mut self, payload: Payload) -> CaseData {
        self.earlier_wall = payload.wall_seconds;
        *self.resumed_wall.lock().unwrap_or_else(|e| e.into_inner()) += payload.wall_seconds;
        self.outputs = payload
            .output_times
            .iter()
            .enumerate()
            .map(|(k, t)| (*t, self.vtu_name(k, self.extension)))
            .collect();
        if self.output_every.is_some() {
            self.next_output = payload.next_output;
        }
        if self.checkpoint_every.is_some() {
            self.next_checkpoint = payload.next_checkpoint;
        }
        payload.case
    }

    /// Makes the outputs a resumed run lists exist in its own `vtu/`
    /// folder, copying those of `from` (the resumed folder's; a `.vtu` file,
    /// or a `.pvtu` index and its pieces, whichever the run that wrote them
    /// had), and writes its `.pvd`; refused when one is missing from both,
    /// so a `.pvd` never lists a file that does not exist.
    fn bring_outputs(&mut self, from: &Path) -> Result<()> {
        if self.output_every.is_none() || self.outputs.is_empty() {
            return Ok(());
        }
        for k in 0..self.outputs.len() {
            let name = self.earlier_output(from, k);
            for file in output_files(&self.vtu_dir, from, &name)? {
                let to = self.vtu_dir.join(&file);
                if to.is_file() {
                    continue;
                }
                let source = from.join(&file);
                let bytes = std::fs::read(&source).with_context(|| {
                    format!(
                        "resuming needs {}, an output the checkpoint lists, and cannot read it",
                        source.display()
                    )
                })?;
                if let Some(parent) = to.parent() {
                    std::fs::create_dir_all(parent)
                        .with_context(|| format!("creating {}", parent.display()))?;
                }
                write_atomic(&to, &bytes)?;
            }
            self.outputs[k].1 = name;
        }
        let pvd = self.vtu_dir.join(format!("{}.pvd", self.stem));
        sphmls::vtu::write_pvd(&pvd, &self.outputs)
            .with_context(|| format!("writing {}", pvd.display()))
    }

    /// The name of output `k` of the run resumed from the folder `from`:
    /// this run's kind of file, or the other kind where only that exists
    /// (the run resumed was on another number of ranks).
    fn earlier_output(&self, from: &Path, k: usize) -> String {
        let name = self.vtu_name(k, self.extension);
        let other = self.vtu_name(
            k,
            if self.extension == "vtu" {
                "pvtu"
            } else {
                "vtu"
            },
        );
        let exists = |name: &str| self.vtu_dir.join(name).is_file() || from.join(name).is_file();
        if !exists(&name) && exists(&other) {
            other
        } else {
            name
        }
    }

    fn vtu_name(&self, k: usize, extension: &str) -> String {
        format!("{0}/{0}-{k:05}.{extension}", self.stem)
    }

    /// Writes the next `.vtu` file (or `.pvtu` index and pieces) and the
    /// `.pvd` index.
    fn output<const D: usize>(&mut self, sim: &impl Stepper<D>) -> Result<()> {
        let Some(every) = self.output_every else {
            return Ok(());
        };
        let name = self.vtu_name(self.outputs.len(), self.extension);
        let path = self.vtu_dir.join(&name);
        let folder = match path.parent() {
            Some(parent) => std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display())),
            None => Ok(()),
        };
        everywhere(sim, folder)?;
        sim.write_output(&path)
            .with_context(|| format!("writing {}", path.display()))?;
        self.outputs.push((sim.time(), name));
        self.next_output = ((sim.time() / every).floor() + 1.0) * every;
        if !sim.writes() {
            return Ok(());
        }
        let pvd = self.vtu_dir.join(format!("{}.pvd", self.stem));
        sphmls::vtu::write_pvd(&pvd, &self.outputs)
            .with_context(|| format!("writing {}", pvd.display()))
    }

    /// Writes the checkpoint of the run now, with the case's `data` (in
    /// the writing process; on several ranks it is gathered there).
    fn save<const D: usize>(&mut self, sim: &impl Stepper<D>, data: CaseData) -> Result<()> {
        if let Some(every) = self.checkpoint_every {
            self.next_checkpoint = ((sim.time() / every).floor() + 1.0) * every;
        }
        let data = self.payload(data).encode();
        let label = format!("{}{COMMIT_SEPARATOR}{COMMIT}", self.label);
        let Some(checkpoint) = sim.checkpoint(label, data) else {
            return everywhere(sim, Ok(()));
        };
        let written = (|| {
            if let Some(parent) = self.checkpoint.parent() {
                std::fs::create_dir_all(parent)
                    .with_context(|| format!("creating {}", parent.display()))?;
            }
            Ok(checkpoint.write(&self.checkpoint)?)
        })();
        everywhere(sim, written)
    }

    /// Advances `sim` to `target` (at most the run's end) with CFL number
    /// `cfl`, writing output and checkpoints when due; `extra` gives the
    /// case's data to save with a checkpoint. On Ctrl-C the run saves a
    /// checkpoint and returns an [`Interrupted`] error.
    pub fn advance<const D: usize, S: Stepper<D>>(
        &mut self,
        sim: &mut S,
        target: f64,
        cfl: f64,
        extra: &dyn Fn() -> CaseData,
    ) -> Result<Outcome> {
        self.drive(sim, extra, |sim, observe| {
            sim.advance_until(target, cfl, &mut |s| observe(s))
        })
    }

    /// [`Driver::advance`] that shows the case the state after every step:
    /// `after_step` runs before that step's output and checkpoint, so what it
    /// records of the step (a time series, say) is in `extra` when the
    /// checkpoint is written.
    pub fn advance_observed<const D: usize>(
        &mut self,
        sim: &mut Simulation<D>,
        target: f64,
        cfl: f64,
        extra: &dyn Fn() -> CaseData,
        mut after_step: impl FnMut(&Simulation<D>),
    ) -> Result<Outcome> {
        self.drive(sim, extra, |sim, observe| {
            sim.advance_until(target, cfl, |s| {
                after_step(s);
                observe(s)
            })
        })
    }

    /// Advances `sim` until it has taken `steps` steps in all (counted from
    /// the start of the run, so a resumed run takes only the rest), each
    /// sized by `size`; otherwise as [`Driver::advance`].
    pub fn advance_steps<const D: usize, S: Stepper<D>>(
        &mut self,
        sim: &mut S,
        steps: usize,
        size: StepSize,
        extra: &dyn Fn() -> CaseData,
    ) -> Result<Outcome> {
        self.advance_steps_with(sim, steps, extra, |sim| {
            let dt = match size {
                StepSize::Cfl(cfl) => sim.stable_dt(cfl),
                StepSize::Fixed(dt) => dt,
            };
            sim.step(dt).map(|()| ControlFlow::Continue(()))
        })
    }

    /// [`Driver::advance_steps`] with the case's own step: each call of
    /// `step` takes one step of `sim` (local time steps, say) and records
    /// what the case needs of it before the step's output and checkpoint.
    /// `step` ends the run early by returning [`ControlFlow::Break`] (a
    /// steady state reached): the run has then reached its end.
    pub fn advance_steps_with<const D: usize, S: Stepper<D>>(
        &mut self,
        sim: &mut S,
        steps: usize,
        extra: &dyn Fn() -> CaseData,
        mut step: impl FnMut(&mut S) -> sphmls::Result<ControlFlow<()>>,
    ) -> Result<Outcome> {
        self.drive(sim, extra, |sim, observe| {
            while sim.steps() < steps {
                let ended = step(sim)?.is_break();
                let stopped = observe(sim).is_break();
                if ended || stopped {
                    return Ok(ended || sim.steps() >= steps);
                }
            }
            Ok(true)
        })
    }

    /// Runs `steps` on `sim` with an observer that shows progress, writes
    /// output and checkpoints when due and asks to stop on Ctrl-C; `steps`
    /// returns whether it reached its end, as
    /// [`Simulation::advance_until`] does.
    fn drive<const D: usize, S: Stepper<D>>(
        &mut self,
        sim: &mut S,
        extra: &dyn Fn() -> CaseData,
        steps: impl FnOnce(&mut S, &mut dyn FnMut(&S) -> ControlFlow<()>) -> sphmls::Result<bool>,
    ) -> Result<Outcome> {
        let mut failed: Option<anyhow::Error> = None;
        // A Ctrl-C on any rank stops every rank at the same step.
        let stopped = |driver: &Self, sim: &S| sim.any(driver.stop.load(Ordering::SeqCst));
        let result = if stopped(self, sim) {
            Ok(false)
        } else {
            let mut last_time = sim.time();
            let mut observe = |sim: &S| {
                let dt = sim.time() - last_time;
                last_time = sim.time();
                self.progress.step(sim, dt);
                let mut io = Ok(());
                if self.output_every.is_some() && sim.time() >= self.next_output {
                    io = self.output(sim);
                }
                if io.is_ok() && sim.time() >= self.next_checkpoint {
                    io = self.save(sim, extra());
                }
                if let Err(e) = io {
                    failed = Some(e);
                    return ControlFlow::Break(());
                }
                if stopped(self, sim) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            };
            steps(sim, &mut observe)
        };
        if let Some(e) = failed {
            return Err(e);
        }
        match result {
            Ok(true) => Ok(Outcome::Reached),
            Ok(false) => {
                self.save(sim, extra())?;
                self.progress.interrupted();
                Err(Interrupted {
                    checkpoint: self.checkpoint.clone(),
                    time: sim.time(),
                }
                .into())
            }
            Err(e) => {
                self.control.count_blow_up(&e.to_string());
                self.progress.blew_up(&e);
                Ok(Outcome::BlewUp(e))
            }
        }
    }

    /// Ends a run that reached its end: the last output, a final checkpoint
    /// (when checkpoints are on) that a resumed case loads instead of running
    /// again, and the closing progress line.
    pub fn finish<const D: usize>(mut self, sim: &impl Stepper<D>, extra: &CaseData) -> Result<()> {
        if self.output_every.is_some() && self.outputs.last().map(|o| o.0) != Some(sim.time()) {
            self.output(sim)?;
        }
        if self.checkpoint_every.is_some() {
            self.save(sim, extra.clone())?;
        }
        self.progress.finish(sim);
        Ok(())
    }
}

/// `result` in every process of `sim`'s run: an error in one fails every
/// one (the others then say so), so that no rank goes on to a collective
/// that another left.
fn everywhere<const D: usize, T>(sim: &impl Stepper<D>, result: Result<T>) -> Result<T> {
    if sim.any(result.is_err()) && result.is_ok() {
        bail!("another rank of the run failed here (on a cluster: is the output folder on a file system every rank sees?)");
    }
    result
}

/// The files of the output `name` (relative to a `vtu/` folder) to copy
/// from the folder `from` into `to`: the file, and the pieces a `.pvtu`
/// index lists (read where it is, in `to` or in `from`).
fn output_files(to: &Path, from: &Path, name: &str) -> Result<Vec<String>> {
    let mut files = vec![name.to_string()];
    if !name.ends_with(".pvtu") {
        return Ok(files);
    }
    let index = [to, from]
        .iter()
        .map(|dir| dir.join(name))
        .find(|p| p.is_file())
        .unwrap_or_else(|| from.join(name));
    let text = std::fs::read_to_string(&index).with_context(|| {
        format!(
            "resuming needs {}, an output the checkpoint lists, and cannot read it",
            index.display()
        )
    })?;
    let folder = Path::new(name).parent().unwrap_or(Path::new(""));
    for piece in text.split("<Piece Source=\"").skip(1) {
        let piece = piece.split('"').next().unwrap_or_default();
        files.push(folder.join(piece).to_string_lossy().into_owned());
    }
    Ok(files)
}
