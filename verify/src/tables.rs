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

/// Most rows a series of a line plot gets in its figure's CSV file.
pub const MAX_CSV_ROWS_PER_SERIES: usize = 5_000;

/// The stride at which a series of `n` points is written to its figure's
/// CSV file: 1 (every point) when `n <= MAX_CSV_ROWS_PER_SERIES`, else
/// `k = ceil((n - 1) / (MAX_CSV_ROWS_PER_SERIES - 1))`.
///
/// The rule: a series of more than [`MAX_CSV_ROWS_PER_SERIES`] points keeps
/// the points of index `0, k, 2k, ...` and its last point `n - 1`, which
/// makes at most `MAX_CSV_ROWS_PER_SERIES` rows, the first and the last
/// point always among them. Only the CSV is thinned: the PNG draws every
/// point, the report's data line names the stride ([`decimation_note`]),
/// and the runs that make long series (per-step force and residual
/// histories) keep the full series in their checkpoints. Tables and field
/// plots are written whole.
pub fn csv_stride(n: usize) -> usize {
    if n <= MAX_CSV_ROWS_PER_SERIES {
        1
    } else {
        (n - 1).div_ceil(MAX_CSV_ROWS_PER_SERIES - 1)
    }
}

/// The points of `points` that its figure's CSV file holds: see
/// [`csv_stride`].
pub fn csv_points<T: Copy>(points: &[T]) -> Vec<T> {
    let stride = csv_stride(points.len());
    let mut kept: Vec<T> = points.iter().copied().step_by(stride).collect();
    let last = points.len().saturating_sub(1);
    // The last point, unless the stride landed on it.
    if last / stride * stride != last {
        kept.extend(points.last().copied());
    }
    kept
}

/// For a line plot with a series thinned in its CSV file ([`csv_stride`]),
/// the words that say so beside the file's link in the report, e.g. `CSV
/// thinned to at most 5000 rows a series, first and last point kept:
/// faithful Rusanov every 11th of 53747 points; the figure draws every
/// point`; `None` when the CSV holds every point.
pub fn decimation_note(figure: &Figure) -> Option<String> {
    let Plot::Lines(plot) = &figure.plot else {
        return None;
    };
    let parts: Vec<String> = plot
        .series
        .iter()
        .filter_map(|s| {
            let n = s.points.len();
            let stride = csv_stride(n);
            (stride > 1).then(|| format!("{} every {} of {n} points", s.label, ordinal(stride)))
        })
        .collect();
    (!parts.is_empty()).then(|| {
        format!(
            "CSV thinned to at most {MAX_CSV_ROWS_PER_SERIES} rows a series, first and last \
             point kept: {}; the figure draws every point",
            parts.join(", ")
        )
    })
}

/// `2nd`, `3rd`, `11th`, `21st`, ...
fn ordinal(k: usize) -> String {
    let suffix = match (k % 10, k % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{k}{suffix}")
}

/// Writes the data behind `figure` as CSV in long format: columns
/// `series, x, y` for a line plot (one row per point, in series order; a
/// series of more than [`MAX_CSV_ROWS_PER_SERIES`] points thinned by
/// [`csv_points`]) and `x, y, value` for a field plot. Non-finite values are
/// written as they are.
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
        for (x, y) in csv_points(&s.points) {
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

    /// `(i, y)` points with `x` the index, so a kept point names its index.
    fn indexed(n: usize) -> Vec<(f64, f64)> {
        (0..n).map(|i| (i as f64, (i as f64).sin())).collect()
    }

    #[test]
    fn long_series_are_thinned_at_a_uniform_stride_keeping_first_and_last() {
        for (n, stride) in [(12_345, 3), (54_990, 11), (54_991, 12), (5_001, 2)] {
            assert_eq!(csv_stride(n), stride, "n = {n}");
            let points = indexed(n);
            let kept = csv_points(&points);
            assert!(
                kept.len() <= MAX_CSV_ROWS_PER_SERIES,
                "n = {n}: {}",
                kept.len()
            );
            assert_eq!(kept.first(), points.first(), "n = {n}");
            assert_eq!(kept.last(), points.last(), "n = {n}");
            let index: Vec<usize> = kept.iter().map(|p| p.0 as usize).collect();
            let body = &index[..index.len() - 1];
            assert!(
                body.iter().enumerate().all(|(j, &i)| i == j * stride),
                "n = {n}: not every {stride}-th point"
            );
            // The last point is the next multiple of the stride or the end.
            let gap = index[index.len() - 1] - body[body.len() - 1];
            assert!(gap >= 1 && gap <= stride, "n = {n}: gap {gap}");
        }
        // 4999 strides of 11 reach exactly the limit.
        assert_eq!(csv_points(&indexed(54_990)).len(), MAX_CSV_ROWS_PER_SERIES);
        assert_eq!(csv_points(&indexed(12_345)).len(), 4_116);
    }

    #[test]
    fn short_series_are_written_whole() {
        for n in [0, 1, 2, 4_999, MAX_CSV_ROWS_PER_SERIES] {
            assert_eq!(csv_stride(n), 1);
            let points = indexed(n);
            assert_eq!(csv_points(&points), points, "n = {n}");
        }
    }

    fn lines(series: Vec<(&str, usize)>) -> Figure {
        Figure {
            name: "long".into(),
            caption: String::new(),
            plot: Plot::Lines(LinePlot {
                title: String::new(),
                x_label: String::new(),
                y_label: String::new(),
                log_x: false,
                log_y: false,
                series: series
                    .into_iter()
                    .map(|(label, n)| Series {
                        label: label.into(),
                        points: indexed(n),
                        style: Style::Line,
                    })
                    .collect(),
                slope_triangles: vec![],
            }),
        }
    }

    #[test]
    fn figure_csv_of_a_long_series_is_thinned_and_says_so() {
        let figure = lines(vec![("long", 12_345), ("short", 10)]);
        let path = temp_dir().join("long.csv");
        write_figure_csv(&figure, &path).expect("write");
        let text = read_and_remove(&path);
        let rows: Vec<&str> = text.lines().skip(1).collect();
        let long: Vec<&str> = rows
            .iter()
            .copied()
            .filter(|r| r.starts_with("long,"))
            .collect();
        assert_eq!(long.len(), 4_116);
        assert!(long[0].starts_with("long,0.0,"), "{}", long[0]);
        assert!(long[1].starts_with("long,3.0,"), "{}", long[1]);
        assert!(long[long.len() - 1].starts_with("long,12344.0,"));
        assert_eq!(rows.len() - long.len(), 10, "the short series is whole");
        assert_eq!(
            decimation_note(&figure).as_deref(),
            Some(
                "CSV thinned to at most 5000 rows a series, first and last point kept: long \
                 every 3rd of 12345 points; the figure draws every point"
            )
        );
        assert_eq!(decimation_note(&lines(vec![("a", 5_000)])), None);
        assert_eq!(ordinal(1), "1st");
        assert_eq!(ordinal(11), "11th");
        assert_eq!(ordinal(22), "22nd");
        assert_eq!(ordinal(112), "112th");
    }
}
