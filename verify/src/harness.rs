//! The case abstraction and the data a case hands back to the harness.
//!
//! The harness knows no case by name: a case declares what it runs at each
//! [`Size`], and returns a [`CaseReport`] made of sections (text, tables,
//! figures) and [`Gate`]s. The runner renders the report, writes the data behind
//! every table and figure as CSV, and turns failed gates into a non-zero exit.

use std::path::PathBuf;

/// How much work a case does: `quick` for tests and CI, `small` for `verify all`,
/// `paper` for the paper's resolutions where this machine can hold them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Size {
    Quick,
    Small,
    Paper,
}

impl Size {
    pub fn as_str(self) -> &'static str {
        match self {
            Size::Quick => "quick",
            Size::Small => "small",
            Size::Paper => "paper",
        }
    }
}

/// What a case is given when it runs.
#[derive(Clone, Debug)]
pub struct Context {
    pub size: Size,
    /// Root of the report tree; a case writes into `out_dir/<case name>/`.
    pub out_dir: PathBuf,
    /// Directory of public reference curves, if one was found or given.
    pub reference_dir: Option<PathBuf>,
    /// Number of worker threads of the rayon pool the case runs in.
    pub threads: usize,
}

impl Context {
    /// The folder this case's report, figures and CSV files go into.
    pub fn case_dir(&self, case: &str) -> PathBuf {
        self.out_dir.join(case)
    }
}

/// One verification case of the paper (or beyond it).
pub trait Case: Send + Sync {
    /// Short name used on the command line and as the report folder, e.g. `mls-1d`.
    fn name(&self) -> &'static str;
    /// One-line title for listings and the report heading.
    fn title(&self) -> &'static str;
    /// Where in the paper the case comes from, e.g. "Section 4.1, Figs. 5-8".
    fn paper_section(&self) -> &'static str;
    /// What the case runs at a given size, in one line (shown by `verify list`).
    fn describe_size(&self, size: Size) -> String;
    /// Run the case and return its report. Errors abort this case only.
    fn run(&self, ctx: &Context) -> anyhow::Result<CaseReport>;
}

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

/// What a measured value must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Criterion {
    AtLeast(f64),
    AtMost(f64),
    /// `|measured - expected| <= tolerance`.
    Within {
        expected: f64,
        tolerance: f64,
    },
    /// `|measured - expected| <= relative * |expected|`.
    WithinRelative {
        expected: f64,
        relative: f64,
    },
}

impl Criterion {
    pub fn is_met(&self, measured: f64) -> bool {
        if !measured.is_finite() {
            return false;
        }
        match *self {
            Criterion::AtLeast(bound) => measured >= bound,
            Criterion::AtMost(bound) => measured <= bound,
            Criterion::Within {
                expected,
                tolerance,
            } => (measured - expected).abs() <= tolerance,
            Criterion::WithinRelative { expected, relative } => {
                (measured - expected).abs() <= relative * expected.abs()
            }
        }
    }

    /// Human-readable form, e.g. `>= 1.70` or `1.570 +- 3%`.
    pub fn describe(&self) -> String {
        match *self {
            Criterion::AtLeast(b) => format!(">= {}", fmt_num(b)),
            Criterion::AtMost(b) => format!("<= {}", fmt_num(b)),
            Criterion::Within {
                expected,
                tolerance,
            } => format!("{} +- {}", fmt_num(expected), fmt_num(tolerance)),
            Criterion::WithinRelative { expected, relative } => {
                format!("{} +- {}%", fmt_num(expected), fmt_num(100.0 * relative))
            }
        }
    }
}

/// Formats a gate bound compactly: fixed notation for moderate magnitudes,
/// scientific otherwise.
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

/// A pass/fail check on one measured number.
#[derive(Clone, Debug)]
pub struct Gate {
    pub name: String,
    pub measured: f64,
    pub criterion: Criterion,
}

impl Gate {
    pub fn new(name: impl Into<String>, measured: f64, criterion: Criterion) -> Self {
        Self {
            name: name.into(),
            measured,
            criterion,
        }
    }

    pub fn passed(&self) -> bool {
        self.criterion.is_met(self.measured)
    }
}
