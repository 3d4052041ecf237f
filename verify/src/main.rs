//! Command-line interface of the verification harness.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::builder::RangedU64ValueParser;
use clap::error::ErrorKind;
use clap::{Parser, Subcommand};

use verify::cases;
use verify::config::{read_config, show};
use verify::harness::{Busy, Case, CaseRanks, Context, RunControl, Size, Verbosity};
use verify::report::fmt_duration;
use verify::runner::{check_overrides, check_ranks, follow_cases, run_cases, RunSummary};

/// Runs the verification cases of the SPH-MLS paper and writes Markdown reports
/// with figures, CSV data and pass/fail gates.
#[derive(Debug, Parser)]
#[command(name = "verify", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,

    /// How much work each case does: quick for tests, small for routine runs, paper for the paper's resolutions. Paper first prints a rough time estimate per case from its work (particles x steps) and a rate measured on a 2-core machine, scaled by the thread count.
    #[arg(long, global = true, value_enum, default_value_t = Size::Small)]
    size: Size,

    /// Folder the reports are written to, one sub-folder per case plus an index README.md.
    #[arg(long, global = true, value_name = "DIR", default_value = "reports")]
    out: PathBuf,

    /// Folder of public reference curves; defaults to ../shared/reference when that folder exists.
    #[arg(long, global = true, value_name = "DIR")]
    reference_dir: Option<PathBuf>,

    /// Number of worker threads (at least 1); defaults to the available parallelism.
    #[arg(long, global = true, value_name = "N", value_parser = RangedU64ValueParser::<usize>::new().range(1..))]
    threads: Option<usize>,

    /// Overrides a case parameter (repeatable); `verify list` shows the parameters of each case.
    #[arg(long = "set", global = true, value_name = "NAME=VALUE", value_parser = parse_assignment)]
    set: Vec<(String, String)>,

    /// Reads case parameters from a TOML file of `name = value` lines (`verify show CASE` writes one); `--set` wins over it.
    #[arg(long, global = true, value_name = "FILE")]
    config: Option<PathBuf>,

    /// Writes ParaView files (.vtu per output, .pvd index) of every run each T of simulated time; the same as `--set output_every=T`.
    #[arg(long, global = true, value_name = "T")]
    output_every: Option<String>,

    /// Writes a checkpoint of every run each T of simulated time (and at its end); the same as `--set checkpoint_every=T`.
    #[arg(long, global = true, value_name = "T")]
    checkpoint_every: Option<String>,

    /// Writes into output folders that verify did not make (no `.verify` marker) or that hold files it did not write, and replaces an index README.md it did not write; other files are left where they are. Without it such a folder is refused, naming its first foreign file.
    #[arg(long, global = true)]
    force: bool,

    /// Continues the runs from the checkpoints under DIR, an earlier `--out` folder (usually the same as `--out`); runs without a checkpoint there start afresh.
    #[arg(long, global = true, value_name = "DIR")]
    resume: Option<PathBuf>,

    /// Prints no progress, only the gate lines and the summary.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,

    /// Prints one diagnostic line per time step.
    #[arg(short, long, global = true)]
    verbose: bool,
}

/// Splits `NAME=VALUE` at the first `=`.
fn parse_assignment(arg: &str) -> Result<(String, String), String> {
    match arg.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_string(), value.to_string()))
        }
        Some(_) => Err("the parameter name before `=` is empty".to_string()),
        None => Err("expected NAME=VALUE, found no `=`".to_string()),
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Lists every case with its title, paper section and what it runs at each size.
    List,
    /// Runs the named cases and writes their reports.
    Run {
        /// Names of the cases to run, as shown by `verify list`.
        #[arg(required = true, value_name = "CASE")]
        cases: Vec<String>,
    },
    /// Runs every case and writes their reports.
    All,
    /// Rewrites the index README.md of the `--out` folder from the case folders and report sets in it (and links the other Markdown pages beside it), running nothing (after copying a report set in).
    Index,
    /// Prints the resolved parameters of a case (defaults, `--config`, `--set`) as a TOML case file.
    Show {
        /// Name of the case, as shown by `verify list`.
        #[arg(value_name = "CASE")]
        case: String,
    },
}

/// The most worker threads per core `--threads` may ask for.
const MAX_THREADS_PER_CORE: usize = 8;

/// The longest word of an error message shown whole; longer ones (a value
/// pasted by mistake, say) are cut.
const MAX_WORD: usize = 200;

/// An error with the exit code it should end the process with.
struct Failure {
    message: String,
    code: u8,
}

impl Failure {
    fn usage(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            code: 2,
        }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure {
            message: format!("{e:#}"),
            code: 1,
        }
    }
}

fn main() -> ExitCode {
    default_sigpipe();
    #[cfg(feature = "mpi")]
    let Some((universe, _)) = mpi::initialize_with_threading(mpi::Threading::Serialized) else {
        eprintln!("error: MPI could not be started");
        return ExitCode::FAILURE;
    };
    #[cfg(feature = "mpi")]
    let ranks = several_ranks(&universe);
    #[cfg(not(feature = "mpi"))]
    let ranks = None;
    let writes = ranks.as_ref().is_none_or(CaseRanks::is_root);
    let result = match Cli::try_parse() {
        Ok(cli) => run(cli, ranks),
        // Help and version go to stdout; a bare `verify` shows the help.
        Err(e)
            if !e.use_stderr()
                || e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand =>
        {
            e.exit()
        }
        Err(e) => Err(Failure::usage(clap_message(&e))),
    };
    match result {
        Ok(code) => code,
        Err(failure) => {
            if writes {
                eprintln!("error: {}", clipped(&failure.message));
            }
            ExitCode::from(failure.code)
        }
    }
}

/// The ranks of an `mpiexec -n N` run with N > 1 (feature `mpi`); `None`
/// for one rank, which runs as a process without MPI does.
#[cfg(feature = "mpi")]
fn several_ranks(universe: &mpi::environment::Universe) -> Option<CaseRanks> {
    use sphmls::parallel::{MpiRanks, Ranks};
    let ranks = MpiRanks::new(universe.world());
    (ranks.size() > 1).then(|| CaseRanks::new(ranks))
}

/// Lets SIGPIPE end the process, as it ends `cat` or `ls`, when stdout is a
/// pipe whose reader has gone (`verify list | head -1`). The Rust runtime
/// ignores SIGPIPE, so such a write fails with `BrokenPipe` and `println!`
/// panics; with the default action the process ends quietly at the first
/// write nobody reads, wherever it is. A run ended this way keeps its last
/// checkpoint whole (they are renamed into place).
fn default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: installs the default action, no handler code, before any other
    // thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// A clap error as one line: its message and tips, without the `error:`
/// prefix, the usage line and the pointer to `--help`.
fn clap_message(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|line| !line.starts_with("Usage:"))
        .filter(|line| !line.is_empty() && !line.starts_with("For more information"))
        .collect();
    let joined = lines.join(" ");
    joined
        .strip_prefix("error:")
        .unwrap_or(&joined)
        .trim()
        .to_string()
}

fn run(cli: Cli, ranks: Option<CaseRanks>) -> Result<ExitCode, Failure> {
    let writes = ranks.as_ref().is_none_or(CaseRanks::is_root);
    if !writes && !matches!(cli.command, Command::Run { .. } | Command::All) {
        // Listing, indexing and showing are rank 0's alone.
        return Ok(ExitCode::SUCCESS);
    }
    let selected = match &cli.command {
        Command::List => {
            list();
            return Ok(ExitCode::SUCCESS);
        }
        Command::Index => {
            verify::runner::rewrite_index(&cli.out, cli.force)?;
            println!("wrote {}", cli.out.join("README.md").display());
            return Ok(ExitCode::SUCCESS);
        }
        Command::All => cases::all(),
        Command::Run { cases: names } => select(names)?,
        Command::Show { case } => select(std::slice::from_ref(case))?,
    };
    let refs: Vec<&dyn Case> = selected.iter().map(|case| case.as_ref()).collect();
    let overrides = overrides(&cli, &refs)?;
    if ranks.is_some() {
        check_ranks(&refs).map_err(|e| Failure::usage(format!("{e:#}")))?;
    }
    let reference_dir = reference_dir(cli.reference_dir)?;
    let threads = threads(cli.threads)?;
    if let Some(dir) = &cli.resume {
        check_resume_dir(dir, &refs)?;
    }
    let verbosity = match (cli.quiet || !writes, cli.verbose) {
        (true, _) => Verbosity::Quiet,
        (_, true) => Verbosity::Verbose,
        _ => Verbosity::Normal,
    };
    let ctx = Context {
        size: cli.size,
        out_dir: cli.out,
        reference_dir,
        threads,
        overrides,
        control: RunControl {
            verbosity,
            resume_from: cli.resume,
            stop: Arc::new(AtomicBool::new(false)),
            force: cli.force,
            ..Default::default()
        },
        ranks,
    };
    for case in &refs {
        case.validate(&ctx).map_err(|e| {
            Failure::usage(format!("{}: {}", case.name(), one_line(&format!("{e:#}"))))
        })?;
    }
    if let Command::Show { .. } = cli.command {
        print!("{}", show(refs[0], &ctx));
        return Ok(ExitCode::SUCCESS);
    }
    check_memory(&refs, &ctx)?;
    if ctx.size == Size::Paper && verbosity != Verbosity::Quiet {
        print_estimates(&refs, &ctx, threads);
    }
    install_ctrlc(&ctx)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Failure::from(anyhow::anyhow!("building a pool of {threads} threads: {e}")))?;
    if !writes {
        let summary = pool.install(|| follow_cases(&refs, &ctx));
        return Ok(ExitCode::from(u8::from(!summary.success())));
    }
    let summary = pool.install(|| run_cases(&refs, &ctx))?;
    exit_code(&summary, &ctx.out_dir)
}

/// The parameter overrides of `--config`, `--set` and the flags that stand for
/// parameters (`--output-every`, `--checkpoint-every`), checked against `refs`.
fn overrides(cli: &Cli, refs: &[&dyn Case]) -> Result<BTreeMap<String, String>, Failure> {
    let usage = |e: anyhow::Error| Failure::usage(format!("{e:#}"));
    let mut overrides = match &cli.config {
        Some(path) => read_config(path, refs).map_err(usage)?,
        None => BTreeMap::new(),
    };
    let mut given = BTreeMap::new();
    let flags = [
        ("output_every", cli.output_every.clone()),
        ("checkpoint_every", cli.checkpoint_every.clone()),
    ];
    let flags = flags
        .into_iter()
        .filter_map(|(name, value)| Some((name.to_string(), value?)));
    for (name, value) in cli.set.iter().cloned().chain(flags) {
        if given.insert(name.clone(), value.clone()).is_some() {
            return Err(Failure::usage(format!(
                "parameter `{name}` is set more than once"
            )));
        }
        overrides.insert(name, value);
    }
    check_overrides(refs, &overrides).map_err(usage)?;
    Ok(overrides)
}

/// The folder of reference curves: `given` if it is one, else `../shared/reference` where it exists.
fn reference_dir(given: Option<PathBuf>) -> Result<Option<PathBuf>, Failure> {
    Ok(match given {
        Some(dir) if dir.is_dir() => Some(dir),
        Some(dir) if dir.exists() => {
            return Err(Failure::usage(format!(
                "reference directory {} is not a directory",
                dir.display()
            )))
        }
        Some(dir) => {
            return Err(Failure::usage(format!(
                "reference directory {} does not exist",
                dir.display()
            )))
        }
        None => Some(PathBuf::from("../shared/reference")).filter(|dir| dir.is_dir()),
    })
}

/// The worker thread count: `given`, or the available parallelism.
fn threads(given: Option<usize>) -> Result<usize, Failure> {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let threads = given.unwrap_or(cores);
    if threads > MAX_THREADS_PER_CORE * cores {
        return Err(Failure::usage(format!(
            "--threads {threads} is more than {MAX_THREADS_PER_CORE} times the {cores} core(s) \
             here (at most {}): the extra threads only wait for one another, and a stop \
             (Ctrl-C, SIGTERM) waits for every one of them",
            MAX_THREADS_PER_CORE * cores
        )));
    }
    Ok(threads)
}

/// Prints the rough time of each case of `refs` that has an estimate.
fn print_estimates(refs: &[&dyn Case], ctx: &Context, threads: usize) {
    let estimates: Vec<String> = refs
        .iter()
        .filter_map(|case| Some((case.name(), case.estimated_seconds(ctx)?)))
        .map(|(name, secs)| format!("{name} ~{}", fmt_duration(secs)))
        .collect();
    if !estimates.is_empty() {
        println!(
            "note: --size paper is for people with time; rough estimate with {threads} thread(s) here: {}",
            estimates.join(", ")
        );
    }
}

/// Installs the Ctrl-C handler: it leaves at once outside the time loops, and
/// inside them asks the runs to stop with a checkpoint (a second one leaves).
/// On several ranks (`mpiexec` passes the signal to every rank) the ranks
/// stop at the same step, and rank 0 alone says so.
fn install_ctrlc(ctx: &Context) -> Result<(), Failure> {
    let stop = ctx.control.stop.clone();
    let out = ctx.out_dir.clone();
    let talks = ctx.writes();
    ctrlc::set_handler(move || {
        if !Busy::any() {
            // Set-up or analysis: nothing to save, so no reason to wait.
            if talks {
                eprintln!(
                    "error: interrupted; the checkpoints written so far are under {0}; continue with the same command and `--resume {0}`",
                    out.display()
                );
            }
            std::process::exit(130);
        }
        if stop.swap(true, Ordering::SeqCst) {
            // A second Ctrl-C: the checkpoints on disk are whole (they are
            // renamed into place), so leaving at once loses nothing saved.
            std::process::exit(130);
        }
        if talks {
            eprintln!("\nstopping after the current step and saving a checkpoint (Ctrl-C again to quit at once)");
        }
    })
    .map_err(|e| Failure::from(anyhow::anyhow!("installing the Ctrl-C handler: {e}")))
}

/// The exit of a run: success, or one line on stderr saying why not.
fn exit_code(summary: &RunSummary, out_dir: &Path) -> Result<ExitCode, Failure> {
    if summary.interrupted {
        return Err(Failure {
            message: format!(
                "interrupted; the checkpoints are under {0}; continue with the same command and `--resume {0}`",
                out_dir.display()
            ),
            code: 130,
        });
    }
    // One line on stderr says why the exit code is non-zero.
    let message = match summary.errors.as_slice() {
        [] if summary.success() => return Ok(ExitCode::SUCCESS),
        [] => format!(
            "{} gate(s) failed; see {}",
            summary.failed_gates,
            out_dir.join("README.md").display()
        ),
        [one] => one.clone(),
        many => format!("{} cases failed: {}", many.len(), many.join("; ")),
    };
    Err(Failure { message, code: 1 })
}

/// `message` on one line, each word longer than [`MAX_WORD`] characters cut
/// to its start and its length.
fn clipped(message: &str) -> String {
    let words: Vec<String> = message
        .split_whitespace()
        .map(|word| match word.char_indices().nth(MAX_WORD) {
            Some((end, _)) => format!(
                "{}... ({} characters in all)",
                &word[..end],
                word.chars().count()
            ),
            None => word.to_string(),
        })
        .collect();
    words.join(" ")
}

/// Refuses a case whose largest run would need more memory than the
/// machine has available, naming both, before anything is allocated.
fn check_memory(cases: &[&dyn Case], ctx: &Context) -> Result<(), Failure> {
    let Some(available) = available_memory() else {
        return Ok(());
    };
    for case in cases {
        match case.estimated_bytes(ctx) {
            Some(needed) if needed > available => {
                let particles = case
                    .estimated_particles(ctx)
                    .map(|n| format!(" ({n} particles)"))
                    .unwrap_or_default();
                return Err(Failure::usage(format!(
                    "{}: its largest run{particles} needs about {:.1} GB of memory, more than the \
                     {:.1} GB available here; choose a smaller resolution (--set n=N)",
                    case.name(),
                    needed / 1e9,
                    available / 1e9
                )));
            }
            _ => {}
        }
    }
    Ok(())
}

/// The memory available to a new process, in bytes (`MemAvailable` of
/// `/proc/meminfo`); `None` where that is not known.
fn available_memory() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Text on one line: runs of blanks and line breaks become one space.
fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Refuses a `--resume` folder that does not exist or holds no checkpoint of
/// any selected case (a mistyped path would otherwise silently start afresh).
fn check_resume_dir(dir: &Path, cases: &[&dyn Case]) -> Result<(), Failure> {
    if !dir.is_dir() {
        return Err(Failure::usage(format!(
            "resume directory {} does not exist",
            dir.display()
        )));
    }
    let has_checkpoints = |case: &&dyn Case| {
        std::fs::read_dir(dir.join(case.name()).join("checkpoints")).is_ok_and(|entries| {
            entries.filter_map(|e| e.ok()).any(|e| {
                e.path().extension().is_some_and(|x| x == "ckpt")
                    && e.file_type().is_ok_and(|t| t.is_file())
            })
        })
    };
    if !cases.iter().any(has_checkpoints) {
        let looked: Vec<String> = cases
            .iter()
            .map(|case| {
                dir.join(case.name())
                    .join("checkpoints")
                    .display()
                    .to_string()
            })
            .collect();
        return Err(Failure::usage(format!(
            "resume directory {} holds no checkpoint (looked in {})",
            dir.display(),
            looked.join(", ")
        )));
    }
    Ok(())
}

/// The registered cases called `names`, in the order given, without repeats.
fn select(names: &[String]) -> Result<Vec<Box<dyn Case>>, Failure> {
    let mut selected: Vec<Box<dyn Case>> = vec![];
    for name in names {
        if selected.iter().any(|case| case.name() == name) {
            continue;
        }
        match cases::find(name) {
            Some(case) => selected.push(case),
            None => {
                let valid = cases::names();
                let valid = if valid.is_empty() {
                    "none are registered".to_string()
                } else {
                    format!("valid names: {}", valid.join(", "))
                };
                return Err(Failure::usage(format!("unknown case `{name}`; {valid}")));
            }
        }
    }
    Ok(selected)
}

fn list() {
    let all = cases::all();
    if all.is_empty() {
        println!("no cases are registered");
    }
    for case in &all {
        println!(
            "{}  {} ({})",
            case.name(),
            case.title(),
            case.paper_section()
        );
        for size in [Size::Quick, Size::Small, Size::Paper] {
            println!(
                "    {:<6} {}",
                format!("{}:", size.as_str()),
                case.describe_size(size)
            );
        }
        let parameters = case.parameters();
        if !parameters.is_empty() {
            println!("    parameters (--set NAME=VALUE):");
        }
        let width = parameters.iter().map(|p| p.name.len()).max().unwrap_or(0);
        for p in &parameters {
            let unset = p
                .unset
                .map(|u| format!("; not set: {u}"))
                .unwrap_or_default();
            println!(
                "      {:<width$}  {}: {}{unset}",
                p.name,
                p.kind.describe(),
                p.help
            );
        }
    }
}
