//! PNG rendering of report figures with plotters.
//!
//! Line plots get linear or logarithmic axes, a legend and optional slope
//! triangles; field plots get coloured dots on an equal-aspect frame with a
//! colour bar. Text uses the DejaVu Sans font bundled by the `dejavu` crate, so
//! no system font library is needed. Non-finite values (and non-positive ones on
//! a log axis) are skipped, never drawn and never a panic.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{anyhow, Context as _, Result};
use plotters::coord::combinators::WithKeyPoints;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::harness::{FieldPlot, Figure, LinePlot, Plot, Series, SlopeTriangle, Style};

/// Size of every PNG, in pixels.
const SIZE: (u32, u32) = (900, 650);
/// Font family name the DejaVu font is registered under.
const FONT: &str = "sans-serif";
const TITLE_PX: u32 = 24;
const AXIS_DESC_PX: u32 = 18;
const TICK_PX: u32 = 15;
const LEGEND_PX: u32 = 15;
/// Width of the strip right of a field plot that holds the colour bar.
const COLOUR_BAR_STRIP: u32 = 170;

/// Series colours (Tableau 10), cycled.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Renders `figure` to a PNG file at `path` (the parent folder must exist).
pub fn render(figure: &Figure, path: &Path) -> Result<()> {
    let (pixels, size) = render_pixels(figure)?;
    write_png(&pixels, size, path).with_context(|| format!("writing {}", path.display()))
}

/// Renders `figure` into 8-bit RGB pixels, row by row; returns them and the
/// image size.
fn render_pixels(figure: &Figure) -> Result<(Vec<u8>, (u32, u32))> {
    register_font()?;
    let size = match &figure.plot {
        Plot::Lines(_) => SIZE,
        Plot::Field(plot) => field_size(plot),
    };
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE)?;
        match &figure.plot {
            Plot::Lines(plot) => draw_lines(&root, plot)?,
            Plot::Field(plot) => draw_field(&root, plot)?,
        }
        root.present()?;
    }
    Ok((pixels, size))
}

/// Writes 8-bit RGB `pixels` as a PNG at the best deflate level with
/// adaptive filtering: lossless, and about 2.6 times smaller than the fast
/// level plotters' own PNG writer uses (the reports' figures are mostly flat
/// colour), for some tens of milliseconds a figure.
fn write_png(pixels: &[u8], (width, height): (u32, u32), path: &Path) -> Result<()> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Best);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(pixels)?;
    writer.finish()?;
    std::fs::write(path, bytes)?;
    Ok(())
}

/// Registers DejaVu Sans as plotters' `sans-serif` family, once per process.
fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("the bundled DejaVu Sans font could not be loaded"))
    }
}

fn font(px: u32) -> TextStyle<'static> {
    (FONT, px).into_font().color(&BLACK)
}

// ---------------------------------------------------------------- axes ----

/// One plot axis: its range, whether it is logarithmic, and its ticks.
#[derive(Clone, Copy, Debug)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Axis {
    /// Whether `v` can be placed on this axis.
    fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    /// An axis covering the usable `values` with a 5 % margin; a unit range
    /// (or one decade) when none is usable.
    fn fit(values: impl Iterator<Item = f64>, log: bool) -> Axis {
        let probe = Axis {
            lo: 0.0,
            hi: 1.0,
            log,
        };
        let (mut lo, mut hi) = values
            .filter(|&v| probe.accepts(v))
            .map(|v| if log { v.log10() } else { v })
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if lo > hi {
            (lo, hi) = (0.0, 1.0);
        } else if hi - lo <= 1e-12 * lo.abs().max(1.0) {
            let half = if log { 0.5 } else { 0.5 * lo.abs().max(1.0) };
            (lo, hi) = (lo - half, hi + half);
        } else {
            let pad = 0.05 * (hi - lo);
            (lo, hi) = (lo - pad, hi + pad);
        }
        if log {
            Axis {
                lo: 10f64.powf(lo),
                hi: 10f64.powf(hi),
                log,
            }
        } else {
            Axis { lo, hi, log }
        }
    }

    /// An axis over the given window, whatever its content.
    fn window(lo: f64, hi: f64) -> Axis {
        Axis { lo, hi, log: false }
    }

    /// Position of `v` on the axis, 0 at `lo` and 1 at `hi`.
    fn unit_of(self, v: f64) -> f64 {
        if self.log {
            (v / self.lo).ln() / (self.hi / self.lo).ln()
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// The value at unit position `t`.
    fn value_at(self, t: f64) -> f64 {
        if self.log {
            self.lo * (self.hi / self.lo).powf(t)
        } else {
            self.lo + t * (self.hi - self.lo)
        }
    }

    /// Decades the axis spans (log axes only).
    fn decades(self) -> f64 {
        (self.hi / self.lo).log10()
    }

    /// Labelled ticks and unlabelled grid lines of a log axis.
    fn ticks(self) -> (Vec<f64>, Vec<f64>) {
        self.log_ticks()
            .unwrap_or_else(|| linear_ticks(self.lo, self.hi))
    }

    /// Powers of ten, or 1-2-5 (then 1..9) mantissas where too few powers fall
    /// in the range; `None` if even those give fewer than two ticks.
    fn log_ticks(self) -> Option<(Vec<f64>, Vec<f64>)> {
        let inside = |v: &f64| *v >= self.lo * (1.0 - 1e-9) && *v <= self.hi * (1.0 + 1e-9);
        let first = self.lo.log10().floor() as i32;
        let last = self.hi.log10().ceil() as i32;
        let with_mantissas = |m: &[f64]| -> Vec<f64> {
            (first..=last)
                .flat_map(|k| m.iter().map(move |m| m * 10f64.powi(k)))
                .filter(inside)
                .collect()
        };
        let all = with_mantissas(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        // Powers of ten if two fit, 1-2-5 if three do, else every mantissa.
        let labelled = [
            (vec![1.0], 2),
            (vec![1.0, 2.0, 5.0], 3),
            ((1..10).map(f64::from).collect(), 2),
        ]
        .into_iter()
        .map(|(m, needed)| (with_mantissas(&m), needed))
        .find(|(t, needed)| t.len() >= *needed)?
        .0;
        let grid = all.into_iter().filter(|v| !labelled.contains(v)).collect();
        Some((labelled, grid))
    }

    fn linear_spec(self) -> RangedCoordf64 {
        (self.lo..self.hi).into()
    }

    fn log_spec(self) -> WithKeyPoints<LogCoord<f64>> {
        let (bold, light) = self.ticks();
        (self.lo..self.hi)
            .log_scale()
            .with_key_points(bold)
            .with_light_points(light)
    }
}

/// "Nice" ticks (steps of 1, 2 or 5 times a power of ten), about six of them,
/// plus grid lines halfway between.
fn linear_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let raw = (hi - lo) / 6.0;
    if !(raw.is_finite() && raw > 0.0) {
        return (vec![], vec![]);
    }
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag);
    let at = |k: f64| {
        let v = k * step;
        if v.abs() < 1e-9 * step {
            0.0
        } else {
            v
        }
    };
    let first = (lo / step).ceil();
    let count = ((hi / step).floor() - first).max(-1.0) as usize + 1;
    let bold = (0..count).map(|i| at(first + i as f64)).collect();
    let light = (0..=count)
        .map(|i| at(first + i as f64 - 0.5))
        .filter(|v| *v >= lo && *v <= hi)
        .collect();
    (bold, light)
}

/// Formats a tick value compactly: up to four significant digits, plain for
/// moderate magnitudes, `2.5e-4` style otherwise.
fn fmt_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".to_string();
    }
    if !(1e-3..1e4).contains(&a) {
        return fmt_sci(v);
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 10) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Formats a value as `2.5e-4`, `1e-6`: three significant digits at most.
fn fmt_sci(v: f64) -> String {
    let s = format!("{v:.2e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        None => s,
    }
}

/// The tick formatter of an axis: on a log axis whose labels would mix plain
/// and scientific notation, all of them in scientific notation.
fn tick_formatter(axis: Axis) -> impl Fn(&f64) -> String {
    let sci = axis.log
        && axis
            .ticks()
            .0
            .iter()
            .any(|v| !(1e-3..1e4).contains(&v.abs()));
    // A linear axis's key points are multiples of a step, summed in floating
    // point: the one at zero can come out as 1.11e-16.
    let zero = if axis.log {
        0.0
    } else {
        1e-9 * (axis.hi - axis.lo).abs()
    };
    move |v: &f64| {
        let v = if v.abs() < zero { 0.0 } else { *v };
        if sci {
            fmt_sci(v)
        } else {
            fmt_tick(v)
        }
    }
}

// ---------------------------------------------------------- line plots ----

/// Marker shapes, cycled over the series.
#[derive(Clone, Copy, Debug)]
enum Shape {
    Circle,
    Triangle,
    Square,
    Cross,
}

impl Shape {
    fn nth(i: usize) -> Shape {
        [Shape::Circle, Shape::Triangle, Shape::Square, Shape::Cross][i % 4]
    }
}

/// Draws a marker of `shape` at `at` (a data point, or a pixel of a legend).
fn draw_marker<CT: CoordTranslate>(
    area: &DrawingArea<BitMapBackend<'_>, CT>,
    at: CT::From,
    shape: Shape,
    colour: RGBColor,
) -> Result<()>
where
    CT::From: Clone,
{
    let fill = colour.filled();
    match shape {
        Shape::Circle => area.draw(&Circle::new(at, 4, fill))?,
        Shape::Triangle => area.draw(&TriangleMarker::new(at, 6, fill))?,
        Shape::Square => {
            area.draw(&(EmptyElement::at(at) + Rectangle::new([(-4, -4), (4, 4)], fill)))?
        }
        Shape::Cross => area.draw(&Cross::new(at, 5, colour.stroke_width(2)))?,
    }
    Ok(())
}

/// The runs of consecutive usable points of a series (a line breaks where a
/// point is skipped).
fn segments(series: &Series, x: Axis, y: Axis) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![];
    let mut current = vec![];
    for &(px, py) in &series.points {
        if x.accepts(px) && y.accepts(py) {
            current.push((px, py));
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

fn draws_line(style: Style) -> bool {
    matches!(style, Style::Line | Style::DashedLine | Style::LineMarkers)
}

/// Where the series are, in unit coordinates of the plotting area: every
/// point, and points along the lines between them, so that legends and slope
/// triangles can be put where they hide the least.
fn occupancy(plot: &LinePlot, x: Axis, y: Axis) -> Vec<(f64, f64)> {
    let mut samples = vec![];
    for series in &plot.series {
        for run in segments(series, x, y) {
            let unit: Vec<(f64, f64)> = run
                .iter()
                .map(|&(a, b)| (x.unit_of(a), y.unit_of(b)))
                .collect();
            samples.extend(&unit);
            if draws_line(series.style) {
                for pair in unit.windows(2) {
                    let (a, b) = (pair[0], pair[1]);
                    let steps = ((b.0 - a.0).hypot(b.1 - a.1) / 0.01).ceil().min(1000.0) as usize;
                    for s in 1..steps {
                        let t = s as f64 / steps as f64;
                        samples.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                    }
                }
            }
        }
    }
    samples
}

/// An axis-aligned box in unit coordinates (y up).
#[derive(Clone, Copy, Debug)]
struct UnitBox {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl UnitBox {
    /// A box of the given size at `place`, `inset` from the edges.
    fn in_corner(place: Corner, w: f64, h: f64, inset: (f64, f64)) -> UnitBox {
        // Horizontal and vertical position: 0 low, 1 middle, 2 high.
        let (across, up) = match place {
            Corner::UpperLeft => (0, 2),
            Corner::UpperRight => (2, 2),
            Corner::LowerLeft => (0, 0),
            Corner::LowerRight => (2, 0),
            Corner::MiddleLeft => (0, 1),
            Corner::MiddleRight => (2, 1),
        };
        let at = |level: i32, size: f64, inset: f64| match level {
            0 => inset,
            1 => 0.5 * (1.0 - size),
            _ => 1.0 - inset - size,
        };
        let (x0, y0) = (at(across, w, inset.0), at(up, h, inset.1));
        UnitBox {
            x0,
            y0,
            x1: x0 + w,
            y1: y0 + h,
        }
    }

    fn contains(&self, (x, y): (f64, f64), pad: f64) -> bool {
        x >= self.x0 - pad && x <= self.x1 + pad && y >= self.y0 - pad && y <= self.y1 + pad
    }

    fn overlaps(&self, other: &UnitBox) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }
}

/// Where in the plotting area a legend or the slope triangles may go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Corner {
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
    MiddleLeft,
    MiddleRight,
}

/// The box (as made by `make`) in the first of `corners` that covers the
/// fewest samples without overlapping `avoid`, and how many samples it covers.
fn emptiest_corner(
    corners: &[Corner],
    samples: &[(f64, f64)],
    avoid: Option<UnitBox>,
    make: impl Fn(Corner) -> UnitBox,
) -> (usize, UnitBox) {
    corners
        .iter()
        .map(|&c| {
            let b = make(c);
            let hidden = samples.iter().filter(|&&p| b.contains(p, 0.02)).count();
            let clash = avoid.is_some_and(|a| a.overlaps(&b));
            (usize::from(clash), hidden, b)
        })
        .min_by_key(|&(clash, hidden, _)| (clash, hidden))
        .map(|(_, hidden, b)| (hidden, b))
        .unwrap_or_else(|| (0, make(Corner::UpperLeft)))
}

/// A slope triangle placed in unit coordinates.
struct PlacedTriangle {
    /// The two ends of the hypotenuse, then the right-angle corner.
    corners: [(f64, f64); 3],
    /// Where the label starts (left-centre anchor).
    label_at: (f64, f64),
    label: String,
}

/// Slope triangles laid out side by side in unit coordinates.
struct TriangleLayout {
    triangles: Vec<PlacedTriangle>,
    /// The box around all of them, kept clear of the legend.
    bounds: UnitBox,
}

/// Lays the slope triangles out in the corner (lower right preferred) that
/// hides the fewest data; `None` unless both axes are logarithmic.
fn layout_triangles(
    area: &Area,
    triangles: &[SlopeTriangle],
    x: Axis,
    y: Axis,
    pixels: (f64, f64),
    samples: &[(f64, f64)],
) -> Result<Option<TriangleLayout>> {
    let triangles: Vec<&SlopeTriangle> = triangles.iter().filter(|t| t.order.is_finite()).collect();
    if !(x.log && y.log) || triangles.is_empty() {
        return Ok(None);
    }
    // Unit rise per unit run of a hypotenuse of slope `order` in log-log space.
    let unit_slope = x.decades() / y.decades();
    let gap = (8.0 / pixels.0, 16.0 / pixels.0);
    let mut labels = vec![];
    for t in &triangles {
        let (tw, th) = area.estimate_text_size(&t.label, &font(LEGEND_PX))?;
        labels.push((f64::from(tw) / pixels.0, f64::from(th) / pixels.1));
    }
    // One run (horizontal leg) for all, so the triangles compare at a glance:
    // the longest of a few that keeps the steepest within a quarter of the
    // height, the group within 80 % of the width and, if possible, all data
    // uncovered.
    let steepest = triangles
        .iter()
        .map(|t| (t.order * unit_slope).abs())
        .fold(0.0, f64::max);
    let label_room: f64 = labels.iter().map(|l| l.0 + gap.0 + gap.1).sum();
    let widest = (0.8 - label_room).max(0.1) / triangles.len() as f64;
    let corners = [
        Corner::LowerRight,
        Corner::UpperLeft,
        Corner::LowerLeft,
        Corner::UpperRight,
    ];
    let inset = (0.05, 0.06);
    let group = |run: f64| {
        let rises: Vec<f64> = triangles
            .iter()
            .map(|t| (t.order * unit_slope).abs() * run)
            .collect();
        let width = labels.iter().map(|l| run + gap.0 + l.0).sum::<f64>()
            + gap.1 * (labels.len() - 1) as f64;
        let height = rises
            .iter()
            .zip(&labels)
            .map(|(r, l)| r.max(l.1))
            .fold(0.0, f64::max);
        let (hidden, bounds) = emptiest_corner(&corners, samples, None, |c| {
            UnitBox::in_corner(c, width, height, inset)
        });
        (hidden, run, rises, bounds)
    };
    let mut best: Option<(usize, f64, Vec<f64>, UnitBox)> = None;
    for run in [0.2f64, 0.14, 0.09, 0.06] {
        let candidate = group(run.min(widest).min(0.25 / steepest.max(1e-12)));
        let hidden = candidate.0;
        let better = match &best {
            None => true,
            Some(b) => hidden < b.0,
        };
        if better {
            best = Some(candidate);
        }
        if hidden == 0 {
            break;
        }
    }
    let Some((_, run, rises, bounds)) = best else {
        return Ok(None);
    };
    let mut placed = vec![];
    let mut right = bounds.x1;
    for ((t, &rise), &(tw, _)) in triangles.iter().zip(&rises).zip(&labels).rev() {
        let x1 = right - tw - gap.0;
        let x0 = x1 - run;
        let base = bounds.y0;
        let (y_left, y_right) = if t.order >= 0.0 {
            (base, base + rise)
        } else {
            (base + rise, base)
        };
        let corner = (x1, y_left);
        placed.push(PlacedTriangle {
            corners: [(x0, y_left), (x1, y_right), corner],
            label_at: (x1 + gap.0, base + 0.5 * rise),
            label: t.label.clone(),
        });
        right = x0 - gap.1;
    }
    Ok(Some(TriangleLayout {
        triangles: placed,
        bounds,
    }))
}

fn draw_lines(root: &Area, plot: &LinePlot) -> Result<()> {
    let points = || plot.series.iter().flat_map(|s| s.points.iter());
    let x = Axis::fit(points().map(|p| p.0), plot.log_x);
    // Only points usable in x decide the y range.
    let y = Axis::fit(points().filter(|p| x.accepts(p.0)).map(|p| p.1), plot.log_y);
    match (x.log, y.log) {
        (false, false) => line_chart(root, plot, x, y, x.linear_spec(), y.linear_spec()),
        (true, false) => line_chart(root, plot, x, y, x.log_spec(), y.linear_spec()),
        (false, true) => line_chart(root, plot, x, y, x.linear_spec(), y.log_spec()),
        (true, true) => line_chart(root, plot, x, y, x.log_spec(), y.log_spec()),
    }
}

fn line_chart<XS, YS>(
    root: &Area,
    plot: &LinePlot,
    x: Axis,
    y: Axis,
    x_spec: XS,
    y_spec: YS,
) -> Result<()>
where
    XS: Ranged<ValueType = f64> + ValueFormatter<f64>,
    YS: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(root)
        .caption(&plot.title, font(TITLE_PX))
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x_spec, y_spec)?;
    let (x_format, y_format) = (tick_formatter(x), tick_formatter(y));
    chart
        .configure_mesh()
        .x_desc(&plot.x_label)
        .y_desc(&plot.y_label)
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .label_style(font(TICK_PX))
        .axis_desc_style(font(AXIS_DESC_PX))
        .bold_line_style(BLACK.mix(0.18))
        .light_line_style(BLACK.mix(0.07))
        .draw()?;

    let mut legend = vec![];
    for (i, series) in plot.series.iter().enumerate() {
        let entry = LegendEntry {
            label: series.label.clone(),
            style: series.style,
            colour: PALETTE[i % PALETTE.len()],
            shape: Shape::nth(i),
        };
        let line = entry.colour.stroke_width(2);
        let runs = segments(series, x, y);
        for run in &runs {
            if series.style == Style::DashedLine {
                chart.draw_series(DashedLineSeries::new(run.iter().copied(), 10, 6, line))?;
            } else if draws_line(series.style) {
                chart.draw_series(LineSeries::new(run.iter().copied(), line))?;
            }
            if matches!(series.style, Style::Markers | Style::LineMarkers) {
                for &p in run {
                    draw_marker(chart.plotting_area(), p, entry.shape, entry.colour)?;
                }
            }
        }
        if !series.label.is_empty() {
            let label = if runs.is_empty() {
                format!("{} (no data)", series.label)
            } else {
                series.label.clone()
            };
            legend.push(LegendEntry { label, ..entry });
        }
    }

    let area = chart.plotting_area();
    let (pw, ph) = area.dim_in_pixel();
    let pixels = (f64::from(pw.max(1)), f64::from(ph.max(1)));
    let samples = occupancy(plot, x, y);
    let to_data = |(u, v): (f64, f64)| (x.value_at(u), y.value_at(v));

    let triangles = layout_triangles(root, &plot.slope_triangles, x, y, pixels, &samples)?;
    if let Some(layout) = &triangles {
        for t in &layout.triangles {
            let data: Vec<(f64, f64)> = t.corners.iter().map(|&c| to_data(c)).collect();
            area.draw(&Polygon::new(data.clone(), BLACK.mix(0.08).filled()))?;
            let mut outline = data;
            outline.push(outline[0]);
            area.draw(&PathElement::new(outline, BLACK.stroke_width(1)))?;
            let anchor = font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
            area.draw(&Text::new(t.label.clone(), to_data(t.label_at), anchor))?;
        }
    }

    if !legend.is_empty() {
        let (w, h, line_height) = legend_size(root, &legend)?;
        let corners = [
            Corner::UpperLeft,
            Corner::UpperRight,
            Corner::LowerLeft,
            Corner::LowerRight,
            Corner::MiddleLeft,
            Corner::MiddleRight,
        ];
        let inset = (LEGEND_INSET / pixels.0, LEGEND_INSET / pixels.1);
        let (_, bounds) = emptiest_corner(&corners, &samples, triangles.map(|t| t.bounds), |c| {
            UnitBox::in_corner(c, w / pixels.0, h / pixels.1, inset)
        });
        let left = (bounds.x0 * pixels.0).round() as i32;
        let top = ((1.0 - bounds.y1) * pixels.1).round() as i32;
        draw_legend(
            &area.strip_coord_spec(),
            &legend,
            (left, top),
            (w, line_height),
        )?;
    }
    Ok(())
}

/// One row of a legend.
struct LegendEntry {
    label: String,
    style: Style,
    colour: RGBColor,
    shape: Shape,
}

/// Gap between the legend and the frame, in pixels.
const LEGEND_INSET: f64 = 6.0;
/// Padding inside the legend box, in pixels.
const LEGEND_PAD: i32 = 8;
/// Width of the line or marker sample in front of each label, in pixels.
const LEGEND_GLYPH: i32 = 34;

/// Pixel width and height of the legend box, and the height of one row.
fn legend_size(area: &Area, entries: &[LegendEntry]) -> Result<(f64, f64, f64)> {
    let style = font(LEGEND_PX);
    let mut width = 0;
    for entry in entries {
        width = width.max(area.estimate_text_size(&entry.label, &style)?.0);
    }
    let line_height = (1.45 * f64::from(LEGEND_PX)).round();
    Ok((
        f64::from(width) + f64::from(LEGEND_GLYPH + 3 * LEGEND_PAD),
        entries.len() as f64 * line_height + f64::from(2 * LEGEND_PAD),
        line_height,
    ))
}

/// Draws the legend box with its top-left corner at `at` (pixels of `area`).
fn draw_legend(
    area: &Area,
    entries: &[LegendEntry],
    at: (i32, i32),
    (width, line_height): (f64, f64),
) -> Result<()> {
    let (left, top) = at;
    let height = entries.len() as f64 * line_height + f64::from(2 * LEGEND_PAD);
    let corner = (left + width.round() as i32, top + height.round() as i32);
    area.draw(&Rectangle::new([at, corner], WHITE.mix(0.92).filled()))?;
    area.draw(&Rectangle::new(
        [at, corner],
        BLACK.mix(0.4).stroke_width(1),
    ))?;
    let text = font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, entry) in entries.iter().enumerate() {
        let y = top + LEGEND_PAD + ((k as f64 + 0.5) * line_height).round() as i32;
        let (x0, x1) = (left + LEGEND_PAD, left + LEGEND_PAD + LEGEND_GLYPH - 6);
        let line = entry.colour.stroke_width(2);
        match entry.style {
            Style::Line | Style::LineMarkers => {
                area.draw(&PathElement::new(vec![(x0, y), (x1, y)], line))?;
            }
            Style::DashedLine => {
                area.draw(&DashedPathElement::new(vec![(x0, y), (x1, y)], 8, 5, line))?;
            }
            Style::Markers => {}
        }
        if matches!(entry.style, Style::Markers | Style::LineMarkers) {
            draw_marker(area, ((x0 + x1) / 2, y), entry.shape, entry.colour)?;
        }
        let label_x = left + LEGEND_PAD + LEGEND_GLYPH + LEGEND_PAD;
        area.draw(&Text::new(entry.label.clone(), (label_x, y), text.clone()))?;
    }
    Ok(())
}

// --------------------------------------------------------- field plots ----

/// The viridis colour map, by linear interpolation between nine samples of
/// matplotlib's table; `t` is clamped to [0, 1].
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let s = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * (STOPS.len() - 1) as f64;
    let k = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The plot window of a field: its bounds if they make a proper box, else the
/// extent of the finite points, else the unit square.
fn field_window(plot: &FieldPlot) -> (Axis, Axis) {
    let (x0, x1, y0, y1) = plot.bounds;
    let proper = |a: f64, b: f64| a.is_finite() && b.is_finite() && b > a;
    if proper(x0, x1) && proper(y0, y1) {
        return (Axis::window(x0, x1), Axis::window(y0, y1));
    }
    let finite = || {
        plot.points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    };
    let x = Axis::fit(finite().map(|p| p.0), false);
    let y = Axis::fit(finite().map(|p| p.1), false);
    (x, y)
}

/// Layout of a field plot, in pixels.
const FIELD_MARGIN: u32 = 15;
const FIELD_TOP: u32 = 34;
const FIELD_LEFT: u32 = 75;
const FIELD_BOTTOM: u32 = 55;
/// Height taken by the title, as `DrawingArea::titled` lays it out, plus the
/// outer margin.
const FIELD_TITLE: u32 = 48;

/// Image size for a field plot: full width, and a height that fits the
/// equal-aspect frame (within 360..=650 pixels).
fn field_size(plot: &FieldPlot) -> (u32, u32) {
    let (x, y) = field_window(plot);
    let frame_w = f64::from(SIZE.0 - COLOUR_BAR_STRIP - FIELD_LEFT - 2 * FIELD_MARGIN);
    let frame_h = frame_w * (y.hi - y.lo) / (x.hi - x.lo);
    let chrome = f64::from(FIELD_TITLE + FIELD_TOP + FIELD_MARGIN + FIELD_BOTTOM);
    let height = (frame_h + chrome).clamp(360.0, f64::from(SIZE.1));
    (SIZE.0, height.round() as u32)
}

fn draw_field(root: &Area, plot: &FieldPlot) -> Result<()> {
    let inner = root
        .margin(10, 0, 0, 0)
        .titled(&plot.title, font(TITLE_PX))?;
    let (width, _) = inner.dim_in_pixel();
    let (frame_area, bar_area) = inner.split_horizontally(width.saturating_sub(COLOUR_BAR_STRIP));
    let (x, y) = field_window(plot);

    // Margins that make one unit as long in x as in y.
    let (aw, ah) = frame_area.dim_in_pixel();
    let avail_w = f64::from(aw.saturating_sub(FIELD_LEFT + 2 * FIELD_MARGIN).max(1));
    let avail_h = f64::from(
        ah.saturating_sub(FIELD_BOTTOM + FIELD_TOP + FIELD_MARGIN)
            .max(1),
    );
    let (dx, dy) = (x.hi - x.lo, y.hi - y.lo);
    let scale = (avail_w / dx).min(avail_h / dy);
    let extra_w = (avail_w - scale * dx).max(0.0) as u32;
    let extra_h = (avail_h - scale * dy).max(0.0) as u32;

    let mut chart = ChartBuilder::on(&frame_area)
        .margin_left(FIELD_MARGIN + extra_w / 2)
        .margin_right(FIELD_MARGIN + extra_w - extra_w / 2)
        .margin_top(FIELD_TOP + extra_h / 2)
        .margin_bottom(FIELD_MARGIN + extra_h - extra_h / 2)
        .x_label_area_size(FIELD_BOTTOM)
        .y_label_area_size(FIELD_LEFT)
        .build_cartesian_2d(x.linear_spec(), y.linear_spec())?;
    chart
        .configure_mesh()
        .x_desc("x")
        .y_desc("y")
        .x_label_formatter(&|v| fmt_tick(*v))
        .y_label_formatter(&|v| fmt_tick(*v))
        .label_style(font(TICK_PX))
        .axis_desc_style(font(AXIS_DESC_PX))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()?;

    let inside = |&&(px, py, v): &&(f64, f64, f64)| {
        v.is_finite() && px >= x.lo && px <= x.hi && py >= y.lo && py <= y.hi
    };
    let shown: Vec<&(f64, f64, f64)> = plot.points.iter().filter(inside).collect();
    let (vmin, vmax) = shown
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.2), b.max(p.2))
        });

    let plot_area = chart.plotting_area();
    if shown.is_empty() {
        let centre = (x.value_at(0.5), y.value_at(0.5));
        let anchor = font(AXIS_DESC_PX).pos(Pos::new(HPos::Center, VPos::Center));
        plot_area.draw(&Text::new("no data", centre, anchor))?;
        return Ok(());
    }
    let (_, rows) = plot_area.get_pixel_range();
    // Dots a little smaller than the mean spacing, so a cloud nearly tiles.
    let spacing_px = scale * (dx * dy / shown.len() as f64).sqrt();
    let radius = (0.45 * spacing_px).clamp(1.0, 8.0).round() as i32;
    let span = vmax - vmin;
    let unit = |v: f64| if span > 0.0 { (v - vmin) / span } else { 0.5 };
    chart.draw_series(
        shown
            .iter()
            .map(|&&(px, py, v)| Circle::new((px, py), radius, viridis(unit(v)).filled())),
    )?;
    draw_colour_bar(&bar_area, rows, vmin, vmax, &plot.value_label)
}

/// A vertical colour bar spanning the pixel rows of the plot frame, with ticks,
/// the value label above it and the min and max values below it, drawn in the
/// strip `area` right of the frame.
fn draw_colour_bar(
    area: &Area,
    rows: std::ops::Range<i32>,
    vmin: f64,
    vmax: f64,
    label: &str,
) -> Result<()> {
    let (_, y_base) = area.get_base_pixel();
    let (top, bottom) = (rows.start - y_base, rows.end - y_base);
    let (left, right) = (12, 36);
    let height = f64::from((bottom - top).max(1));
    for row in top..bottom {
        let t = f64::from(bottom - row) / height;
        area.draw(&Rectangle::new(
            [(left, row), (right, row + 1)],
            viridis(t).filled(),
        ))?;
    }
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        BLACK.stroke_width(1),
    ))?;

    let span = vmax - vmin;
    let row_of = |v: f64| {
        if span > 0.0 {
            bottom - ((v - vmin) / span * height).round() as i32
        } else {
            (top + bottom) / 2
        }
    };
    let tick_font = font(TICK_PX).pos(Pos::new(HPos::Left, VPos::Center));
    let (ticks, _) = if span > 0.0 {
        linear_ticks(vmin, vmax)
    } else {
        (vec![vmin], vec![])
    };
    for v in ticks {
        let r = row_of(v);
        area.draw(&PathElement::new(vec![(right, r), (right + 5, r)], BLACK))?;
        area.draw(&Text::new(fmt_tick(v), (right + 8, r), tick_font.clone()))?;
    }

    // The label goes above the bar, right-aligned to the image edge if it
    // is too wide for the strip.
    let (strip_w, _) = area.dim_in_pixel();
    let label_font = font(AXIS_DESC_PX);
    let (label_w, _) = area.estimate_text_size(label, &label_font)?;
    let label_x = left.min(strip_w as i32 - 6 - label_w as i32);
    let bottom_left = label_font.pos(Pos::new(HPos::Left, VPos::Bottom));
    area.draw(&Text::new(
        label.to_string(),
        (label_x, top - 8),
        bottom_left,
    ))?;
    let small = font(TICK_PX - 1);
    for (k, text) in [
        format!("max {}", fmt_tick(vmax)),
        format!("min {}", fmt_tick(vmin)),
    ]
    .into_iter()
    .enumerate()
    {
        let at = (left - 4, bottom + 10 + 19 * k as i32);
        area.draw(&Text::new(text, at, small.clone()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::{FieldPlot, LinePlot, Series, SlopeTriangle};

    fn temp_png(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("verify-plot-tests-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir.join(name)
    }

    /// Checks that `path` holds a PNG of some substance, then removes it
    /// (set `VERIFY_KEEP_TEST_PLOTS` to keep it for a look).
    fn assert_png(path: &Path) {
        let bytes = std::fs::read(path).expect("png written");
        assert!(bytes.len() > 1000, "png too small: {} bytes", bytes.len());
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        if std::env::var_os("VERIFY_KEEP_TEST_PLOTS").is_none() {
            let _ = std::fs::remove_file(path);
        }
    }

    #[test]
    fn png_holds_the_rendered_pixels() {
        let figure = loglog();
        let (pixels, size) = render_pixels(&figure).expect("render");
        let path = temp_png("pixels.png");
        render(&figure, &path).expect("write");
        let decoder = png::Decoder::new(std::fs::File::open(&path).expect("open"));
        let mut reader = decoder.read_info().expect("png header");
        let mut decoded = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut decoded).expect("png data");
        assert_eq!((info.width, info.height), size);
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        assert!(decoded == pixels, "the PNG is not the rendered image");
        assert!(pixels.iter().any(|&v| v != 255), "nothing was drawn");
        assert_png(&path);
    }

    fn loglog() -> Figure {
        let h: Vec<f64> = (0..6).map(|k| 0.25 * 0.5f64.powi(k)).collect();
        Figure {
            name: "loglog".into(),
            caption: "errors".into(),
            plot: Plot::Lines(LinePlot {
                title: "L2 error of u against h".into(),
                x_label: "h".into(),
                y_label: "L2 error".into(),
                log_x: true,
                log_y: true,
                series: vec![
                    Series {
                        label: "u, uniform".into(),
                        points: h.iter().map(|&h| (h, 3.0 * h * h * h)).collect(),
                        style: Style::LineMarkers,
                    },
                    Series {
                        label: "u', uniform".into(),
                        points: h.iter().map(|&h| (h, 2.0 * h * h)).collect(),
                        style: Style::DashedLine,
                    },
                    Series {
                        label: "u'', random".into(),
                        points: h
                            .iter()
                            .map(|&h| (h, 5.0 * h))
                            .chain([(f64::NAN, 1.0), (0.1, -1.0)])
                            .collect(),
                        style: Style::Markers,
                    },
                    Series {
                        label: "empty".into(),
                        points: vec![],
                        style: Style::Line,
                    },
                ],
                slope_triangles: vec![
                    SlopeTriangle {
                        order: 3.0,
                        label: "slope 3".into(),
                    },
                    SlopeTriangle {
                        order: 2.0,
                        label: "slope 2".into(),
                    },
                    SlopeTriangle {
                        order: 1.0,
                        label: "slope 1".into(),
                    },
                ],
            }),
        }
    }

    fn field() -> Figure {
        let (nx, ny) = (64, 32);
        let points = (0..nx * ny)
            .map(|k| {
                let (i, j) = ((k % nx) as f64, (k / nx) as f64);
                let (x, y) = (4.0 * (i + 0.5) / nx as f64, 2.0 * (j + 0.5) / ny as f64);
                let v = (std::f64::consts::TAU * x / 4.0).sin()
                    * (std::f64::consts::PI * y / 2.0).sin();
                (x, y, if k == 7 { f64::NAN } else { v })
            })
            .collect();
        Figure {
            name: "field".into(),
            caption: "field".into(),
            plot: Plot::Field(FieldPlot {
                title: "u on the particles".into(),
                value_label: "u".into(),
                points,
                bounds: (0.0, 4.0, 0.0, 2.0),
            }),
        }
    }

    #[test]
    fn renders_log_log_plot_with_slope_triangles() {
        let path = temp_png("loglog.png");
        render(&loglog(), &path).expect("render");
        assert_png(&path);
    }

    #[test]
    fn renders_field_plot() {
        let path = temp_png("field.png");
        render(&field(), &path).expect("render");
        assert_png(&path);
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let empty_lines = Figure {
            name: "empty".into(),
            caption: String::new(),
            plot: Plot::Lines(LinePlot {
                title: String::new(),
                x_label: String::new(),
                y_label: String::new(),
                log_x: true,
                log_y: false,
                series: vec![Series {
                    label: "nan".into(),
                    points: vec![(f64::NAN, f64::NAN), (-1.0, 2.0), (1.0, f64::INFINITY)],
                    style: Style::LineMarkers,
                }],
                slope_triangles: vec![SlopeTriangle {
                    order: f64::NAN,
                    label: "x".into(),
                }],
            }),
        };
        let path = temp_png("empty-lines.png");
        render(&empty_lines, &path).expect("render empty lines");
        assert_png(&path);

        let constant_field = Figure {
            name: "const".into(),
            caption: String::new(),
            plot: Plot::Field(FieldPlot {
                title: "constant".into(),
                value_label: "v".into(),
                points: vec![(0.5, 0.5, 1.0), (0.2, 0.7, 1.0)],
                bounds: (f64::NAN, 1.0, 0.0, 0.0),
            }),
        };
        let path = temp_png("const-field.png");
        render(&constant_field, &path).expect("render constant field");
        assert_png(&path);

        let empty_field = Figure {
            name: "none".into(),
            caption: String::new(),
            plot: Plot::Field(FieldPlot {
                title: String::new(),
                value_label: String::new(),
                points: vec![],
                bounds: (0.0, 1.0, 0.0, 1.0),
            }),
        };
        let path = temp_png("empty-field.png");
        render(&empty_field, &path).expect("render empty field");
        assert_png(&path);
    }

    #[test]
    fn ticks_and_labels() {
        assert_eq!(fmt_tick(0.25), "0.25");
        assert_eq!(fmt_tick(2.5e-4), "2.5e-4");
        assert_eq!(fmt_tick(1e-6), "1e-6");
        assert_eq!(fmt_tick(100.0), "100");
        let (bold, light) = linear_ticks(-0.07, 1.07);
        let expected = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
        assert_eq!(bold.len(), expected.len());
        assert!(bold
            .iter()
            .zip(expected)
            .all(|(a, b)| (a - b).abs() < 1e-12));
        assert_eq!(light.len(), 5, "{light:?}");
        let axis = Axis {
            lo: 0.3,
            hi: 0.9,
            log: true,
        };
        let (bold, _) = axis.ticks();
        assert!(bold.len() >= 2, "{bold:?}");
        let linear = Axis {
            lo: -0.6,
            hi: 0.6,
            log: false,
        };
        assert_eq!(tick_formatter(linear)(&1.11e-16), "0");
        assert_eq!(tick_formatter(linear)(&0.2), "0.2");
    }

    #[test]
    fn viridis_ends() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }
}
