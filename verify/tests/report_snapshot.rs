//! Snapshot of the table layout of a real report: mls-1d at quick size, its
//! `neighbour-counts` table and the head of its `orders` table as they appear
//! in `report.md`. The heading line with commit, date and wall time is not
//! part of the snapshot, so it only changes when the layout or the numbers do.

use std::collections::BTreeMap;

use verify::harness::{Context, Size};
use verify::runner::run_cases;

/// The lines of table `name` in a rendered report, from its caption to its
/// last row: the table is the run of `|` lines above its `Data: [<name>.csv]`
/// link, and the caption sits one blank line above the table.
fn table_lines<'a>(md: &'a str, name: &str) -> Vec<&'a str> {
    let lines: Vec<&str> = md.lines().collect();
    let link = format!("Data: [{name}.csv]({name}.csv)");
    let end = lines
        .iter()
        .position(|line| *line == link)
        .unwrap_or_else(|| panic!("no table `{name}` in\n{md}"));
    let table_end = end - 1;
    let table_start = lines[..table_end]
        .iter()
        .rposition(|line| !line.starts_with('|'))
        .map_or(0, |k| k + 1);
    lines[table_start.saturating_sub(2)..table_end].to_vec()
}

#[test]
fn mls_1d_quick_report_tables() {
    let out_dir = std::env::temp_dir().join(format!("verify-snapshot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out_dir);
    let ctx = Context {
        size: Size::Quick,
        out_dir: out_dir.clone(),
        reference_dir: None,
        threads: 1,
        overrides: BTreeMap::new(),
        control: Default::default(),
        ranks: None,
    };
    let case = verify::cases::find("mls-1d").expect("mls-1d is registered");
    run_cases(&[case.as_ref()], &ctx).expect("writing the report");
    let md = std::fs::read_to_string(ctx.case_dir("mls-1d").join("report.md"))
        .expect("report.md written");
    let _ = std::fs::remove_dir_all(&out_dir);

    let counts = table_lines(&md, "neighbour-counts");
    let orders = table_lines(&md, "orders");
    // Caption, blank line, header, separator and the first three rows.
    let orders_head = &orders[..orders.len().min(7)];
    let snapshot = format!("{}\n\n{}\n", counts.join("\n"), orders_head.join("\n"));
    insta::assert_snapshot!(snapshot);
}
