//! What a case hands back to be rendered: sections of text, tables and
//! figures, with the gates of its run.

use super::Gate;

/// Everything a case reports; rendered to `report.md` by the runner.
#[derive(Clone, Debug, Default)]
pub struct CaseReport {
    /// Set-up of the runs, one bullet each.
    pub setup: Vec<String>,
    /// Choices taken from DESIGN.md where the paper is silent, one bullet each.
    pub choices: Vec<String>,
    pub sections: Vec<Section>,
    pub gates: Vec<Gate>,
}

/// A titled part of a report: paragraphs, then tables, then figures.
#[derive(Clone, Debug, Default)]
pub struct Section {
    pub heading: String,
    pub paragraphs: Vec<String>,
    pub tables: Vec<Table>,
    pub figures: Vec<Figure>,
}

/// A table cell; numbers are formatted by the report writer.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Text(String),
    Int(i64),
    /// A floating-point value shown in scientific notation (errors, residuals).
    Sci(f64),
    /// A floating-point value shown with fixed decimals (orders, ratios).
    Fixed(f64, usize),
}

/// A table of results; also written as `<name>.csv`.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// File stem of the CSV file (unique within the case).
    pub name: String,
    pub caption: String,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    DashedLine,
    Markers,
    LineMarkers,
}

/// One curve of a line plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

/// A reference slope triangle drawn on a log-log plot.
#[derive(Clone, Debug)]
pub struct SlopeTriangle {
    pub order: f64,
    pub label: String,
}

/// An x-y plot of several series (log-log error plots, histories, sweeps).
#[derive(Clone, Debug)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub slope_triangles: Vec<SlopeTriangle>,
}

/// A scalar field sampled at scattered points (particle maps), drawn as
/// coloured dots on an equal-aspect x-y frame.
#[derive(Clone, Debug)]
pub struct FieldPlot {
    pub title: String,
    pub value_label: String,
    /// (x, y, value) per particle.
    pub points: Vec<(f64, f64, f64)>,
    /// Plot window: (x_min, x_max, y_min, y_max).
    pub bounds: (f64, f64, f64, f64),
}

#[derive(Clone, Debug)]
pub enum Plot {
    Lines(LinePlot),
    Field(FieldPlot),
}

/// A PNG figure plus the CSV of the data behind it.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem for `<name>.png` and `<name>.csv` (unique within the case).
    pub name: String,
    pub caption: String,
    pub plot: Plot,
}
