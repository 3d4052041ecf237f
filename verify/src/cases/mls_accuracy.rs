//! Shared measurement of the MLS tests of Section 4.1: L2^N errors of a
//! reconstructed analytic field and its derivatives at the integration points
//! (midpoints between neighbours, eqs. 19-21) and at the particles (eqs. 22-24).

use crate::convergence::convergence;
use crate::harness::{
    Cell, Criterion, Figure, Gate, LinePlot, Plot, Section, Series, SlopeTriangle, Style, Table,
};
use sphmls::{Basis, Cloud, Domain, MlsOperators, Neighbours, Point, Weight};

/// `u(x) = prod_d sin(2 pi x_d)` (eqs. 18 and 25) and all its derivatives.
pub fn sine_product<const D: usize>(x: &Point<D>, alpha: [u8; D]) -> f64 {
    let k = 2.0 * std::f64::consts::PI;
    (0..D)
        .map(|d| {
            let a = alpha[d] as i32;
            k.powi(a) * (k * x[d] + a as f64 * std::f64::consts::FRAC_PI_2).sin()
        })
        .product()
}

/// Which particle cloud a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CloudKind {
    Uniform,
    /// The paper's random cloud: each coordinate perturbed uniformly in +-V^(1/D)/2.
    Random,
}

impl CloudKind {
    pub fn name(self) -> &'static str {
        match self {
            CloudKind::Uniform => "uniform",
            CloudKind::Random => "random",
        }
    }
}

/// Seed of every random cloud of the MLS cases (one per resolution: seed + n).
pub const SEED: u64 = 20220101;

/// The periodic box `[0, 4]^D` and a cloud of `n` particles per axis on it.
pub fn cloud<const D: usize>(kind: CloudKind, n: usize, sigma: f64) -> anyhow::Result<Cloud<D>> {
    let domain = Domain::periodic([0.0; D], [4.0; D])?;
    let amplitude = match kind {
        CloudKind::Uniform => 0.0,
        CloudKind::Random => 0.5,
    };
    Ok(Cloud::jittered(
        domain,
        [n; D],
        sigma,
        amplitude,
        SEED + n as u64,
    )?)
}

/// A quantity whose error is measured: a linear combination of mixed
/// derivatives (a derivative, a Laplacian) or the gradient vector.
#[derive(Clone, Debug)]
pub enum Quantity<const D: usize> {
    /// `sum_k c_k ∂^alpha_k u`.
    Combination(Vec<(f64, [u8; D])>),
    /// The vector of first derivatives; its error is the Euclidean norm of the
    /// difference.
    Gradient,
}

impl<const D: usize> Quantity<D> {
    /// The derivative of order r along the first axis (r = 0 is u itself).
    pub fn derivative(r: u8) -> Self {
        let mut alpha = [0; D];
        alpha[0] = r;
        Quantity::Combination(vec![(1.0, alpha)])
    }

    /// The Laplacian.
    pub fn laplacian() -> Self {
        Quantity::Combination(
            (0..D)
                .map(|d| {
                    let mut alpha = [0; D];
                    alpha[d] = 2;
                    (1.0, alpha)
                })
                .collect(),
        )
    }

    fn error(&self, exact: impl Fn([u8; D]) -> f64, approx: impl Fn([u8; D]) -> f64) -> f64 {
        match self {
            Quantity::Combination(terms) => terms
                .iter()
                .map(|(c, alpha)| c * (approx(*alpha) - exact(*alpha)))
                .sum::<f64>()
                .abs(),
            Quantity::Gradient => (0..D)
                .map(|d| {
                    let mut alpha = [0; D];
                    alpha[d] = 1;
                    (approx(alpha) - exact(alpha)).powi(2)
                })
                .sum::<f64>()
                .sqrt(),
        }
    }
}

/// L2^N errors (root mean square over the evaluation points) of each quantity,
/// at the midpoints and at the particles.
#[derive(Clone, Debug)]
pub struct Errors {
    pub midpoints: Vec<f64>,
    pub particles: Vec<f64>,
}

/// Neighbour counts of a cloud: (mean, min, max), self included.
pub fn neighbour_counts<const D: usize>(nb: &Neighbours<D>) -> (f64, usize, usize) {
    let counts: Vec<usize> = (0..nb.len()).map(|i| nb.count(i)).collect();
    let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
    let min = counts.iter().copied().min().unwrap_or(0);
    let max = counts.iter().copied().max().unwrap_or(0);
    (mean, min, max)
}

/// Fits `u` on the cloud with the given basis degree and measures the errors.
/// Midpoints are `x_ij = (x_i + x_j)/2` for every neighbour j != i of i, with
/// i's fit (eq. 19); particle values use i's fit at `x_i` (eq. 22).
pub fn measure<const D: usize>(
    cloud: &Cloud<D>,
    degree: usize,
    at_midpoints: &[Quantity<D>],
    at_particles: &[Quantity<D>],
) -> anyhow::Result<(Errors, Neighbours<D>)> {
    let nb = Neighbours::search(cloud)?;
    let ops = MlsOperators::build(cloud, &nb, Basis::new(degree)?, Weight::CubicSpline)?;
    let values: Vec<f64> = cloud.x.iter().map(|x| sine_product(x, [0; D])).collect();
    let coeffs = ops.all_coefficients(&nb, &values);
    let m = ops.terms();
    let mut mid = vec![0.0; at_midpoints.len()];
    let mut part = vec![0.0; at_particles.len()];
    let mut n_mid = 0usize;
    for i in 0..cloud.len() {
        let a = &coeffs[i * m..(i + 1) * m];
        let xi = cloud.x[i];
        for (q, acc) in at_particles.iter().zip(part.iter_mut()) {
            let e = q.error(
                |al| sine_product(&xi, al),
                |al| ops.evaluate(i, a, &[0.0; D], al),
            );
            *acc += e * e;
        }
        for (&j, s) in nb.of(i).iter().zip(nb.separations(i)) {
            if j as usize == i {
                continue;
            }
            n_mid += 1;
            let offset: Point<D> = std::array::from_fn(|d| 0.5 * s[d]);
            let x: Point<D> = std::array::from_fn(|d| xi[d] + offset[d]);
            for (q, acc) in at_midpoints.iter().zip(mid.iter_mut()) {
                let e = q.error(
                    |al| sine_product(&x, al),
                    |al| ops.evaluate(i, a, &offset, al),
                );
                *acc += e * e;
            }
        }
    }
    let rms = |sum: f64, count: usize| (sum / count.max(1) as f64).sqrt();
    Ok((
        Errors {
            midpoints: mid.into_iter().map(|s| rms(s, n_mid)).collect(),
            particles: part.into_iter().map(|s| rms(s, cloud.len())).collect(),
        },
        nb,
    ))
}

/// One measured quantity of a convergence study.
#[derive(Clone, Debug)]
pub struct QuantitySpec<const D: usize> {
    /// Short name, e.g. `u'` or `|grad u|`.
    pub name: &'static str,
    pub quantity: Quantity<D>,
    /// Derivative order r: the expected order is k + 1 - r.
    pub order: usize,
    /// Smallest basis degree that can represent it (3 for u''').
    pub min_degree: usize,
}

/// Where errors are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    Midpoints,
    Particles,
}

impl Location {
    pub fn name(self) -> &'static str {
        match self {
            Location::Midpoints => "midpoints",
            Location::Particles => "particles",
        }
    }
}

/// The error of one quantity on one configuration at every resolution.
#[derive(Clone, Debug)]
pub struct Curve {
    pub degree: usize,
    pub cloud: CloudKind,
    pub sigma: f64,
    pub location: Location,
    pub quantity: &'static str,
    pub order: usize,
    pub errors: Vec<f64>,
}

impl Curve {
    /// The expected order k + 1 - r.
    pub fn expected(&self) -> f64 {
        (self.degree + 1 - self.order) as f64
    }
}

/// Runs every configuration (degree x cloud x sigma) at every resolution `n`
/// (particles per axis) and returns one curve per measured quantity.
pub fn study<const D: usize>(
    levels: &[usize],
    degrees: &[usize],
    sigmas: &[f64],
    at_midpoints: &[QuantitySpec<D>],
    at_particles: &[QuantitySpec<D>],
) -> anyhow::Result<Vec<Curve>> {
    let mut curves = Vec::new();
    for &degree in degrees {
        let mids: Vec<&QuantitySpec<D>> = at_midpoints
            .iter()
            .filter(|q| q.min_degree <= degree)
            .collect();
        let parts: Vec<&QuantitySpec<D>> = at_particles
            .iter()
            .filter(|q| q.min_degree <= degree)
            .collect();
        for cloud_kind in [CloudKind::Uniform, CloudKind::Random] {
            for &sigma in sigmas {
                let mut errs_mid = vec![Vec::new(); mids.len()];
                let mut errs_part = vec![Vec::new(); parts.len()];
                for &n in levels {
                    let c = cloud::<D>(cloud_kind, n, sigma)?;
                    let qm: Vec<Quantity<D>> = mids.iter().map(|q| q.quantity.clone()).collect();
                    let qp: Vec<Quantity<D>> = parts.iter().map(|q| q.quantity.clone()).collect();
                    let (e, _) = measure(&c, degree, &qm, &qp).map_err(|err| {
                        anyhow::anyhow!(
                            "{} cloud, n = {n}, sigma = {sigma}, degree {degree}: {err}",
                            cloud_kind.name()
                        )
                    })?;
                    for (acc, v) in errs_mid.iter_mut().zip(e.midpoints) {
                        acc.push(v);
                    }
                    for (acc, v) in errs_part.iter_mut().zip(e.particles) {
                        acc.push(v);
                    }
                }
                for (loc, specs, errs) in [
                    (Location::Midpoints, &mids, errs_mid),
                    (Location::Particles, &parts, errs_part),
                ] {
                    for (q, errors) in specs.iter().zip(errs) {
                        curves.push(Curve {
                            degree,
                            cloud: cloud_kind,
                            sigma,
                            location: loc,
                            quantity: q.name,
                            order: q.order,
                            errors,
                        });
                    }
                }
            }
        }
    }
    Ok(curves)
}

/// Turns the curves of a study into a table of errors and orders (verdicts
/// against the expected order +- `order_margin`), one log-log figure per
/// (location, degree, sigma), and the sigma 1.5 vs 2.0 comparison the paper
/// states for the midpoint reconstruction. The gates are the cases'
/// (`gates.rs`), built with [`order_gates`] and [`sigma_gates`].
pub fn report_study(
    curves: &[Curve],
    levels: &[usize],
    spacing: impl Fn(usize) -> f64,
    order_margin: f64,
) -> Vec<Section> {
    let h: Vec<f64> = levels.iter().map(|&n| spacing(n)).collect();
    let table = orders_table(curves, levels, &h, order_margin);
    let figures = error_figures(curves, &h);
    let comparison = sigma_comparison(curves, levels);
    let orders = Section {
        heading: "Errors and orders of convergence".into(),
        paragraphs: vec![
            "Each row is one quantity on one configuration. The fitted order is the least-squares slope of \
             ln(error) against ln(dx) over all levels; EOC finest is the pairwise order of the two finest levels."
                .into(),
        ],
        tables: vec![table],
        figures,
    };
    vec![orders, comparison]
}

/// The table of errors and orders of every curve at spacings `h`.
fn orders_table(curves: &[Curve], levels: &[usize], h: &[f64], order_margin: f64) -> Table {
    let mut columns: Vec<String> = ["degree", "cloud", "sigma", "location", "quantity"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    columns.extend(levels.iter().map(|n| format!("err N={n}")));
    columns.extend(["EOC finest", "fitted order", "expected", "verdict"].map(String::from));
    let mut rows = Vec::new();
    for c in curves {
        let conv = convergence(h, &c.errors, h.len());
        let expected = c.expected();
        let verdict = if !conv.fitted.is_finite() {
            "n/a"
        } else if conv.fitted < expected - order_margin {
            "BELOW expected"
        } else if conv.fitted > expected + order_margin {
            "superconvergent"
        } else {
            "as expected"
        };
        let mut row = vec![
            Cell::Int(c.degree as i64),
            Cell::Text(c.cloud.name().into()),
            Cell::Fixed(c.sigma, 2),
            Cell::Text(c.location.name().into()),
            Cell::Text(c.quantity.into()),
        ];
        row.extend(c.errors.iter().map(|e| Cell::Sci(*e)));
        row.push(Cell::Fixed(conv.eoc.last().copied().unwrap_or(f64::NAN), 2));
        row.push(Cell::Fixed(conv.fitted, 2));
        row.push(Cell::Fixed(expected, 0));
        row.push(Cell::Text(verdict.into()));
        rows.push(row);
    }
    Table {
        name: "orders".into(),
        caption: format!(
            "L2^N errors, the pairwise order of the two finest levels, and the least-squares order over all \
             levels (spacing dx = 4/N). Expected: k + 1 - r for derivative order r; orders above expected + \
             {order_margin} are marked superconvergent, below expected - {order_margin} fail."
        ),
        columns,
        rows,
    }
}

/// One log-log figure of the errors against the spacings `h` per (location, degree, sigma).
fn error_figures(curves: &[Curve], h: &[f64]) -> Vec<Figure> {
    let mut figures = Vec::new();
    let mut keys: Vec<(Location, usize, u64)> = curves
        .iter()
        .map(|c| (c.location, c.degree, c.sigma.to_bits()))
        .collect();
    keys.dedup();
    keys.sort_by_key(|k| (k.0 == Location::Particles, k.1, k.2));
    keys.dedup();
    for (loc, degree, sigma_bits) in keys {
        let sigma = f64::from_bits(sigma_bits);
        let chosen: Vec<&Curve> = curves
            .iter()
            .filter(|c| c.location == loc && c.degree == degree && c.sigma.to_bits() == sigma_bits)
            .collect();
        let series = chosen
            .iter()
            .map(|c| Series {
                label: format!("{} {}", c.quantity, c.cloud.name()),
                points: h.iter().copied().zip(c.errors.iter().copied()).collect(),
                style: match c.cloud {
                    CloudKind::Uniform => Style::LineMarkers,
                    CloudKind::Random => Style::DashedLine,
                },
            })
            .collect();
        let mut orders: Vec<usize> = chosen.iter().map(|c| degree + 1 - c.order).collect();
        orders.sort_unstable();
        orders.dedup();
        figures.push(Figure {
            name: format!("errors-{}-k{degree}-sigma{sigma}", loc.name()),
            caption: format!(
                "L2^N errors at the {} against dx, degree {degree}, sigma = {sigma}; solid: uniform, dashed: random",
                loc.name()
            ),
            plot: Plot::Lines(LinePlot {
                title: format!("{}, k = {degree}, sigma = {sigma}", loc.name()),
                x_label: "dx".into(),
                y_label: "L2 error".into(),
                log_x: true,
                log_y: true,
                series,
                slope_triangles: orders
                    .into_iter()
                    .map(|o| SlopeTriangle {
                        order: o as f64,
                        label: format!("slope {o}"),
                    })
                    .collect(),
            }),
        });
    }
    figures
}

/// The pairs of midpoint curves at sigma = 1.5 and 2.0 of the same degree,
/// cloud and quantity, in the order of the sigma = 1.5 curves.
fn sigma_pairs(curves: &[Curve]) -> Vec<(&Curve, &Curve)> {
    curves
        .iter()
        .filter(|c| c.sigma == 1.5 && c.location == Location::Midpoints)
        .filter_map(|c15| {
            let c20 = curves.iter().find(|c| {
                c.sigma == 2.0
                    && c.location == c15.location
                    && c.degree == c15.degree
                    && c.cloud == c15.cloud
                    && c.quantity == c15.quantity
            })?;
            Some((c15, c20))
        })
        .collect()
}

/// The number of resolutions where `c15` has the smaller error than `c20`.
fn sigma_wins(c15: &Curve, c20: &Curve) -> usize {
    c15.errors
        .iter()
        .zip(&c20.errors)
        .filter(|(a, b)| a < b)
        .count()
}

/// The sigma 1.5 vs 2.0 comparison of the midpoint reconstruction.
fn sigma_comparison(curves: &[Curve], levels: &[usize]) -> Section {
    // The paper: "the choice of sigma = 2.0 leads to a larger error than that of
    // sigma = 1.5 for all the discretizations".
    let mut cmp_rows = Vec::new();
    let mut cmp_paragraphs = Vec::new();
    for (c15, c20) in sigma_pairs(curves) {
        let better = sigma_wins(c15, c20);
        let ratios: Vec<String> = c15
            .errors
            .iter()
            .zip(&c20.errors)
            .map(|(a, b)| format!("{:.2}", a / b))
            .collect();
        cmp_rows.push(vec![
            Cell::Int(c15.degree as i64),
            Cell::Text(c15.cloud.name().into()),
            Cell::Text(c15.quantity.into()),
            Cell::Text(ratios.join(" / ")),
            Cell::Text(format!("{better} of {}", levels.len())),
        ]);
        if c15.order == 0 && better < levels.len() {
            cmp_paragraphs.push(format!(
                "**Disagreement with the paper:** degree {}, {} cloud: the sigma = 1.5 reconstruction error at \
                 the midpoints is below the sigma = 2.0 one at only {better} of {} resolutions (ratios {}).",
                c15.degree,
                c15.cloud.name(),
                levels.len(),
                c15.errors.iter().zip(&c20.errors).map(|(a, b)| format!("{:.2}", a / b)).collect::<Vec<_>>().join(", ")
            ));
        }
    }
    if cmp_paragraphs.is_empty() {
        cmp_paragraphs.push(
            "As the paper states, the sigma = 1.5 reconstruction error at the midpoints is below the sigma = 2.0 \
             error at every resolution, on both clouds and for both bases (ratios below)."
                .into(),
        );
    }
    Section {
        heading: "sigma = 1.5 against sigma = 2.0".into(),
        paragraphs: cmp_paragraphs,
        tables: vec![Table {
            name: "sigma-comparison".into(),
            caption: "Error ratio e(sigma = 1.5) / e(sigma = 2.0) at the midpoints, coarsest to finest, and the number \
                      of resolutions where sigma = 1.5 is more accurate."
                .into(),
            columns: ["degree", "cloud", "quantity", "ratio per N", "sigma 1.5 better"].map(String::from).to_vec(),
            rows: cmp_rows,
        }],
        figures: Vec::new(),
    }
}

// Shared gate builders of the convergence study, called from the `gates.rs` of
// mls-1d and mls-2d, which hold the criteria.

/// An order gate per curve at spacings `h`: the least-squares order over all
/// levels at least the expected order k + 1 - r less `order_margin`.
pub fn order_gates(curves: &[Curve], h: &[f64], order_margin: f64) -> Vec<Gate> {
    curves
        .iter()
        .map(|c| {
            let conv = convergence(h, &c.errors, h.len());
            Gate::new(
                format!(
                    "order k={} {} sigma={} {} {}",
                    c.degree,
                    c.cloud.name(),
                    c.sigma,
                    c.location.name(),
                    c.quantity
                ),
                conv.fitted,
                Criterion::AtLeast(c.expected() - order_margin),
            )
        })
        .collect()
}

/// A gate per configuration of the reconstructed field itself (r = 0) at the
/// midpoints: sigma = 1.5 has the smaller error than sigma = 2.0 at every one
/// of the `levels`, as the paper states.
pub fn sigma_gates(curves: &[Curve], levels: &[usize]) -> Vec<Gate> {
    sigma_pairs(curves)
        .into_iter()
        .filter(|(c15, _)| c15.order == 0)
        .map(|(c15, c20)| {
            Gate::new(
                format!(
                    "sigma 1.5 beats 2.0 at every N, k={} {} midpoints u",
                    c15.degree,
                    c15.cloud.name()
                ),
                sigma_wins(c15, c20) as f64,
                Criterion::AtLeast(levels.len() as f64),
            )
        })
        .collect()
}
