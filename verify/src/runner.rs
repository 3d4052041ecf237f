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
use polars::prelude::*;

use crate::harness::{Busy, Case, CaseReport, Context, Gate, RunTally};
use crate::outdir::{CaseFolder, OutRoot, INDEX_HEADING};
use crate::plot;
use crate::report::{
    commit_and_date, fmt_duration, fmt_measured, render_markdown, status, RunMeta,
};
use crate::tables::{write_csv, write_figure_csv, write_table_csv};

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

/// Writes the case's `summary.csv`: one row per gate, plus an `ERROR` row
/// carrying the message when the case failed.
fn write_summary(
    dir: &Path,
    case: &str,
    meta: &RunMeta,
    gates: &[Gate],
    error: Option<&anyhow::Error>,
) -> Result<()> {
    let mut gate_names: Vec<String> = gates.iter().map(|g| g.name.clone()).collect();
    let mut measured: Vec<f64> = gates.iter().map(|g| g.measured).collect();
    let mut criteria: Vec<String> = gates.iter().map(|g| g.criterion.describe()).collect();
    let mut statuses: Vec<String> = gates.iter().map(|g| status(g).to_string()).collect();
    if let Some(e) = error {
        gate_names.push("(case error)".to_string());
        measured.push(f64::NAN);
        criteria.push(one_line_error(e));
        statuses.push("ERROR".to_string());
    }
    let n = gate_names.len();
    let repeat = |s: &str| vec![s.to_string(); n];
    let frame = DataFrame::new(
        n,
        vec![
            Column::new("case".into(), repeat(case)),
            Column::new("size".into(), repeat(meta.size.as_str())),
            Column::new("gate".into(), gate_names),
            Column::new("measured".into(), measured),
            Column::new("criterion".into(), criteria),
            Column::new("status".into(), statuses),
            Column::new("wall_s".into(), vec![meta.wall_seconds; n]),
            Column::new("commit".into(), repeat(&meta.commit)),
            Column::new("date".into(), repeat(&meta.date)),
        ],
    )?;
    write_csv(frame, &dir.join(SUMMARY))
}

/// One row of the index, as read back from a `summary.csv`.
struct IndexRow {
    case: String,
    size: String,
    gate: String,
    measured: String,
    criterion: String,
    status: String,
    commit: String,
    date: String,
}

/// Reads a case's `summary.csv` (all columns as text).
fn read_summary(path: &Path) -> Result<Vec<IndexRow>> {
    let frame = CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(Some(0))
        .try_into_reader_with_file_path(Some(path.to_path_buf()))?
        .finish()?;
    let text = |name: &str| -> Result<Vec<String>> {
        let values = match frame.column(name) {
            Ok(column) => column
                .str()?
                .iter()
                .map(|v| v.unwrap_or("").to_string())
                .collect(),
            Err(_) if matches!(name, "commit" | "date") => vec!["?".to_string(); frame.height()],
            Err(e) => return Err(e.into()),
        };
        Ok(values)
    };
    let [case, size, gate, measured, criterion, status, commit, date] = [
        "case",
        "size",
        "gate",
        "measured",
        "criterion",
        "status",
        "commit",
        "date",
    ]
    .map(text);
    let (case, size, gate, measured) = (case?, size?, gate?, measured?);
    let (criterion, status, commit, date) = (criterion?, status?, commit?, date?);
    Ok((0..frame.height())
        .map(|i| IndexRow {
            case: case[i].clone(),
            size: size[i].clone(),
            gate: gate[i].clone(),
            measured: measured[i]
                .parse::<f64>()
                .map(fmt_measured)
                .unwrap_or_else(|_| measured[i].clone()),
            criterion: criterion[i].clone(),
            status: status[i].clone(),
            commit: commit[i].clone(),
            date: date[i].clone(),
        })
        .collect())
}

/// Regenerates `out_dir/README.md` (see [`write_index`]) stamped with the
/// current commit and date, without running a case (`verify index`); the
/// folder is locked meanwhile, and an index verify did not write is refused
/// unless `force`.
pub fn rewrite_index(out_dir: &Path, force: bool) -> Result<()> {
    if !out_dir.is_dir() {
        bail!("--out {} is not a directory", out_dir.display());
    }
    let root = OutRoot::open(out_dir, force)?;
    let (commit, date) = commit_and_date();
    write_index(&root, out_dir, &commit, &date, &[])
}

/// Regenerates `out_dir/README.md` from every case folder that holds a
/// `summary.csv`, including cases not run this time, and links the report
/// sets in sub-folders with an index of their own (`--out reports/paper`)
/// and the other Markdown pages at the top of the folder (`variants.md`).
/// `kept` lists `(case, error)` of the cases this run failed whose folders
/// keep an earlier report: each gets a row with the error.
fn write_index(
    root: &OutRoot,
    out_dir: &Path,
    commit: &str,
    date: &str,
    kept: &[(String, String)],
) -> Result<()> {
    let _busy = Busy::start();
    let mut entries: Vec<_> = fs::read_dir(out_dir)
        .with_context(|| format!("reading {}", out_dir.display()))?
        .filter_map(|entry| entry.ok())
        .map(|entry| entry.path())
        .collect();
    entries.sort();
    let (folders, others): (Vec<_>, Vec<_>) = entries
        .into_iter()
        .partition(|path| path.join(SUMMARY).is_file());
    let sets: Vec<String> = others
        .iter()
        .filter(|path| path.join("README.md").is_file())
        .filter_map(|path| path.file_name()?.to_str().map(str::to_string))
        .map(|name| format!("[{name}]({name}/README.md)"))
        .collect();
    // Markdown pages beside the index (a summary of report sets removed from
    // the tree, say): linked, never read.
    let pages: Vec<String> = others
        .iter()
        .filter(|path| path.is_file() && path.extension().is_some_and(|e| e == "md"))
        .filter_map(|path| path.file_name()?.to_str().map(str::to_string))
        .filter(|name| name != "README.md")
        .map(|name| format!("[{name}]({name})"))
        .collect();

    let mut rows = vec![];
    for folder in &folders {
        match read_summary(&folder.join(SUMMARY)) {
            Ok(found) => rows.extend(found),
            Err(e) => eprintln!(
                "warning: skipping {} in the index: {e:#}",
                folder.join(SUMMARY).display()
            ),
        }
    }
    rows.extend(kept.iter().map(|(case, error)| IndexRow {
        case: case.clone(),
        size: String::new(),
        gate: "(this run failed; the folder keeps the earlier report)".to_string(),
        measured: String::new(),
        criterion: error.clone(),
        status: "ERROR".to_string(),
        commit: commit.to_string(),
        date: date.to_string(),
    }));
    // Each case's rows together, the error of this run after its report's.
    rows.sort_by(|a, b| a.case.cmp(&b.case));
    let count = |s: &str| rows.iter().filter(|r| r.status == s).count();
    let mut md = format!(
        "{INDEX_HEADING}{date} at commit `{commit}`. Each case folder holds its \
         `report.md`, the figures as PNG and the data behind every table and figure as CSV.\n\n\
         {} gate(s) passed, {} failed; {} case error(s).\n\n",
        count("PASS"),
        count("FAIL"),
        count("ERROR"),
    );
    if !sets.is_empty() {
        md.push_str(&format!(
            "Other report sets here, each with its own index: {}.\n\n",
            sets.join(", ")
        ));
    }
    if !pages.is_empty() {
        md.push_str(&format!("Other pages here: {}.\n\n", pages.join(", ")));
    }
    md.push_str(
        "| case | size | gate | measured | criterion | status | commit | date |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for (k, row) in rows.iter().enumerate() {
        let cell = |s: &str| s.replace('|', "\\|");
        // Commit and date once per case: all its rows come from one run.
        let first_of_case = k == 0 || rows[k - 1].case != row.case;
        let (commit, date) = if first_of_case {
            (format!("`{}`", cell(&row.commit)), cell(&row.date))
        } else {
            (String::new(), String::new())
        };
        md.push_str(&format!(
            "| [{case}]({case}/report.md) | {} | {} | {} | {} | {} | {commit} | {date} |\n",
            cell(&row.size),
            cell(&row.gate),
            cell(&row.measured),
            cell(&row.criterion),
            row.status,
            case = row.case,
        ));
    }
    if rows.is_empty() {
        md.push_str("\nNo case has been run yet.\n");
    }
    root.write_index(&md)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::{Cell, Criterion, ParamKind, ParamSpec, Section, Size, Table};

    /// A case that passes one gate and fails one, errors, or panics.
    struct Fake {
        name: &'static str,
        outcome: Outcome,
    }

    #[derive(Clone, Copy)]
    enum Outcome {
        Gates,
        Error,
        Panic,
    }

    impl Case for Fake {
        fn name(&self) -> &'static str {
            self.name
        }
        fn title(&self) -> &'static str {
            "fake"
        }
        fn paper_section(&self) -> &'static str {
            "none"
        }
        fn describe_size(&self, size: Size) -> String {
            size.as_str().to_string()
        }
        fn parameters(&self) -> Vec<ParamSpec> {
            match self.outcome {
                Outcome::Gates => vec![ParamSpec {
                    name: "level",
                    help: "a level",
                    kind: ParamKind::Int {
                        default: 1,
                        min: 1,
                        max: 9,
                    },
                    unset: None,
                }],
                Outcome::Error => vec![ParamSpec {
                    name: "level",
                    help: "a level, narrower",
                    kind: ParamKind::Int {
                        default: 1,
                        min: 1,
                        max: 3,
                    },
                    unset: None,
                }],
                Outcome::Panic => Vec::new(),
            }
        }
        fn run(&self, _ctx: &Context) -> Result<CaseReport> {
            match self.outcome {
                Outcome::Gates => Ok(CaseReport {
                    sections: vec![Section {
                        heading: "numbers".into(),
                        tables: vec![Table {
                            name: "numbers".into(),
                            caption: "numbers".into(),
                            columns: vec!["n".into()],
                            rows: vec![vec![Cell::Int(1)]],
                        }],
                        ..Section::default()
                    }],
                    gates: vec![
                        Gate::new("good", 2.0, Criterion::AtLeast(1.0)),
                        Gate::new("bad | piped", 0.5, Criterion::AtLeast(1.0)),
                    ],
                    ..CaseReport::default()
                }),
                Outcome::Error => Err(anyhow!("no reference\nfound")),
                Outcome::Panic => panic!("boom"),
            }
        }
    }

    #[test]
    fn runs_cases_and_keeps_earlier_rows_in_the_index() {
        let out = std::env::temp_dir().join(format!("verify-runner-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&out);
        let ctx = Context {
            size: Size::Quick,
            out_dir: out.clone(),
            reference_dir: None,
            threads: 1,
            overrides: BTreeMap::from([("level".to_string(), "2".to_string())]),
            control: Default::default(),
            ranks: None,
        };
        let gates = Fake {
            name: "gates",
            outcome: Outcome::Gates,
        };
        let error = Fake {
            name: "error",
            outcome: Outcome::Error,
        };
        let panics = Fake {
            name: "panics",
            outcome: Outcome::Panic,
        };

        let summary = run_cases(&[&gates, &error, &panics], &ctx).expect("run");
        assert_eq!(
            summary,
            RunSummary {
                failed_gates: 1,
                errors: vec![
                    "error: no reference found".to_string(),
                    "panics: panicked: boom".to_string()
                ],
                passed_gates: 1,
                interrupted: false,
            }
        );
        assert!(!summary.success());
        let gates_report = fs::read_to_string(out.join("gates/report.md")).expect("report");
        assert!(
            gates_report.contains("- Parameters set on the command line: level = 2 "),
            "{gates_report}"
        );
        assert!(
            gates_report.contains("; set on the command line: level = 2) · **commit:**"),
            "the heading names the overrides beside the size: {gates_report}"
        );
        for file in ["report.md", "numbers.csv", SUMMARY] {
            assert!(out.join("gates").join(file).is_file(), "{file}");
        }
        let error_report = fs::read_to_string(out.join("error/report.md")).expect("report");
        assert!(
            error_report.contains("no reference found"),
            "{error_report}"
        );

        // A second run of one case keeps the other cases' rows, and links a
        // report set in a sub-folder.
        let nested = out.join("paper");
        fs::create_dir_all(&nested).expect("sub-folder");
        fs::write(nested.join("README.md"), "# Verification reports\n").expect("nested index");
        fs::write(out.join("notes.md"), "# Notes\n").expect("a page beside the index");
        fs::write(out.join("notes.txt"), "not a page").expect("a file beside the index");
        let summary = run_cases(&[&gates], &ctx).expect("rerun");
        assert!(summary.errors.is_empty());
        let index = fs::read_to_string(out.join("README.md")).expect("index");
        assert!(
            index.contains("| [gates](gates/report.md) | quick | good | 2 | >= 1 | PASS |"),
            "{index}"
        );
        assert!(index.contains("bad \\| piped"), "{index}");
        assert!(
            index.contains("report sets here, each with its own index: [paper](paper/README.md)."),
            "{index}"
        );
        assert!(
            index.contains("\n\nOther pages here: [notes.md](notes.md).\n\n"),
            "{index}"
        );
        assert!(!index.contains("notes.txt"), "{index}");
        assert!(index.contains("panicked: boom"), "{index}");
        assert!(index.contains("| ERROR |"), "{index}");
        assert!(
            index.contains("1 gate(s) passed, 1 failed; 2 case error(s)"),
            "{index}"
        );
        let _ = fs::remove_dir_all(&out);
    }

    #[test]
    fn summary_table_lists_each_case_and_the_total() {
        let table = summary_table(
            &[("mls-1d", 8.0, 12, 0, false), ("vortex", 75.0, 3, 1, true)],
            83.5,
        );
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(lines[1], "summary:");
        assert_eq!(lines[2], "  case       wall time  passed  failed");
        assert_eq!(lines[3], "  mls-1d        8.00 s      12       0");
        assert_eq!(lines[4], "  vortex    1 min 15 s       3       1  ERROR");
        assert_eq!(lines[5], "  total     1 min 24 s      15       1");
        assert_eq!(lines.len(), 6);
    }

    #[test]
    fn overrides_are_checked_against_every_case_that_declares_them() {
        let gates = Fake {
            name: "gates",
            outcome: Outcome::Gates,
        };
        let narrow = Fake {
            name: "narrow",
            outcome: Outcome::Error,
        };
        let none = Fake {
            name: "none",
            outcome: Outcome::Panic,
        };
        let set = |k: &str, v: &str| BTreeMap::from([(k.to_string(), v.to_string())]);
        let check = |cases: &[&dyn Case], k: &str, v: &str| {
            check_overrides(cases, &set(k, v)).map_err(|e| e.to_string())
        };

        assert!(check(&[&gates, &none], "level", "9").is_ok());
        assert!(check_overrides(&[&none], &BTreeMap::new()).is_ok());
        assert_eq!(
            check(&[&gates, &narrow], "level", "9"),
            Err("invalid value `9` for parameter `level` of narrow: must lie in [1, 3]".into())
        );
        assert_eq!(
            check(&[&gates, &narrow], "level", "x"),
            Err(
                "invalid value `x` for parameter `level` of gates: expected an integer in [1, 9]"
                    .into()
            )
        );
        assert_eq!(
            check(&[&gates, &none], "levle", "2"),
            Err("unknown parameter `levle`; gates accepts level; none accepts none".into())
        );
        // Declared by a case that is not selected: still unknown.
        assert!(check(&[&none], "level", "2").is_err());
    }
}
