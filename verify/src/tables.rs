//! CSV files behind every table and figure of a report, written with polars.

use std::fs::File;
use std::path::Path;

use anyhow::{bail, Context as _, Result};
use polars::prelude::*;

use crate::harness::{Cell, FieldPlot, Figure, LinePlot, Plot, Table};

/// Writes `table` as CSV, one column per table column.
///
/// A column whose cells are all `Int` becomes an integer column, one whose
/// cells are all numeric (`Int`, `Sci`, `Fixed`) a float column with full
/// precision, anything else a string column with the numbers written as in
/// the report. A row with more or fewer cells than columns is an error.
pub fn write_table_csv(table: &Table, path: &Path) -> Result<()> {
    for (r, row) in table.rows.iter().enumerate() {
        if row.len() != table.columns.len() {
            bail!(
                "table `{}`: row {} has {} cells but the table has {} columns",
                table.name,
                r + 1,
                row.len(),
                table.columns.len()
            );
        }
    }
    let columns = table
        .columns
        .iter()
        .enumerate()
        .map(|(j, name)| table_column(name, table.rows.iter().map(|row| &row[j])))
        .collect();
    write_csv(DataFrame::new(table.rows.len(), columns)?, path)
}

/// Writes the data behind `figure` as CSV in long format: columns
/// `series, x, y` for a line plot (one row per point, in series order) and
/// `x, y, value` for a field plot. Non-finite values are written as they are.
pub fn write_figure_csv(figure: &Figure, path: &Path) -> Result<()> {
    let frame = match &figure.plot {
        Plot::Lines(plot) => lines_frame(plot)?,
        Plot::Field(plot) => field_frame(plot)?,
    };
    write_csv(frame, path)
}

fn table_column<'a>(name: &str, cells: impl Iterator<Item = &'a Cell> + Clone) -> Column {
    let name = PlSmallStr::from(name);
    let ints: Option<Vec<i64>> = cells
        .clone()
        .map(|c| match c {
            Cell::Int(v) => Some(*v),
            _ => None,
        })
        .collect();
    if let Some(ints) = ints {
        return Column::new(name, ints);
    }
    let floats: Option<Vec<f64>> = cells.clone().map(cell_number).collect();
    match floats {
        Some(floats) => Column::new(name, floats),
        None => Column::new(name, cells.map(cell_text).collect::<Vec<String>>()),
    }
}

/// The numeric value of a cell, `None` for text.
pub(crate) fn cell_number(cell: &Cell) -> Option<f64> {
    match *cell {
        Cell::Text(_) => None,
        Cell::Int(v) => Some(v as f64),
        Cell::Sci(v) | Cell::Fixed(v, _) => Some(v),
    }
}

/// A cell as it reads in the report: `Sci` as `1.234e-5`, `Fixed(v, d)` with
/// `d` decimals, NaN (and other non-finite values) as `n/a`.
pub(crate) fn cell_text(cell: &Cell) -> String {
    match cell {
        Cell::Text(s) => s.clone(),
        Cell::Int(v) => v.to_string(),
        Cell::Sci(v) if !v.is_finite() => "n/a".to_string(),
        Cell::Fixed(v, _) if !v.is_finite() => "n/a".to_string(),
        Cell::Sci(v) => format!("{v:.3e}"),
        Cell::Fixed(v, d) => format!("{v:.d$}"),
    }
}

fn lines_frame(plot: &LinePlot) -> Result<DataFrame> {
    let mut series = vec![];
    let mut xs = vec![];
    let mut ys = vec![];
    for s in &plot.series {
        for &(x, y) in &s.points {
            series.push(s.label.as_str());
            xs.push(x);
            ys.push(y);
        }
    }
    let height = xs.len();
    Ok(DataFrame::new(
        height,
        vec![
            Column::new("series".into(), series),
            Column::new("x".into(), xs),
            Column::new("y".into(), ys),
        ],
    )?)
}

fn field_frame(plot: &FieldPlot) -> Result<DataFrame> {
    let column = |name: &str, k: usize| {
        let values: Vec<f64> = plot.points.iter().map(|p| [p.0, p.1, p.2][k]).collect();
        Column::new(name.into(), values)
    };
    Ok(DataFrame::new(
        plot.points.len(),
        vec![column("x", 0), column("y", 1), column("value", 2)],
    )?)
}

/// Writes `frame` to `path` with a header row.
pub(crate) fn write_csv(mut frame: DataFrame, path: &Path) -> Result<()> {
    let mut file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let written = CsvWriter::new(&mut file)
        .include_header(true)
        .finish(&mut frame);
    anyhow::Context::with_context(written, || format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::{Series, Style};

    fn read_and_remove(path: &Path) -> String {
        let text = std::fs::read_to_string(path).expect("read");
        let _ = std::fs::remove_file(path);
        text
    }

    fn temp_dir() -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("verify-tables-tests-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    #[test]
    fn table_columns_keep_their_kind() {
        let table = Table {
            name: "t".into(),
            caption: "c".into(),
            columns: vec!["N".into(), "error".into(), "order".into(), "note".into()],
            rows: vec![
                vec![
                    Cell::Int(16),
                    Cell::Sci(1.5e-3),
                    Cell::Fixed(f64::NAN, 2),
                    Cell::Text("a, b".into()),
                ],
                vec![
                    Cell::Int(32),
                    Cell::Sci(3.75e-4),
                    Cell::Fixed(2.0, 2),
                    Cell::Int(7),
                ],
            ],
        };
        let path = temp_dir().join("table.csv");
        write_table_csv(&table, &path).expect("write");
        let text = read_and_remove(&path);
        assert_eq!(
            text,
            "N,error,order,note\n16,0.0015,NaN,\"a, b\"\n32,0.000375,2.0,7\n"
        );
    }

    #[test]
    fn ragged_table_is_an_error() {
        let table = Table {
            name: "bad".into(),
            caption: String::new(),
            columns: vec!["a".into(), "b".into()],
            rows: vec![vec![Cell::Int(1)]],
        };
        let err = write_table_csv(&table, &temp_dir().join("bad.csv")).unwrap_err();
        assert!(err.to_string().contains("row 1 has 1 cells"), "{err}");
    }

    #[test]
    fn figure_csv_is_long_format() {
        let figure = Figure {
            name: "f".into(),
            caption: String::new(),
            plot: Plot::Lines(LinePlot {
                title: String::new(),
                x_label: String::new(),
                y_label: String::new(),
                log_x: false,
                log_y: false,
                series: vec![
                    Series {
                        label: "a".into(),
                        points: vec![(1.0, 2.0), (2.0, 4.0)],
                        style: Style::Line,
                    },
                    Series {
                        label: "b".into(),
                        points: vec![(1.0, f64::NAN)],
                        style: Style::Markers,
                    },
                ],
                slope_triangles: vec![],
            }),
        };
        let path = temp_dir().join("lines.csv");
        write_figure_csv(&figure, &path).expect("write");
        let text = read_and_remove(&path);
        assert_eq!(text, "series,x,y\na,1.0,2.0\na,2.0,4.0\nb,1.0,NaN\n");

        let field = Figure {
            name: "g".into(),
            caption: String::new(),
            plot: Plot::Field(FieldPlot {
                title: String::new(),
                value_label: String::new(),
                points: vec![(0.5, 0.25, -1.0)],
                bounds: (0.0, 1.0, 0.0, 1.0),
            }),
        };
        let path = temp_dir().join("field.csv");
        write_figure_csv(&field, &path).expect("write");
        let text = read_and_remove(&path);
        assert_eq!(text, "x,y,value\n0.5,0.25,-1.0\n");
    }
}
