//! Runs cases and writes their reports: per case `report.md`, the CSV of every
//! table, the PNG and CSV of every figure and a `summary.csv` of its gates;
//! across cases an index `README.md` in the output folder. Before anything
//! runs, [`check_overrides`] validates the `--set` parameters against the cases
//! and [`run_cases`] locks the output folder and checks that every case folder
//! is verify's ([`crate::outdir`]); a case's new report is written beside the
//! old one and swapped in only when complete.

use std::collections::BTreeMap;
use std::fs;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::{anyhow, bail, Context as _, Result};

use crate::harness::{Busy, Case, CaseReport, Context, Gate, RunTally};
use crate::outdir::{CaseFolder, OutRoot};
use crate::plot;
use crate::report::{
    commit_and_date, fmt_duration, fmt_measured, render_markdown, status, RunMeta,
};
use crate::tables::{write_figure_csv, write_table_csv};

mod summary;

pub use summary::rewrite_index;
use summary::{write_index, write_summary};

/// Name of the per-case gate summary the index is built from.
const SUMMARY: &str = "summary.csv";

/// Counts over one invocation of [`run_cases`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunSummary {
    /// Gates that were not met.
    pub failed_gates: usize,
    /// One line `<case>: <message>` per case that returned an error, panicked,
    /// or whose outputs could not be written.
    pub errors: Vec<String>,
    /// Gates that were met.
    pub passed_gates: usize,
    /// Whether Ctrl-C (or SIGTERM) stopped the run before every case ended.
    pub interrupted: bool,
}

impl RunSummary {
    /// Whether every gate passed and no case errored.
    pub fn success(&self) -> bool {
        self.failed_gates == 0 && self.errors.is_empty()
    }
}

/// Checks the `--set` overrides against the parameters the `cases` declare,
/// before any of them runs.
///
/// A name no case declares is an error that lists what each case accepts; a
/// value is checked against the [`ParamSpec`](crate::harness::ParamSpec) of
/// every case that declares its name, and the first mismatch is an error
/// naming the parameter, the value and what is allowed.
pub fn check_overrides(cases: &[&dyn Case], overrides: &BTreeMap<String, String>) -> Result<()> {
    for (name, value) in overrides {
        let mut declared = false;
        for case in cases {
            for spec in case.parameters().iter().filter(|spec| spec.name == name) {
                declared = true;
                if let Err(allowed) = spec.kind.check(value) {
                    bail!(
                        "invalid value `{value}` for parameter `{name}` of {}: {allowed}",
                        case.name()
                    );
                }
            }
        }
        if !declared {
            let accepted: Vec<String> = cases
                .iter()
                .map(|case| {
                    let names: Vec<&str> = case.parameters().iter().map(|p| p.name).collect();
                    if names.is_empty() {
                        format!("{} accepts none", case.name())
                    } else {
                        format!("{} accepts {}", case.name(), names.join(", "))
                    }
                })
                .collect();
            bail!("unknown parameter `{name}`; {}", accepted.join("; "));
        }
    }
    Ok(())
}

/// Refuses, on several ranks, a case that does not run there.
pub fn check_ranks(refs: &[&dyn Case]) -> Result<()> {
    let Some(case) = refs.iter().find(|case| !case.runs_on_ranks()) else {
        return Ok(());
    };
    let on_ranks: Vec<&str> = crate::cases::all()
        .iter()
        .filter(|c| c.runs_on_ranks())
        .map(|c| c.name())
        .collect();
    bail!(
        "case {} does not run on several ranks (only {} {}); run it without mpiexec",
        case.name(),
        on_ranks.join(", "),
        if on_ranks.len() == 1 { "does" } else { "do" }
    )
}

/// Runs `cases` one after another in `ctx` and writes their reports under
/// `ctx.out_dir`, printing one line per gate and per error to stdout.
///
/// The output folder is locked for the run, and every case folder checked
/// before anything is deleted. A case that fails (error or panic) is
/// reported as `ERROR` and counted; the other cases still run. Returns an
/// error only if the output folder is refused or its index cannot be written.
/// On several ranks this is rank 0's part: it tells the others, which run
/// [`follow_cases`], whether the folders are ready and each case goes ahead.
pub fn run_cases(cases: &[&dyn Case], ctx: &Context) -> Result<RunSummary> {
    let (root, folders) = told_to_ranks(ctx, open_folders(cases, ctx))?;
    let (commit, date) = commit_and_date();
    let start = Instant::now();
    let mut summary = RunSummary::default();
    let mut rows = Vec::new();
    let mut kept = Vec::new();
    for (&case, folder) in cases.iter().zip(&folders) {
        if ctx.control.stop.load(Ordering::SeqCst) {
            summary.interrupted = true;
            break;
        }
        let outcome = run_case(case, ctx, folder, &commit, &date);
        summary.passed_gates += outcome.passed;
        summary.failed_gates += outcome.failed;
        rows.push((
            case.name(),
            outcome.wall,
            outcome.passed,
            outcome.failed,
            outcome.error.is_some(),
        ));
        if let (Some(error), true) = (&outcome.error, outcome.kept_previous) {
            kept.push((case.name().to_string(), error.clone()));
        }
        summary.errors.extend(outcome.error);
        if ctx.control.stop.load(Ordering::SeqCst) {
            summary.interrupted = true;
            break;
        }
    }
    if cases.len() > 1 {
        print!("{}", summary_table(&rows, start.elapsed().as_secs_f64()));
    }
    println!(
        "total: {} case(s) in {}: {} gate(s) passed, {} failed, {} case error(s)",
        cases.len(),
        fmt_duration(start.elapsed().as_secs_f64()),
        summary.passed_gates,
        summary.failed_gates,
        summary.errors.len()
    );
    write_index(&root, &ctx.out_dir, &commit, &date, &kept)?;
    Ok(summary)
}

/// The output folder, locked, and the folder of each case, checked.
fn open_folders(cases: &[&dyn Case], ctx: &Context) -> Result<(OutRoot, Vec<CaseFolder>)> {
    let root = OutRoot::open(&ctx.out_dir, ctx.control.force)?;
    let folders = cases
        .iter()
        .map(|case| root.case_folder(case.name()))
        .collect::<Result<Vec<_>>>()?;
    Ok((root, folders))
}

/// `result` of rank 0 told to the other ranks of a run on several ranks,
/// which go on only when it is a success ([`follow_cases`]).
fn told_to_ranks<T>(ctx: &Context, result: Result<T>) -> Result<T> {
    if let Some(ranks) = &ctx.ranks {
        ranks.agree(result.is_ok());
    }
    result
}

/// [`run_cases`] on a rank other than 0 of a run on several ranks: the
/// same case code, so that the collectives match, where rank 0 goes on
/// (its folders ready), writing and printing nothing (rank 0 reports).
/// Counts the gates and errors of this rank's runs.
pub fn follow_cases(cases: &[&dyn Case], ctx: &Context) -> RunSummary {
    let mut summary = RunSummary::default();
    let ranks = ctx
        .ranks
        .as_ref()
        .expect("a follower runs on several ranks");
    if !ranks.agree(true) {
        return summary;
    }
    for &case in cases {
        if !ranks.agree(true) {
            continue;
        }
        match run_guarded(case, ctx) {
            Ok(report) => {
                let passed = report.gates.iter().filter(|g| g.passed()).count();
                summary.passed_gates += passed;
                summary.failed_gates += report.gates.len() - passed;
            }
            Err(e) => summary
                .errors
                .push(format!("{}: {}", case.name(), one_line_error(&e))),
        }
    }
    summary
}

/// The table printed after several cases: per case its wall time, gates
/// passed and failed and whether it stopped with an error, then the total
/// wall time. `rows` are `(case, wall seconds, passed, failed, error)`.
fn summary_table(rows: &[(&str, f64, usize, usize, bool)], total: f64) -> String {
    let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0).max(5);
    let mut out = format!(
        "\nsummary:\n  {:<width$}  {:>12}  {:>6}  {:>6}\n",
        "case", "wall time", "passed", "failed"
    );
    for &(name, wall, passed, failed, error) in rows {
        out.push_str(&format!(
            "  {name:<width$}  {:>12}  {passed:>6}  {failed:>6}{}\n",
            fmt_duration(wall),
            if error { "  ERROR" } else { "" }
        ));
    }
    let (passed, failed) = rows.iter().fold((0, 0), |(p, f), r| (p + r.2, f + r.3));
    out.push_str(&format!(
        "  {:<width$}  {:>12}  {passed:>6}  {failed:>6}\n",
        "total",
        fmt_duration(total)
    ));
    out
}

/// What one case contributed to the [`RunSummary`].
struct CaseOutcome {
    /// Wall time of the case, seconds.
    wall: f64,
    passed: usize,
    failed: usize,
    /// `<case>: <message>` if the case failed.
    error: Option<String>,
    /// Whether the case failed and its folder keeps the report of an
    /// earlier run whole.
    kept_previous: bool,
}

fn run_case(
    case: &dyn Case,
    ctx: &Context,
    folder: &CaseFolder,
    commit: &str,
    date: &str,
) -> CaseOutcome {
    let name = case.name();
    let start = Instant::now();
    ctx.control.take_resumed_wall();
    ctx.control.take_tally();
    let result = told_to_ranks(ctx, folder.prepare(resumes_in_place(ctx)))
        .and_then(|()| run_guarded(case, ctx));
    let wall = start.elapsed().as_secs_f64();
    let earlier = ctx.control.take_resumed_wall();
    let meta = RunMeta {
        size: ctx.size,
        commit: commit.to_string(),
        date: date.to_string(),
        wall_seconds: wall + earlier,
        earlier_wall_seconds: earlier,
        threads: ctx.threads,
        overrides: overrides(case, ctx),
    };
    let tally = ctx.control.take_tally();
    let _busy = Busy::start();
    let (gates, error, kept_previous) = match result {
        Ok(mut report) => {
            report.setup.extend(overrides_bullet(&meta.overrides));
            let blew_up = all_blew_up(&tally);
            match publish_report(case, &report, &meta, folder, blew_up.as_ref()) {
                Ok(()) => (report.gates, blew_up, false),
                Err(e) => {
                    let kept = publish_error(case, &meta, folder, &e);
                    (report.gates, Some(e), kept)
                }
            }
        }
        Err(e) => {
            let kept = publish_error(case, &meta, folder, &e);
            (vec![], Some(e), kept)
        }
    };
    print_outcome(name, &gates, error.as_ref(), wall);
    let passed = gates.iter().filter(|g| g.passed()).count();
    CaseOutcome {
        wall,
        passed,
        failed: gates.len() - passed,
        error: error.map(|e| format!("{name}: {}", one_line_error(&e))),
        kept_previous,
    }
}

/// The error of a case whose every simulation blew up, if it is one.
fn all_blew_up(tally: &RunTally) -> Option<anyhow::Error> {
    (tally.runs > 0 && tally.blown_up == tally.runs).then(|| {
        anyhow!(
            "every run blew up ({} of {}); the first: {}",
            tally.blown_up,
            tally.runs,
            tally.first_blow_up.as_deref().unwrap_or("no message")
        )
    })
}

/// Writes the report, its files and `summary.csv` (with an `ERROR` row
/// when `error`) beside the earlier report, then swaps them in.
fn publish_report(
    case: &dyn Case,
    report: &CaseReport,
    meta: &RunMeta,
    folder: &CaseFolder,
    error: Option<&anyhow::Error>,
) -> Result<()> {
    folder.replace_report(|staging| {
        write_outputs(case, report, meta, staging)?;
        write_summary(staging, case.name(), meta, &report.gates, error)
    })
}

/// Leaves a report that says what happened to a case that failed: a short
/// `report.md` and a `summary.csv` with its `ERROR` row, unless the folder
/// holds an earlier report, which it then keeps whole. Returns whether it did.
fn publish_error(
    case: &dyn Case,
    meta: &RunMeta,
    folder: &CaseFolder,
    error: &anyhow::Error,
) -> bool {
    let name = case.name();
    let kept = folder.has_report();
    let written = if kept {
        folder.write_marker()
    } else {
        let md = format!(
            "# {name}: {}\n\n**ERROR** after {}: {}\n",
            case.title(),
            fmt_duration(meta.wall_seconds - meta.earlier_wall_seconds),
            one_line_error(error)
        );
        folder.replace_report(|staging| {
            let path = staging.join("report.md");
            fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
            write_summary(staging, name, meta, &[], Some(error))
        })
    };
    if let Err(e) = written {
        eprintln!("warning: {name}: could not record the error: {e:#}");
    }
    kept
}

/// Prints the case's gate lines, its error and its closing line.
fn print_outcome(name: &str, gates: &[Gate], error: Option<&anyhow::Error>, wall: f64) {
    for gate in gates {
        println!(
            "{}  {}  {}  measured={}  {}",
            status(gate),
            name,
            gate.name,
            fmt_measured(gate.measured),
            gate.criterion.describe()
        );
    }
    if let Some(e) = error {
        println!("ERROR {name}: {}", one_line_error(e));
    }
    let passed = gates.iter().filter(|g| g.passed()).count();
    println!(
        "      {name}: {} in {} ({} gate(s): {passed} passed, {} failed)",
        if error.is_some() { "ERROR" } else { "done" },
        fmt_duration(wall),
        gates.len(),
        gates.len() - passed
    );
}

/// The parameters of `case` that `--set` or `--config` overrode, as
/// `name = value`, in the order of `Case::parameters`.
fn overrides(case: &dyn Case, ctx: &Context) -> Vec<String> {
    case.parameters()
        .iter()
        .filter_map(|spec| {
            let value = ctx.overrides.get(spec.name)?;
            Some(format!("{} = {}", spec.name, value.trim()))
        })
        .collect()
}

/// A set-up bullet naming the overridden parameters, if any.
fn overrides_bullet(set: &[String]) -> Option<String> {
    (!set.is_empty()).then(|| {
        format!(
            "Parameters set on the command line: {} (the other settings are those of the size).",
            set.join(", ")
        )
    })
}

/// Whether `--resume` names the output folder itself, so the checkpoints
/// and ParaView files of the case folders must survive the fresh start.
fn resumes_in_place(ctx: &Context) -> bool {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    ctx.control
        .resume_from
        .as_deref()
        .is_some_and(|dir| same(dir, &ctx.out_dir))
}

/// Runs the case, turning a panic into an error.
fn run_guarded(case: &dyn Case, ctx: &Context) -> Result<CaseReport> {
    catch_unwind(AssertUnwindSafe(|| case.run(ctx))).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown payload".to_string());
        Err(anyhow!("panicked: {message}"))
    })
}

fn one_line_error(e: &anyhow::Error) -> String {
    format!("{e:#}")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// Writes `report.md`, the tables' CSV files and the figures' PNG and CSV
/// files into `dir`.
fn write_outputs(case: &dyn Case, report: &CaseReport, meta: &RunMeta, dir: &Path) -> Result<()> {
    let md = render_markdown(case, report, meta);
    let path = dir.join("report.md");
    fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
    for section in &report.sections {
        for table in &section.tables {
            write_table_csv(table, &dir.join(format!("{}.csv", table.name)))?;
        }
        for figure in &section.figures {
            plot::render(figure, &dir.join(format!("{}.png", figure.name)))
                .with_context(|| format!("figure `{}`", figure.name))?;
            write_figure_csv(figure, &dir.join(format!("{}.csv", figure.name)))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
