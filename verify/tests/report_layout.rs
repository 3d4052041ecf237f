//! Snapshot of the Markdown layout of a small synthetic report.

use verify::harness::{
    Case, CaseReport, Cell, Context, Criterion, Figure, Gate, LinePlot, Plot, Section, Series,
    Size, SlopeTriangle, Style, Table,
};
use verify::report::{render_markdown, RunMeta};

struct Synthetic;

impl Case for Synthetic {
    fn name(&self) -> &'static str {
        "synthetic"
    }
    fn title(&self) -> &'static str {
        "A made-up convergence study"
    }
    fn paper_section(&self) -> &'static str {
        "Section 0.0, Fig. 0"
    }
    fn describe_size(&self, size: Size) -> String {
        match size {
            Size::Quick => "N = 16..64".to_string(),
            Size::Small => "N = 16..256".to_string(),
            Size::Paper => "N = 16..512".to_string(),
        }
    }
    fn run(&self, _ctx: &Context) -> anyhow::Result<CaseReport> {
        Ok(report())
    }
}

fn report() -> CaseReport {
    let h = [0.25, 0.125, 0.0625];
    CaseReport {
        setup: vec![
            "u = sin 2 pi x on [0, 4]".to_string(),
            "quadratic basis, sigma = 1.5".to_string(),
        ],
        choices: vec!["Wendland C2 weight **[choice]**".to_string()],
        sections: vec![Section {
            heading: "Errors and orders".to_string(),
            paragraphs: vec![
                "Errors fall as h².\nThe | pipe is escaped in tables only.".to_string()
            ],
            tables: vec![Table {
                name: "errors".to_string(),
                caption: "L2 errors of u".to_string(),
                columns: vec![
                    "N".into(),
                    "h".into(),
                    "error | u".into(),
                    "order".into(),
                    "note".into(),
                ],
                rows: vec![
                    vec![
                        Cell::Int(16),
                        Cell::Fixed(h[0], 4),
                        Cell::Sci(1.25e-2),
                        Cell::Fixed(f64::NAN, 2),
                        Cell::Text("coarse".into()),
                    ],
                    vec![
                        Cell::Int(32),
                        Cell::Fixed(h[1], 4),
                        Cell::Sci(3.125e-3),
                        Cell::Fixed(2.0, 2),
                        Cell::Text(String::new()),
                    ],
                    vec![
                        Cell::Int(64),
                        Cell::Fixed(h[2], 4),
                        Cell::Sci(f64::NAN),
                        Cell::Fixed(1.98765, 2),
                        Cell::Text("a|b".into()),
                    ],
                ],
            }],
            figures: vec![Figure {
                name: "errors_loglog".to_string(),
                caption: "L2 error against h".to_string(),
                plot: Plot::Lines(LinePlot {
                    title: "L2 error".to_string(),
                    x_label: "h".to_string(),
                    y_label: "error".to_string(),
                    log_x: true,
                    log_y: true,
                    series: vec![Series {
                        label: "u".to_string(),
                        points: h.iter().map(|&h| (h, 0.2 * h * h)).collect(),
                        style: Style::LineMarkers,
                    }],
                    slope_triangles: vec![SlopeTriangle {
                        order: 2.0,
                        label: "slope 2".into(),
                    }],
                }),
            }],
        }],
        gates: vec![
            Gate::new("order of u", 1.98765, Criterion::AtLeast(1.7)),
            Gate::new("error at finest", 2.5e-5, Criterion::AtMost(1e-5)),
            Gate::new(
                "smallest sigma",
                1.37,
                Criterion::WithinRelative {
                    expected: 1.37,
                    relative: 0.05,
                },
            ),
            Gate::new(
                "broken",
                f64::NAN,
                Criterion::Within {
                    expected: 0.0,
                    tolerance: 1.0,
                },
            ),
        ],
    }
}

#[test]
fn markdown_layout() {
    let meta = RunMeta {
        size: Size::Small,
        commit: "abc1234".to_string(),
        date: "2025-01-02 03:04 UTC".to_string(),
        wall_seconds: 83.4,
        earlier_wall_seconds: 0.0,
        threads: 2,
        overrides: Vec::new(),
    };
    let md = render_markdown(&Synthetic, &report(), &meta);
    insta::assert_snapshot!(md);
}

/// A series longer than the CSV limit: the data line says the CSV is thinned
/// and at what stride; a short one's line stays as it was.
#[test]
fn data_line_names_a_thinned_csv() {
    let meta = RunMeta {
        size: Size::Quick,
        commit: "abc1234".to_string(),
        date: "2025-01-02 03:04 UTC".to_string(),
        wall_seconds: 1.0,
        earlier_wall_seconds: 0.0,
        threads: 1,
        overrides: Vec::new(),
    };
    let mut long = report();
    long.sections[0].figures[0] = Figure {
        name: "history".to_string(),
        caption: "C_D against t".to_string(),
        plot: Plot::Lines(LinePlot {
            title: String::new(),
            x_label: "t".to_string(),
            y_label: "C_D".to_string(),
            log_x: false,
            log_y: false,
            series: vec![Series {
                label: "faithful".to_string(),
                points: (0..53_747).map(|i| (i as f64, 1.0)).collect(),
                style: Style::Line,
            }],
            slope_triangles: vec![],
        }),
    };
    let md = render_markdown(&Synthetic, &long, &meta);
    assert!(
        md.contains(
            "*C_D against t* (data: [history.csv](history.csv); CSV thinned to at most 5000 \
             rows a series, first and last point kept: faithful every 11th of 53747 points; the \
             figure draws every point)\n"
        ),
        "{md}"
    );
    let md = render_markdown(&Synthetic, &report(), &meta);
    assert!(
        md.contains("*L2 error against h* (data: [errors_loglog.csv](errors_loglog.csv))\n"),
        "{md}"
    );
}
