//! The cylinders' references: the paper's Tables 1 and 2 as the CSV files of
//! `reference-data/` state them, and the digitised C_p(theta) curves of the
//! reference directory (`--reference-dir`).

use crate::harness::{Cell, Context};
use anyhow::{anyhow, Context as _};
use std::f64::consts::PI;
use std::path::Path;

/// Table 1 (Re = 40): C_D, C_p(0), C_p(pi) of the paper and of others.
pub const TABLE1: &str = "ramirez2022-cylinder-re40.csv";
/// Table 2 (Re = 100 and 185): mean C_D, C_L amplitude or rms, St.
pub const TABLE2: &str = "ramirez2022-cylinder-shedding.csv";

/// Rows of a reference CSV of `reference-data/` (comment lines skipped).
pub fn reference_rows(file: &str) -> anyhow::Result<Vec<Vec<String>>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../reference-data")
        .join(file);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("reading the reference table {}", path.display()))?;
    Ok(text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .map(|l| l.split(',').map(|c| c.trim().to_string()).collect())
        .collect())
}

/// The paper's own ("Present Method") row of a table; `table` names it in
/// the errors.
fn present_row<'a>(rows: &'a [Vec<String>], table: &str) -> anyhow::Result<&'a [String]> {
    rows.iter()
        .find(|r| r.first().is_some_and(|m| m.starts_with("Present Method")))
        .map(|r| &r[..])
        .ok_or_else(|| {
            anyhow!("reference table of {table} lacks the paper's \"Present Method\" row")
        })
}

/// The number in column `k` of `row`; `table` and `name` name it in the
/// errors.
fn number(row: &[String], k: usize, table: &str, name: &str) -> anyhow::Result<f64> {
    row.get(k)
        .and_then(|v| v.parse::<f64>().ok())
        .ok_or_else(|| anyhow!("reference table of {table}: the paper's {name} is not a number"))
}

/// The paper's own row of Table 1 (Re = 40).
pub struct PaperRow {
    pub cd: f64,
    pub cp_base: f64,
    pub cp_front: f64,
}

/// The "Present Method" row of Table 1 as read by [`reference_rows`].
pub fn paper_row(table1: &[Vec<String>]) -> anyhow::Result<PaperRow> {
    let table = "Re = 40";
    let row = present_row(table1, table)?;
    Ok(PaperRow {
        cd: number(row, 1, table, "C_D")?,
        cp_base: number(row, 2, table, "C_p(0)")?,
        cp_front: number(row, 3, table, "C_p(pi)")?,
    })
}

/// The first column of Table 2 that holds Reynolds number `re`: its mean
/// C_D; the C_L amplitude (Re = 100) or rms (Re = 185) and St follow.
pub fn table2_column(re: f64) -> usize {
    if re == 100.0 {
        1
    } else {
        4
    }
}

/// The paper's mean C_D and Strouhal number at `re` (Table 2), as read by
/// [`reference_rows`].
pub fn paper_shedding(table2: &[Vec<String>], re: f64) -> anyhow::Result<(f64, f64)> {
    let table = format!("Re = {re}");
    let row = present_row(table2, &table)?;
    let col = table2_column(re);
    Ok((
        number(row, col, &table, "mean C_D")?,
        number(row, col + 2, &table, "St")?,
    ))
}

/// A reference CSV cell in a report table: numbers to four decimals, an
/// empty cell as `-`.
pub fn cell(v: &str) -> Cell {
    match v.parse::<f64>() {
        Ok(x) => Cell::Fixed(x, 4),
        Err(_) => Cell::Text(if v.is_empty() { "-".into() } else { v.into() }),
    }
}

/// The digitised C_p(theta) curves of the reference directory, theta in
/// radians from the rear stagnation point: (label, points). Missing files
/// are skipped (reported by the caller).
pub fn digitised_cp(ctx: &Context, re: f64) -> Vec<(String, Vec<(f64, f64)>)> {
    let Some(dir) = &ctx.reference_dir else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let read = |p: &Path| std::fs::read_to_string(p).ok();
    // Li et al. 2016 (PetIBM): degrees from the front stagnation point.
    let li = dir.join(format!(
        "cylinder_petibm/li_et_al_2016_cylinder2dRe{}_cp.csv",
        re as i64
    ));
    if let Some(text) = read(&li) {
        let pts = parse_pairs(&text)
            .into_iter()
            .map(|(deg, cp)| (PI - deg.to_radians(), cp))
            .collect();
        out.push(("Li et al. 2016 (digitised)".to_string(), pts));
    }
    if re == 40.0 {
        // Kou et al. 2022 (mesoflow): radians from the front stagnation point
        // (C_p = 1.13 at the first point, the last near pi).
        if let Some(text) = read(&dir.join("cylinder_mesoflow/cpcyl40.dat")) {
            let pts = parse_pairs(&text)
                .into_iter()
                .map(|(s, cp)| (PI - s, cp))
                .collect();
            out.push(("Kou et al. 2022 (digitised)".to_string(), pts));
        }
    }
    out
}

/// The first two numbers of every line (comma or blank separated) that
/// starts with them; `#` lines skipped.
fn parse_pairs(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter_map(|l| {
            let mut it = l
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .map(|s| s.parse::<f64>());
            match (it.next(), it.next()) {
                (Some(Ok(a)), Some(Ok(b))) => Some((a, b)),
                _ => None,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_rows_of_tables_1_and_2_read_as_the_paper_prints_them() {
        let t1 = paper_row(&reference_rows(TABLE1).unwrap()).unwrap();
        assert_eq!((t1.cd, t1.cp_base, t1.cp_front), (1.570, -0.505, 1.195));
        let t2 = reference_rows(TABLE2).unwrap();
        assert_eq!(paper_shedding(&t2, 100.0).unwrap(), (1.3587, 0.1653));
        assert_eq!(paper_shedding(&t2, 185.0).unwrap(), (1.3398, 0.1937));
    }
}
