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

use std::collections::{BTreeMap, BTreeSet};
use std::marker::PhantomData;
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
        }
    }
    /// The folder this case's report, figures and CSV files go into.
    pub fn case_dir(&self, case: &str) -> PathBuf {
        self.out_dir.join(case)
    }

    /// The override of `param`, or `None` when it is not overridden (the
    /// case then uses its own default); records that `param` was read.
    pub fn get<T: ParamValue>(&self, param: &Param<T>) -> Option<T> {
        let mut read = self.control.read.lock().unwrap_or_else(|e| e.into_inner());
        read.insert(param.name);
        T::parse(self.overrides.get(param.name)?.trim())
    }
}

/// The name and value type of a case parameter: the one key by which a case
/// declares it ([`ParamSpec::name`] is [`Param::name`]) and reads it
/// ([`Context::get`]), so a read cannot name an undeclared parameter.
#[derive(Debug)]
pub struct Param<T> {
    name: &'static str,
    value: PhantomData<fn() -> T>,
}

impl<T> Clone for Param<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Param<T> {}

impl<T> Param<T> {
    /// The parameter `name` of values `T`.
    pub const fn new(name: &'static str) -> Self {
        Param {
            name,
            value: PhantomData,
        }
    }

    /// Its name on the command line, e.g. `sigma`.
    pub const fn name(&self) -> &'static str {
        self.name
    }
}

/// The value type of a [`Param`], read from its command-line text.
pub trait ParamValue: Sized {
    /// The value `text` stands for; `None` if it stands for none (values
    /// have passed their [`ParamKind::check`] before a case reads them).
    fn parse(text: &str) -> Option<Self>;
}

impl ParamValue for f64 {
    fn parse(text: &str) -> Option<Self> {
        text.parse().ok()
    }
}

impl ParamValue for i64 {
    fn parse(text: &str) -> Option<Self> {
        text.parse().ok()
    }
}

impl ParamValue for String {
    fn parse(text: &str) -> Option<Self> {
        Some(text.to_string())
    }
}

/// Options of the solver read by their `from_name`.
macro_rules! by_name {
    ($($t:ty),*) => {
        $(impl ParamValue for $t {
            fn parse(text: &str) -> Option<Self> {
                <$t>::from_name(text)
            }
        })*
    };
}

by_name!(
    sphmls::AreaForm,
    sphmls::Reconstruction,
    sphmls::FaceGradient,
    sphmls::JumpResidual,
    sphmls::RiemannSolver,
    sphmls::boundary::NoSlipGhosts,
    sphmls::forces::WallFit
);

/// A parameter a case accepts on the command line (`--set NAME=VALUE`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name used on the command line, e.g. `sigma`.
    pub name: &'static str,
    /// What overriding the parameter does, in one line (shown by `verify list`).
    pub help: &'static str,
    /// Type, default and allowed values.
    pub kind: ParamKind,
    /// What the case does when the parameter is not set, where that is not
    /// simply the default value (e.g. "every resolution of the size").
    pub unset: Option<&'static str>,
}

/// The type of a [`ParamSpec`], its default and its allowed values. Bounds are
/// inclusive; an open end is `f64::INFINITY` / `f64::NEG_INFINITY` or
/// `i64::MAX` / `i64::MIN`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// A finite floating-point number in `[min, max]`.
    Float { default: f64, min: f64, max: f64 },
    /// An integer in `[min, max]`.
    Int { default: i64, min: i64, max: i64 },
    /// One of a fixed set of words.
    Choice {
        default: &'static str,
        options: &'static [&'static str],
    },
}

impl ParamKind {
    /// Checks a value given on the command line (surrounding blanks ignored);
    /// the error says what is allowed, e.g. `must lie in [0.1, 4]`.
    pub fn check(&self, value: &str) -> Result<(), String> {
        let value = value.trim();
        let allowed = self.allowed();
        match *self {
            ParamKind::Float { min, max, .. } => match value.parse::<f64>() {
                Ok(v) if v.is_finite() && (min..=max).contains(&v) => Ok(()),
                Ok(v) if v.is_finite() => Err(format!("must lie in {allowed}")),
                _ => Err(format!("expected a finite number in {allowed}")),
            },
            ParamKind::Int { min, max, .. } => match value.parse::<i64>() {
                Ok(v) if (min..=max).contains(&v) => Ok(()),
                Ok(_) => Err(format!("must lie in {allowed}")),
                Err(_) => Err(format!("expected an integer in {allowed}")),
            },
            ParamKind::Choice { options, .. } => {
                if options.contains(&value) {
                    Ok(())
                } else {
                    Err(format!("expected {allowed}"))
                }
            }
        }
    }

    /// The allowed values: an interval such as `[0.1, 4]` or `[1, inf)`, or
    /// `one of a, b, c`.
    pub fn allowed(&self) -> String {
        match *self {
            ParamKind::Float { min, max, .. } => interval(
                (min > f64::NEG_INFINITY).then(|| fmt_exact(min)),
                (max < f64::INFINITY).then(|| fmt_exact(max)),
            ),
            ParamKind::Int { min, max, .. } => interval(
                (min > i64::MIN).then(|| min.to_string()),
                (max < i64::MAX).then(|| max.to_string()),
            ),
            ParamKind::Choice { options, .. } => format!("one of {}", options.join(", ")),
        }
    }

    /// Type, allowed values and default in a few words, e.g.
    /// `float in [0.1, 4], default 1.5`.
    pub fn describe(&self) -> String {
        match *self {
            ParamKind::Float { default, .. } => {
                format!(
                    "float in {}, default {}",
                    self.allowed(),
                    fmt_exact(default)
                )
            }
            ParamKind::Int { default, .. } => {
                format!("integer in {}, default {default}", self.allowed())
            }
            ParamKind::Choice { default, .. } => format!("{}, default {default}", self.allowed()),
        }
    }
}

/// The shortest text that reads back as `v`: `0.1`, `1000`, `1e-9`.
fn fmt_exact(v: f64) -> String {
    if v == 0.0 || (1e-3..1e4).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An inclusive interval with optional ends: `[a, b]`, `[a, inf)`, `(-inf, b]`.
fn interval(min: Option<String>, max: Option<String>) -> String {
    format!(
        "{}, {}",
        min.map_or("(-inf".to_string(), |m| format!("[{m}")),
        max.map_or("inf)".to_string(), |m| format!("{m}]"))
    )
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

/// Everything a case reports; rendered to `report.md` by the runner.
#[derive(Clone, Debug, Default)]
pub struct CaseReport {
    /// Set-up of the runs, one bullet each.
    pub setup: Vec<String>,
    /// Choices taken from DESIGN.md where the paper is silent, one bullet each.
    pub choices: Vec<String>,
    pub sections: Vec<Section>,
    pub gates: Vec<Gate>,
}

/// A titled part of a report: paragraphs, then tables, then figures.
#[derive(Clone, Debug, Default)]
pub struct Section {
    pub heading: String,
    pub paragraphs: Vec<String>,
    pub tables: Vec<Table>,
    pub figures: Vec<Figure>,
}

/// A table cell; numbers are formatted by the report writer.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Text(String),
    Int(i64),
    /// A floating-point value shown in scientific notation (errors, residuals).
    Sci(f64),
    /// A floating-point value shown with fixed decimals (orders, ratios).
    Fixed(f64, usize),
}

/// A table of results; also written as `<name>.csv`.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// File stem of the CSV file (unique within the case).
    pub name: String,
    pub caption: String,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    DashedLine,
    Markers,
    LineMarkers,
}

/// One curve of a line plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

/// A reference slope triangle drawn on a log-log plot.
#[derive(Clone, Debug)]
pub struct SlopeTriangle {
    pub order: f64,
    pub label: String,
}

/// An x-y plot of several series (log-log error plots, histories, sweeps).
#[derive(Clone, Debug)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub slope_triangles: Vec<SlopeTriangle>,
}

/// A scalar field sampled at scattered points (particle maps), drawn as
/// coloured dots on an equal-aspect x-y frame.
#[derive(Clone, Debug)]
pub struct FieldPlot {
    pub title: String,
    pub value_label: String,
    /// (x, y, value) per particle.
    pub points: Vec<(f64, f64, f64)>,
    /// Plot window: (x_min, x_max, y_min, y_max).
    pub bounds: (f64, f64, f64, f64),
}

#[derive(Clone, Debug)]
pub enum Plot {
    Lines(LinePlot),
    Field(FieldPlot),
}

/// A PNG figure plus the CSV of the data behind it.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem for `<name>.png` and `<name>.csv` (unique within the case).
    pub name: String,
    pub caption: String,
    pub plot: Plot,
}

/// What a measured value must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Criterion {
    AtLeast(f64),
    AtMost(f64),
    /// `|measured - expected| <= tolerance`.
    Within {
        expected: f64,
        tolerance: f64,
    },
    /// `|measured - expected| <= relative * |expected|`.
    WithinRelative {
        expected: f64,
        relative: f64,
    },
}

impl Criterion {
    pub fn is_met(&self, measured: f64) -> bool {
        if !measured.is_finite() {
            return false;
        }
        match *self {
            Criterion::AtLeast(bound) => measured >= bound,
            Criterion::AtMost(bound) => measured <= bound,
            Criterion::Within {
                expected,
                tolerance,
            } => (measured - expected).abs() <= tolerance,
            Criterion::WithinRelative { expected, relative } => {
                (measured - expected).abs() <= relative * expected.abs()
            }
        }
    }

    /// Human-readable form, e.g. `>= 1.70` or `1.570 +- 3%`.
    pub fn describe(&self) -> String {
        match *self {
            Criterion::AtLeast(b) => format!(">= {}", fmt_num(b)),
            Criterion::AtMost(b) => format!("<= {}", fmt_num(b)),
            Criterion::Within {
                expected,
                tolerance,
            } => format!("{} +- {}", fmt_num(expected), fmt_num(tolerance)),
            Criterion::WithinRelative { expected, relative } => {
                format!("{} +- {}%", fmt_num(expected), fmt_num(100.0 * relative))
            }
        }
    }
}

/// Formats a gate bound compactly: fixed notation for moderate magnitudes,
/// scientific otherwise.
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

/// A pass/fail check on one measured number.
#[derive(Clone, Debug)]
pub struct Gate {
    pub name: String,
    pub measured: f64,
    pub criterion: Criterion,
}

impl Gate {
    pub fn new(name: impl Into<String>, measured: f64, criterion: Criterion) -> Self {
        Self {
            name: name.into(),
            measured,
            criterion,
        }
    }

    pub fn passed(&self) -> bool {
        self.criterion.is_met(self.measured)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIGMA: ParamKind = ParamKind::Float {
        default: 1.5,
        min: 0.1,
        max: 4.0,
    };

    #[test]
    fn parameter_values_are_checked_against_their_kind() {
        assert_eq!(SIGMA.check("0.1"), Ok(()));
        assert_eq!(SIGMA.check(" 4 "), Ok(()));
        assert_eq!(SIGMA.check("-1"), Err("must lie in [0.1, 4]".into()));
        assert_eq!(
            SIGMA.check("abc"),
            Err("expected a finite number in [0.1, 4]".into())
        );
        assert!(SIGMA.check("NaN").is_err());
        let open = ParamKind::Float {
            default: 5.0,
            min: 1e-9,
            max: f64::INFINITY,
        };
        assert!(open.check("inf").is_err());
        assert_eq!(open.check("1e300"), Ok(()));
        assert_eq!(open.describe(), "float in [1e-9, inf), default 5");

        let degree = ParamKind::Int {
            default: 2,
            min: 1,
            max: 3,
        };
        assert_eq!(degree.check("3"), Ok(()));
        assert_eq!(degree.check("4"), Err("must lie in [1, 3]".into()));
        assert_eq!(
            degree.check("2.0"),
            Err("expected an integer in [1, 3]".into())
        );
        let below = ParamKind::Int {
            default: 0,
            min: i64::MIN,
            max: 0,
        };
        assert_eq!(below.describe(), "integer in (-inf, 0], default 0");

        let flux = ParamKind::Choice {
            default: "rusanov",
            options: &["rusanov", "hllc"],
        };
        assert_eq!(flux.check("hllc"), Ok(()));
        assert_eq!(
            flux.check("roe"),
            Err("expected one of rusanov, hllc".into())
        );
        assert_eq!(flux.describe(), "one of rusanov, hllc, default rusanov");
        assert_eq!(SIGMA.describe(), "float in [0.1, 4], default 1.5");
    }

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
