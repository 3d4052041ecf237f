//! The command line of a program built on [`crate::problem`] (an example):
//! the folder its files go into and what the driver does around the time
//! loop, as the cases take them (`--out`, `--output-every`,
//! `--checkpoint-every`, `--resume`, `-q`, `-v`, `--threads`), and the
//! program's own parameters (`--set NAME=VALUE`). Ctrl-C stops a run after
//! its current step with a checkpoint, as in `verify`.

use crate::drive::{CHECKPOINT_EVERY, OUTPUT_EVERY};
use crate::harness::{Busy, Context, RunControl, Size, Verbosity};
use anyhow::{anyhow, bail, Result};
use clap::Parser;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

/// The command line of a problem's program.
#[derive(Debug, Parser)]
pub struct RunOptions {
    /// Folder the runs write into: `DIR/<program>/vtu/` and `DIR/<program>/checkpoints/`.
    #[arg(long, value_name = "DIR", default_value = "runs")]
    pub out: PathBuf,

    /// Writes ParaView files (.vtu per output, .pvd index) each T of simulated time.
    #[arg(long, value_name = "T", value_parser = positive_time)]
    pub output_every: Option<f64>,

    /// Writes a checkpoint each T of simulated time and at the end of every run.
    #[arg(long, value_name = "T", value_parser = positive_time)]
    pub checkpoint_every: Option<f64>,

    /// Continues the runs from their checkpoints under DIR, an earlier `--out`.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,

    /// Number of worker threads (at least 1); defaults to the available parallelism.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,

    /// Sets a parameter of the program (repeatable); a name it does not read is refused.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = assignment)]
    pub set: Vec<(String, String)>,

    /// Prints no progress.
    #[arg(short, long, conflicts_with = "verbose")]
    pub quiet: bool,

    /// Prints one diagnostic line per time step.
    #[arg(short, long)]
    pub verbose: bool,

    /// The program's name: its folder under `--out`.
    #[arg(skip)]
    program: String,

    /// The names of `--set` the program has read so far.
    #[arg(skip)]
    read: Mutex<BTreeSet<String>>,
}

/// A `--output-every` or `--checkpoint-every` time: finite and positive.
fn positive_time(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(t) if t > 0.0 && t.is_finite() => Ok(t),
        _ => Err(format!(
            "expected a positive simulated time, found `{text}`"
        )),
    }
}

/// `NAME=VALUE` of `--set`.
fn assignment(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_string(), value.trim().to_string()))
        }
        _ => Err(format!("expected NAME=VALUE, found `{text}`")),
    }
}

impl RunOptions {
    /// The command line of the program `program` (clap prints the help or
    /// the usage error and exits on `--help` or a bad flag).
    pub fn from_args(program: &str) -> Self {
        Self {
            program: program.to_string(),
            ..Self::parse()
        }
    }

    /// The options of a quiet run of `program` writing into `out`, with the
    /// parameters `set` (for tests and programs that drive problems in code).
    pub fn new(program: &str, out: PathBuf, set: &[(&str, &str)]) -> Self {
        let mut opts = Self::parse_from(["problem", "-q"]);
        opts.program = program.to_string();
        opts.out = out;
        opts.set = set
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        opts
    }

    /// The names of `--set` read so far.
    fn names(&self) -> MutexGuard<'_, BTreeSet<String>> {
        self.read.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The program's folder under `--out`.
    pub fn program(&self) -> &str {
        &self.program
    }

    /// The parameter `name` given by `--set name=VALUE`, or `default`.
    pub fn param<T: FromStr>(&self, name: &str, default: T) -> Result<T> {
        self.names().insert(name.to_string());
        match self.set.iter().rev().find(|(k, _)| k == name) {
            None => Ok(default),
            Some((_, v)) => v.parse().map_err(|_| {
                anyhow!(
                    "--set {name}={v}: expected a value of type {}",
                    std::any::type_name::<T>()
                )
            }),
        }
    }

    /// The parameters read so far with their values, `name=value ...`, for
    /// the labels that tie a checkpoint to its settings.
    pub fn settings(&self) -> String {
        let read = self.names();
        let given: BTreeMap<&str, &str> = self
            .set
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        let pairs: Vec<String> = read
            .iter()
            .map(|k| format!("{k}={}", given.get(k.as_str()).unwrap_or(&"default")))
            .collect();
        pairs.join(" ")
    }

    /// The [`Context`] the driver runs under; refuses a `--set` name the
    /// program has not read.
    pub fn context(&self) -> Result<Context> {
        let read = self.names();
        if let Some((name, _)) = self.set.iter().find(|(k, _)| !read.contains(k)) {
            let known: Vec<&str> = read.iter().map(String::as_str).collect();
            bail!(
                "--set {name}: {} has no such parameter (it reads: {})",
                self.program,
                known.join(", ")
            );
        }
        let mut overrides = BTreeMap::new();
        for (name, value) in [
            (OUTPUT_EVERY.name(), self.output_every),
            (CHECKPOINT_EVERY.name(), self.checkpoint_every),
        ] {
            if let Some(t) = value {
                overrides.insert(name.to_string(), format!("{t:e}"));
            }
        }
        let verbosity = match (self.quiet, self.verbose) {
            (true, _) => Verbosity::Quiet,
            (_, true) => Verbosity::Verbose,
            _ => Verbosity::Normal,
        };
        Ok(Context {
            size: Size::Small,
            out_dir: self.out.clone(),
            reference_dir: None,
            threads: self.worker_threads(),
            overrides,
            control: RunControl {
                verbosity,
                resume_from: self.resume.clone(),
                stop: stop_flag()?,
                ..Default::default()
            },
            ranks: None,
        })
    }

    /// The worker threads: `--threads`, or every core.
    fn worker_threads(&self) -> usize {
        self.threads
            .map(usize::from)
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    }
}

/// The flag the Ctrl-C / SIGTERM handler sets, installing the handler on
/// the first call: as in `verify`, a Ctrl-C during a time loop stops it
/// after the current step with a checkpoint, a second one (or one outside
/// a time loop, where there is nothing to save) ends the process at once.
fn stop_flag() -> Result<Arc<AtomicBool>> {
    static STOP: OnceLock<std::result::Result<Arc<AtomicBool>, String>> = OnceLock::new();
    let installed = STOP.get_or_init(|| {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        ctrlc::set_handler(move || {
            if !Busy::any() || flag.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\nstopping after the current step and saving a checkpoint (Ctrl-C again to quit at once)");
        })
        .map(|()| stop)
        .map_err(|e| format!("installing the Ctrl-C handler: {e}"))
    });
    installed.clone().map_err(|e| anyhow!(e))
}
