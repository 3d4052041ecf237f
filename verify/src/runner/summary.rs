//! The gates on disk: each case's `summary.csv` ([`write_summary`]) and the
//! index `README.md` of the output folder built from all of them
//! ([`write_index`], [`rewrite_index`]).

use std::fs;
use std::path::Path;

use anyhow::{bail, Context as _, Result};
use polars::prelude::*;

use super::{one_line_error, SUMMARY};
use crate::harness::{Busy, Gate};
use crate::outdir::{OutRoot, INDEX_HEADING};
use crate::report::{commit_and_date, fmt_measured, status, RunMeta};
use crate::tables::write_csv;

/// Writes the case's `summary.csv`: one row per gate, plus an `ERROR` row
/// carrying the message when the case failed.
pub(super) fn write_summary(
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
pub(super) fn write_index(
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
