//! The case abstraction and the data a case hands back to the harness.
//!
//! The harness knows no case by name: a case declares what it runs at each
//! [`Size`], and returns a [`CaseReport`] made of sections (text, tables,
//! figures) and [`Gate`]s. The runner renders the report, writes the data behind
//! every table and figure as CSV, and turns failed gates into a non-zero exit.
//!
//! A case may also declare typed parameters ([`ParamSpec`]) that the command
//! line overrides with `--set NAME=VALUE` or a TOML case file (`--config`,
//! see [`crate::config`]); the runner validates every override before any
//! case runs, [`Case::validate`] checks their combination, and the case reads
//! them through [`Context::get`] with the [`Param`] its [`ParamSpec`] names.
//! Cases with a time loop run each simulation through [`crate::drive`], which
//! adds output, checkpoints, resume and progress.

mod content;
mod gate;
mod params;
mod ranks;

pub use content::*;
pub use gate::*;
pub use params::*;
pub use ranks::CaseRanks;

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// How much work a case does: `quick` for tests and CI, `small` for `verify all`,
/// `paper` for the paper's resolutions where this machine can hold them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Size {
    Quick,
    Small,
    Paper,
}

impl Size {
    pub fn as_str(self) -> &'static str {
        match self {
            Size::Quick => "quick",
            Size::Small => "small",
            Size::Paper => "paper",
        }
    }
}

/// What a case is given when it runs.
#[derive(Clone, Debug)]
pub struct Context {
    pub size: Size,
    /// Root of the report tree; a case writes into `out_dir/<case name>/`.
    pub out_dir: PathBuf,
    /// Directory of public reference curves, if one was found or given.
    pub reference_dir: Option<PathBuf>,
    /// Number of worker threads of the rayon pool the case runs in.
    pub threads: usize,
    /// Parameter values given on the command line (`--set NAME=VALUE`,
    /// `--config FILE`, `--output-every`, `--checkpoint-every`), as text. Every entry has been checked against the [`ParamSpec`] of each
    /// case that declares the name; a case ignores names it does not declare.
    pub overrides: BTreeMap<String, String>,
    /// Progress, resume and interruption of the time loops (see [`crate::drive`]).
    pub control: RunControl,
    /// The ranks of a run under `mpiexec -n N` with N > 1 (feature `mpi`),
    /// given only to cases that [`Case::runs_on_ranks`]; `None` in one process.
    pub ranks: Option<CaseRanks>,
}

/// How many parts of the process under way must end before it stops:
/// time loops, which save a checkpoint when asked to stop, and the writing
/// of reports. The Ctrl-C / SIGTERM handler ends the process at once when
/// none is under way (set-up and analysis have nothing to save).
static BUSY: AtomicUsize = AtomicUsize::new(0);

/// Marks, while it lives, a part of the process that must end before it
/// stops (see [`Busy::any`]).
pub struct Busy(());

impl Busy {
    /// Marks such a part until the value is dropped.
    pub fn start() -> Self {
        BUSY.fetch_add(1, Ordering::SeqCst);
        Busy(())
    }

    /// Whether a time loop or the writing of a report is under way.
    pub fn any() -> bool {
        BUSY.load(Ordering::SeqCst) > 0
    }
}

impl Drop for Busy {
    fn drop(&mut self) {
        BUSY.fetch_sub(1, Ordering::SeqCst);
    }
}

/// How much a run prints while it runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verbosity {
    /// Nothing but the runner's gate lines and summary (`-q`; also the
    /// default of a [`Context`] built in code, e.g. by tests).
    #[default]
    Quiet,
    /// A progress bar per run on a terminal, a line per run otherwise.
    Normal,
    /// Also one diagnostic line per time step (`-v`).
    Verbose,
}

/// What the command line says about the time loops of the cases, beyond
/// their parameters: printing, resuming, and the Ctrl-C flag.
#[derive(Clone, Debug, Default)]
pub struct RunControl {
    pub verbosity: Verbosity,
    /// Root of an earlier `--out` tree whose checkpoints the runs continue
    /// from (`--resume DIR`); runs without a checkpoint there start afresh.
    pub resume_from: Option<PathBuf>,
    /// Set by the Ctrl-C / SIGTERM handler; time loops check it between
    /// steps, write a checkpoint and stop.
    pub stop: Arc<AtomicBool>,
    /// Wall seconds that earlier processes spent on the runs resumed from
    /// checkpoints: each resumed run adds its own ([`crate::drive::Driver`]),
    /// and the runner takes the sum after each case for its report.
    pub resumed_wall: Arc<Mutex<f64>>,
    /// The runs of the current case and those that blew up, counted by
    /// [`crate::drive::Driver`]; the runner takes them after each case.
    pub tally: Arc<Mutex<RunTally>>,
    /// Whether `--force` lets verify write into folders it did not make
    /// (see [`crate::outdir`]).
    pub force: bool,
    /// The names of the parameters read through [`Context::get`] so far.
    pub read: Arc<Mutex<BTreeSet<&'static str>>>,
}

/// The simulations a case started and those that blew up.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunTally {
    /// Simulations started (or loaded whole from a checkpoint).
    pub runs: usize,
    /// Simulations the solver stopped on a non-physical state.
    pub blown_up: usize,
    /// The solver's message for the first of them.
    pub first_blow_up: Option<String>,
}

impl RunControl {
    /// The wall seconds resumed runs added since the last call; resets them.
    pub fn take_resumed_wall(&self) -> f64 {
        let mut total = self.resumed_wall.lock().unwrap_or_else(|e| e.into_inner());
        std::mem::take(&mut *total)
    }

    /// The runs counted since the last call; resets the count.
    pub fn take_tally(&self) -> RunTally {
        let mut tally = self.tally.lock().unwrap_or_else(|e| e.into_inner());
        std::mem::take(&mut *tally)
    }

    /// The names of the parameters read so far ([`Context::get`]).
    pub fn parameters_read(&self) -> BTreeSet<&'static str> {
        self.read.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Counts a simulation that starts.
    pub fn count_run(&self) {
        self.tally.lock().unwrap_or_else(|e| e.into_inner()).runs += 1;
    }

    /// Counts a simulation that blew up with `message`.
    pub fn count_blow_up(&self, message: &str) {
        let mut tally = self.tally.lock().unwrap_or_else(|e| e.into_inner());
        tally.blown_up += 1;
        tally
            .first_blow_up
            .get_or_insert_with(|| message.to_string());
    }
}

impl Context {
    /// A quick-size context writing into `out_dir` with the overrides `set`,
    /// every core, no reference curves (what tests of a case run under).
    pub fn quick(out_dir: PathBuf, set: &[(&str, &str)]) -> Self {
        Context {
            size: Size::Quick,
            out_dir,
            reference_dir: None,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            overrides: set
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            control: Default::default(),
            ranks: None,
        }
    }

    /// Whether this process writes files and prints: in one process, or on
    /// rank 0 of several ranks.
    pub fn writes(&self) -> bool {
        self.ranks.as_ref().is_none_or(CaseRanks::is_root)
    }

    /// The folder this case's report, figures and CSV files go into.
    pub fn case_dir(&self, case: &str) -> PathBuf {
        self.out_dir.join(case)
    }

    /// The path of the file `name` that a run of `case` writes into its
    /// folder while it runs (a time series, a last good state), claimed in
    /// the folder's marker first (see [`crate::outdir::claim_file`]).
    pub fn run_file(&self, case: &str, name: &str) -> anyhow::Result<PathBuf> {
        let dir = self.case_dir(case);
        crate::outdir::claim_file(&dir, name)?;
        Ok(dir.join(name))
    }

    /// The override of `param`, or `None` when it is not overridden (the
    /// case then uses its own default); records that `param` was read.
    pub fn get<T: ParamValue>(&self, param: &Param<T>) -> Option<T> {
        let mut read = self.control.read.lock().unwrap_or_else(|e| e.into_inner());
        read.insert(param.name());
        T::parse(self.overrides.get(param.name())?.trim())
    }
}

/// One verification case of the paper (or beyond it).
pub trait Case: Send + Sync {
    /// Short name used on the command line and as the report folder, e.g. `mls-1d`.
    fn name(&self) -> &'static str;
    /// One-line title for listings and the report heading.
    fn title(&self) -> &'static str;
    /// Where in the paper the case comes from, e.g. "Section 4.1, Figs. 5-8".
    fn paper_section(&self) -> &'static str;
    /// What the case runs at a given size, in one line (shown by `verify list`).
    fn describe_size(&self, size: Size) -> String;
    /// Run the case and return its report. Errors abort this case only.
    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport>;
    /// The parameters `--set NAME=VALUE` may override (default: none).
    fn parameters(&self) -> Vec<ParamSpec> {
        Vec::new()
    }
    /// Checks the combination of parameters in `ctx` before any case runs
    /// (each value alone has passed its [`ParamKind::check`]), e.g. that
    /// sigma leaves enough neighbours for the basis degree.
    fn validate(&self, _ctx: &Context) -> anyhow::Result<()> {
        Ok(())
    }
    /// A rough wall time of [`Case::run`] in `ctx` on this machine, printed
    /// before long (`--size paper`) runs start; `None` when unknown.
    fn estimated_seconds(&self, _ctx: &Context) -> Option<f64> {
        None
    }
    /// Roughly the most memory, in bytes, one simulation of [`Case::run`]
    /// in `ctx` holds; a case that would need more than the machine has
    /// available is refused before anything runs. `None` when unknown.
    fn estimated_bytes(&self, _ctx: &Context) -> Option<f64> {
        None
    }
    /// The particles of the run [`Case::estimated_bytes`] estimates, named
    /// in the refusal; `None` when unknown.
    fn estimated_particles(&self, _ctx: &Context) -> Option<usize> {
        None
    }
    /// Whether [`Case::run`] runs on several ranks (`mpiexec -n N`, the
    /// ranks in [`Context::ranks`]); a case that does not (the default) is
    /// refused there before anything runs.
    fn runs_on_ranks(&self) -> bool {
        false
    }
}

/// Memory per particle of a 3D periodic run of basis degree `degree`, with
/// its neighbour lists, MLS operators, faces and residual buffers: the peak
/// resident size of a tgv-3d run at 32³ over its particles (bench/README.md,
/// "Memory per particle"), rounded up. The MLS operators take `8 m` bytes per
/// neighbour slot (m = 10 basis terms at k = 2, 20 at k = 3, about 123 slots
/// a particle at sigma = 1.5), hence the step from k = 2 to k = 3.
pub fn bytes_per_3d_particle(degree: usize) -> f64 {
    if degree >= 3 {
        34e3
    } else {
        25e3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn context_returns_overrides_by_type_and_records_the_reads() {
        let ctx = Context {
            size: Size::Quick,
            out_dir: PathBuf::from("unused"),
            reference_dir: None,
            threads: 1,
            overrides: [("sigma", "2.5"), ("n", "64"), ("riemann", " low-mach ")]
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .into(),
            control: RunControl::default(),
            ranks: None,
        };
        assert_eq!(ctx.get(&Param::<f64>::new("sigma")), Some(2.5));
        assert_eq!(ctx.get(&Param::<i64>::new("n")), Some(64));
        assert_eq!(
            ctx.get(&Param::new("riemann")),
            Some(sphmls::RiemannSolver::RusanovLowMach)
        );
        assert_eq!(ctx.get(&Param::<f64>::new("cfl")), None);
        assert_eq!(
            ctx.control.parameters_read(),
            ["cfl", "n", "riemann", "sigma"].into()
        );
    }
}
