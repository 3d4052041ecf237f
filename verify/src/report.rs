//! Markdown rendering of a case report.

use std::fmt::{self, Write as _};
use std::time::SystemTime;

use crate::harness::{fmt_num, Case, CaseReport, Gate, Size, Table};
use crate::tables::{cell_text, decimation_note};

/// The commit the binary was built from (`git rev-parse --short HEAD` at
/// build time, `-dirty` when the tree had changes, `unknown` without git;
/// see `verify/build.rs`).
pub const COMMIT: &str = env!("VERIFY_COMMIT");

/// Facts about the run that produced a report, shown under its heading.
#[derive(Clone, Debug)]
pub struct RunMeta {
    /// Size the case ran at.
    pub size: Size,
    /// The commit the binary was built from ([`COMMIT`]).
    pub commit: String,
    /// UTC date and time of the run, `YYYY-MM-DD HH:MM UTC`.
    pub date: String,
    /// Wall-clock time of the case, in seconds, over every process that ran
    /// it (a case resumed from checkpoints counts the earlier ones too).
    pub wall_seconds: f64,
    /// The part of `wall_seconds` that earlier processes ran, from the
    /// checkpoints this one resumed (0 for a case run in one go).
    pub earlier_wall_seconds: f64,
    /// Worker threads of the pool the case ran in.
    pub threads: usize,
    /// Parameters set on the command line, as `name = value`: the heading
    /// names them beside the size's description, which gives only defaults.
    pub overrides: Vec<String>,
}

/// Renders a case report as GitHub Markdown: heading and run facts, set-up,
/// choices, the sections (tables with links to their CSV files, figures with
/// links to their PNG and CSV files, the link saying when the CSV keeps only
/// every k-th point of a long series: [`decimation_note`]) and the table of
/// gates.
pub fn render_markdown(case: &dyn Case, report: &CaseReport, meta: &RunMeta) -> String {
    let mut md = String::new();
    // Formatting into a String cannot fail.
    let _ = write_markdown(&mut md, case, report, meta);
    md
}

fn write_markdown(
    md: &mut String,
    case: &dyn Case,
    report: &CaseReport,
    meta: &RunMeta,
) -> fmt::Result {
    writeln!(md, "# {}: {}\n", case.name(), case.title())?;
    writeln!(
        md,
        "**Paper:** {} · **size:** {} ({}{}) · **commit:** `{}` · **date:** {} · \
         **wall time:** {}{} · **threads:** {}\n",
        case.paper_section(),
        meta.size.as_str(),
        case.describe_size(meta.size),
        if meta.overrides.is_empty() {
            String::new()
        } else {
            format!("; set on the command line: {}", meta.overrides.join(", "))
        },
        meta.commit,
        meta.date,
        fmt_duration(meta.wall_seconds),
        if meta.earlier_wall_seconds > 0.0 {
            format!(
                " ({} of it in earlier processes, resumed from their checkpoints)",
                fmt_duration(meta.earlier_wall_seconds)
            )
        } else {
            String::new()
        },
        meta.threads
    )?;

    writeln!(md, "## Set-up\n")?;
    write_bullets(md, &report.setup)?;
    writeln!(md, "## Choices (DESIGN.md)\n")?;
    write_bullets(md, &report.choices)?;

    for section in &report.sections {
        writeln!(md, "## {}\n", one_line(&section.heading))?;
        for paragraph in &section.paragraphs {
            writeln!(md, "{}\n", paragraph.trim())?;
        }
        for table in &section.tables {
            write_table(md, table)?;
        }
        for figure in &section.figures {
            let caption = one_line(&figure.caption);
            let name = &figure.name;
            writeln!(md, "![{caption}]({name}.png)\n")?;
            let note = decimation_note(figure)
                .map(|note| format!("; {note}"))
                .unwrap_or_default();
            writeln!(md, "*{caption}* (data: [{name}.csv]({name}.csv){note})\n")?;
        }
    }

    writeln!(md, "## Gates\n")?;
    if report.gates.is_empty() {
        return writeln!(md, "This case has no gates.");
    }
    writeln!(
        md,
        "| gate | measured | criterion | status |\n|---|---|---|---|"
    )?;
    for gate in &report.gates {
        writeln!(
            md,
            "| {} | {} | {} | {} |",
            escape_cell(&gate.name),
            fmt_measured(gate.measured),
            escape_cell(&gate.criterion.describe()),
            status(gate)
        )?;
    }
    let passed = report.gates.iter().filter(|g| g.passed()).count();
    writeln!(md, "\n{passed} of {} gates passed.", report.gates.len())
}

/// `PASS` or `FAIL`.
pub fn status(gate: &Gate) -> &'static str {
    if gate.passed() {
        "PASS"
    } else {
        "FAIL"
    }
}

/// A measured value as the reports show it: compact fixed or scientific
/// notation, `n/a` when not finite.
pub fn fmt_measured(v: f64) -> String {
    if v.is_finite() {
        fmt_num(v)
    } else {
        "n/a".to_string()
    }
}

/// Seconds as `0.42 s`, `12.3 s` or `4 min 05 s`.
pub fn fmt_duration(seconds: f64) -> String {
    if !seconds.is_finite() || seconds < 0.0 {
        "n/a".to_string()
    } else if seconds < 10.0 {
        format!("{seconds:.2} s")
    } else if seconds < 60.0 {
        format!("{seconds:.1} s")
    } else {
        let whole = seconds.round() as u64;
        format!("{} min {:02} s", whole / 60, whole % 60)
    }
}

/// The commit the binary was built from ([`COMMIT`]) and the current UTC
/// date-time as `YYYY-MM-DD HH:MM UTC`.
pub fn commit_and_date() -> (String, String) {
    let commit = COMMIT.to_string();
    // RFC 3339 reads `2024-05-01T12:34:56Z`.
    let stamp = humantime::format_rfc3339_seconds(SystemTime::now()).to_string();
    let date = match (stamp.get(..10), stamp.get(11..16)) {
        (Some(day), Some(time)) => format!("{day} {time} UTC"),
        _ => stamp,
    };
    (commit, date)
}

fn write_bullets(md: &mut String, items: &[String]) -> fmt::Result {
    if items.is_empty() {
        writeln!(md, "- none")?;
    }
    for item in items {
        writeln!(md, "- {}", item.trim())?;
    }
    writeln!(md)
}

fn write_table(md: &mut String, table: &Table) -> fmt::Result {
    if !table.caption.is_empty() {
        writeln!(md, "**{}**\n", one_line(&table.caption))?;
    }
    let width = table.columns.len().max(1);
    let header: Vec<String> = table.columns.iter().map(|c| escape_cell(c)).collect();
    writeln!(md, "| {} |", header.join(" | "))?;
    writeln!(md, "|{}", "---|".repeat(width))?;
    for row in &table.rows {
        let mut cells: Vec<String> = row.iter().map(|c| escape_cell(&cell_text(c))).collect();
        cells.resize(width.max(cells.len()), String::new());
        writeln!(md, "| {} |", cells.join(" | "))?;
    }
    writeln!(md, "\nData: [{0}.csv]({0}.csv)\n", table.name)
}

/// Text safe inside a Markdown table cell: pipes escaped, line breaks removed.
fn escape_cell(s: &str) -> String {
    one_line(s).replace('|', "\\|")
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations() {
        assert_eq!(fmt_duration(0.421), "0.42 s");
        assert_eq!(fmt_duration(12.34), "12.3 s");
        assert_eq!(fmt_duration(245.0), "4 min 05 s");
        assert_eq!(fmt_duration(f64::NAN), "n/a");
    }

    #[test]
    fn commit_and_date_have_the_documented_shape() {
        let (commit, date) = commit_and_date();
        assert!(!commit.is_empty());
        assert_eq!(date.len(), "2024-05-01 12:34 UTC".len(), "{date}");
        assert!(date.ends_with(" UTC"));
        assert_eq!(&date[4..5], "-");
        assert_eq!(&date[13..14], ":");
    }
}
