//! Walls and far fields by mirror (ghost) particles (DESIGN.md 3, after
//! Marrone et al. 2013, the paper's ref. [51]; the paper gives no formula, so
//! this whole module is a **[choice]**).
//!
//! Every fluid particle within two supports (`4 h`) of a wall gets one ghost
//! at its mirror image, with the same volume (on a curved wall scaled as below). The ghosts
//! are appended to the cloud after the fluid particles (indices `n_fluid..`):
//! the interior scheme then runs unchanged, the ghosts being neighbours of the
//! fluid particles that are never updated. Before every Runge-Kutta stage a
//! ghost takes the state of its mirror partner, transformed by the kind of
//! its wall ([`WallKind`]). Two supports of ghosts make every fluid support
//! full, and the fit of every ghost a fluid particle sees full too.
//!
//! A boundary is a list of [`Wall`]s, each a [`WallKind`] on a [`Surface`]:
//! oriented straight [`Segment`]s and [`Circle`]s in 2D; a 3D surface is
//! another [`Surface`]. A ghost lies at `2 x_b - x_i`, `x_b` the nearest wall
//! point of its partner i, and its volume is the partner's times the ratio of
//! the area elements at the two distances from the wall (one on a plane, on a
//! circle `(R - d)/(R + d)` for a body, so that the ghosts of a polar cloud
//! are the polar cloud continued into the body). On a circle the reflection
//! through the nearest point is an involution, so the image of a ghost is its
//! partner itself and the ghost state needs no MLS fit at the image point
//! (DESIGN.md 3 asks for one where the image is not a particle, as for ghosts
//! placed independently of the fluid particles).
//! Walls do not move: walls are for Eulerian simulations (w = 0).
//!
//! The odd no-slip ghost `u_g = 2 u_w - u_m` is the continuation of the
//! velocity only to first order: along the normal line through the foot,
//! `u(x_g) = 2 u_w - u_m + d² ∂_nn u + O(d⁴)` at the distance d of the partner
//! from the wall. [`NoSlipGhosts::Taylor`] adds that term, with `∂_nn u` from a
//! one-sided quadratic MLS fit at the foot over the fluid particles, the wall
//! point held at `u_w` ([`Boundary::fit_wall_curvature`]). **[choice]**: the
//! paper gives no ghost formula; DESIGN.md 3 gives the odd one.

use crate::cloud::{Cloud, Point};
use crate::error::{Result, SolverError};
use crate::linear::Linear;
use crate::mls::{point_second_derivative, Basis, Weight};
use crate::neighbours::Neighbours;
use crate::physics::State;
use std::sync::Arc;

/// Depth of the ghost band in smoothing lengths: two supports of radius `2 h`.
pub const GHOST_DEPTH: f64 = 4.0;

/// Smallest admitted reach of a support (see [`Boundary::check_supports`]),
/// in smoothing lengths: in every direction of the lattice stencil
/// `{-1, 0, 1}^D \ 0`, some neighbour must lie at least this far along it.
/// A full support reaches `2h` along the axes of a lattice, and at least
/// 1.1 h in every stencil direction on a seeded random cloud of the paper's
/// kind (+-V/2, tested); next to an open edge the reach outwards is the
/// distance to the edge, so the first two lattice rows (reach 0 and
/// `dx = 2h/3`) fail.
pub const MIN_REACH: f64 = 0.8;

/// How a no-slip ghost continues the velocity of its partner across the wall.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NoSlipGhosts {
    /// Odd about the wall velocity, `u_g = 2 u_w - u_m` (DESIGN.md 3): first
    /// order wherever `∂_nn u` does not vanish (a curved wall, a pressure
    /// gradient along the wall).
    Odd,
    /// The odd ghost plus the Taylor term `d² ∂_nn u` at the foot: the
    /// continuation of the velocity to `O(d⁴)` (see the module notes). The
    /// default: the odd ghost costs the paper-size shedding drag 3-4 %.
    #[default]
    Taylor,
}

impl NoSlipGhosts {
    /// Both continuations, DESIGN.md 3's first.
    pub const ALL: [Self; 2] = [NoSlipGhosts::Odd, NoSlipGhosts::Taylor];

    /// `odd` or `taylor`.
    pub const fn name(self) -> &'static str {
        match self {
            NoSlipGhosts::Odd => "odd",
            NoSlipGhosts::Taylor => "taylor",
        }
    }

    /// Every [`NoSlipGhosts::name`], for parameter lists.
    pub const NAMES: [&'static str; 2] = [Self::ALL[0].name(), Self::ALL[1].name()];

    /// The ghosts of a [`NoSlipGhosts::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|g| g.name() == name)
    }

    /// How a reading names it.
    pub const fn label(self) -> &'static str {
        match self {
            NoSlipGhosts::Odd => "odd wall ghosts",
            NoSlipGhosts::Taylor => "Taylor wall ghosts",
        }
    }
}

/// What a wall imposes on the ghosts of its fluid particles (DESIGN.md 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallKind<const D: usize> {
    /// A no-slip adiabatic wall moving tangentially with `velocity`: the ghost
    /// velocity is odd about it, `u_g = 2 u_wall - u_m`, plus the Taylor term
    /// where `ghosts` says so; density, pressure and temperature are even
    /// (zero normal heat flux).
    NoSlip {
        velocity: Point<D>,
        ghosts: NoSlipGhosts,
    },
    /// A slip (inviscid) wall: the normal velocity is reversed, the tangential
    /// velocity, density, pressure and temperature are even.
    Slip,
    /// A far field: every ghost holds the given free-stream state.
    FarField { state: State<D> },
}

impl<const D: usize> WallKind<D> {
    /// `no-slip`, `slip` or `far-field`.
    pub fn name(&self) -> &'static str {
        match self {
            WallKind::NoSlip { .. } => "no-slip",
            WallKind::Slip => "slip",
            WallKind::FarField { .. } => "far-field",
        }
    }

    /// The ghost state mirroring the conservative state `m` across a wall of
    /// outward unit normal `n`.
    pub fn ghost_state(&self, m: &State<D>, n: &Point<D>) -> State<D> {
        match self {
            WallKind::NoSlip { velocity, .. } => {
                let kinetic = |mom: &[f64; D]| 0.5 * mom.iter().map(|c| c * c).sum::<f64>() / m.rho;
                let mom: [f64; D] = std::array::from_fn(|d| 2.0 * m.rho * velocity[d] - m.mom[d]);
                State {
                    rho: m.rho,
                    mom,
                    energy: m.energy - kinetic(&m.mom) + kinetic(&mom),
                }
            }
            WallKind::Slip => {
                let normal: f64 = (0..D).map(|d| m.mom[d] * n[d]).sum();
                State {
                    rho: m.rho,
                    mom: std::array::from_fn(|d| m.mom[d] - 2.0 * normal * n[d]),
                    energy: m.energy,
                }
            }
            WallKind::FarField { state } => *state,
        }
    }
}

/// The foot of the perpendicular from a point onto a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection<const D: usize> {
    /// The nearest point of the surface.
    pub point: Point<D>,
    /// The unit outward normal there: from the fluid into the wall.
    pub normal: Point<D>,
    /// The curvature of the surface there, positive where it bulges into the
    /// fluid (a body seen from outside: `1/R` on a circle of radius R, and
    /// `-1/R` for the fluid inside one), zero on a plane. A ghost deeper than
    /// [`MAX_CURVED_DEPTH`] times the radius of curvature is not made.
    pub curvature: f64,
}

/// Deepest ghost behind a wall of positive curvature kappa, as a fraction of
/// the radius of curvature `1/kappa`: the mirror images of a polar cloud
/// crowd towards the centre of a body (their spacing along the wall shrinks as
/// `(R - d)/(R + d)`), and deeper ghosts would have supports too thin for a
/// quadratic fit while no fluid support reaches them (a fluid support that
/// does is reported by [`Boundary::check_supports`]).
pub const MAX_CURVED_DEPTH: f64 = 0.75;

/// The geometry of a wall: the nearest point, the outward normal, the curvature.
pub trait Surface<const D: usize>: Send + Sync + std::fmt::Debug {
    /// The projection of x onto the surface, or `None` where x does not face
    /// it (beyond the ends of a segment, the centre of a circle).
    fn project(&self, x: &Point<D>) -> Option<Projection<D>>;

    /// The signed distance of x from the surface along the outward normal:
    /// negative on the fluid side. `None` where x does not face the surface.
    fn signed_distance(&self, x: &Point<D>) -> Option<f64> {
        self.project(x)
            .map(|p| (0..D).map(|d| (x[d] - p.point[d]) * p.normal[d]).sum())
    }
}

/// An oriented straight segment from `a` to `b`: the fluid lies on its left,
/// so a closed fluid region is bounded counter-clockwise (a body inside the
/// fluid clockwise), and the outward normal is the right-hand normal of `b - a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub a: Point<2>,
    pub b: Point<2>,
}

impl Segment {
    /// A segment of positive length.
    pub fn new(a: Point<2>, b: Point<2>) -> Result<Self> {
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        if !(len > 0.0 && len.is_finite()) {
            return Err(SolverError::invalid(
                "segment",
                format!("{a:?} -> {b:?}"),
                "a wall segment needs two distinct finite end points",
            ));
        }
        Ok(Self { a, b })
    }
}

impl Surface<2> for Segment {
    fn project(&self, x: &Point<2>) -> Option<Projection<2>> {
        let t = [self.b[0] - self.a[0], self.b[1] - self.a[1]];
        let len2 = t[0] * t[0] + t[1] * t[1];
        let s = ((x[0] - self.a[0]) * t[0] + (x[1] - self.a[1]) * t[1]) / len2;
        if !(0.0..=1.0).contains(&s) {
            return None;
        }
        let len = len2.sqrt();
        Some(Projection {
            point: [self.a[0] + s * t[0], self.a[1] + s * t[1]],
            normal: [t[1] / len, -t[0] / len],
            curvature: 0.0,
        })
    }
}

/// Which side of a [`Circle`] the fluid is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// A body: the fluid surrounds the circle.
    Outside,
    /// An outer boundary: the fluid fills the circle.
    Inside,
}

/// A circle of centre `centre` and radius `radius`, the fluid on `side`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    pub centre: Point<2>,
    pub radius: f64,
    pub side: Side,
}

impl Circle {
    /// A circle of positive finite radius.
    pub fn new(centre: Point<2>, radius: f64, side: Side) -> Result<Self> {
        if !(radius > 0.0 && radius.is_finite() && centre.iter().all(|c| c.is_finite())) {
            return Err(SolverError::invalid(
                "circle",
                format!("centre {centre:?}, radius {radius}"),
                "a circular wall needs a finite centre and a positive finite radius",
            ));
        }
        Ok(Self {
            centre,
            radius,
            side,
        })
    }
}

impl Surface<2> for Circle {
    fn project(&self, x: &Point<2>) -> Option<Projection<2>> {
        let r = [x[0] - self.centre[0], x[1] - self.centre[1]];
        let len = (r[0] * r[0] + r[1] * r[1]).sqrt();
        if !(len > 1e-12 * self.radius) {
            return None;
        }
        let e = [r[0] / len, r[1] / len];
        let (normal, curvature) = match self.side {
            Side::Outside => ([-e[0], -e[1]], 1.0 / self.radius),
            Side::Inside => (e, -1.0 / self.radius),
        };
        Some(Projection {
            point: [
                self.centre[0] + self.radius * e[0],
                self.centre[1] + self.radius * e[1],
            ],
            normal,
            curvature,
        })
    }
}

/// A boundary condition on a surface.
#[derive(Clone, Debug)]
pub struct Wall<const D: usize> {
    pub kind: WallKind<D>,
    pub surface: Arc<dyn Surface<D>>,
}

impl<const D: usize> Wall<D> {
    /// A wall of the given kind on a surface.
    pub fn new(kind: WallKind<D>, surface: impl Surface<D> + 'static) -> Self {
        Self {
            kind,
            surface: Arc::new(surface),
        }
    }
}

/// One ghost: its mirror partner, its wall, and the foot point of both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ghost<const D: usize> {
    /// The fluid particle it mirrors.
    pub partner: usize,
    /// Index of its wall in [`Boundary::walls`].
    pub wall: usize,
    /// The nearest wall point of the partner, midway between the two.
    pub foot: Point<D>,
    /// Outward unit normal of the wall at the foot point.
    pub normal: Point<D>,
    /// Distance of the partner (and the ghost) from the wall.
    pub depth: f64,
}

/// The walls of a simulation and the ghosts they made on a fluid cloud.
#[derive(Clone, Debug)]
pub struct Boundary<const D: usize> {
    walls: Vec<Wall<D>>,
    ghosts: Vec<Ghost<D>>,
    n_fluid: usize,
    /// The Taylor terms of the ghosts (CSR): ghost k adds
    /// `sum (u_j - u_w) a_j` over `taylor[taylor_start[k]..taylor_start[k + 1]]`,
    /// the weights of `d² ∂_nn u` at its foot; empty for other ghosts.
    taylor_start: Vec<usize>,
    taylor: Vec<(usize, f64)>,
}

impl<const D: usize> Boundary<D> {
    /// Mirrors the fluid `cloud` across `walls`: returns the boundary and the
    /// cloud with the ghosts appended after the fluid particles. The box
    /// grows along bounded axes to hold the ghosts.
    ///
    /// Errors name the particle and the wall: a fluid particle on or behind a
    /// wall within the ghost band, a ghost mirrored across a periodic axis (a
    /// wall must not cut a periodic direction), a no-slip wall velocity that
    /// is not tangential, or a non-physical far-field state.
    pub fn mirror(walls: Vec<Wall<D>>, cloud: &Cloud<D>) -> Result<(Self, Cloud<D>)> {
        if walls.is_empty() {
            return Err(SolverError::invalid(
                "walls",
                0,
                "a boundary needs at least one wall",
            ));
        }
        for (w, wall) in walls.iter().enumerate() {
            if let WallKind::FarField { state } = &wall.kind {
                if !(state.is_finite() && state.rho > 0.0) {
                    return Err(SolverError::invalid(
                        "far_field",
                        format!("{:?}", state.to_vec()),
                        format!("wall {w}: the free-stream state needs a positive density"),
                    ));
                }
            }
        }
        let n_fluid = cloud.len();
        let mut ghosts = Vec::new();
        let mut x = cloud.x.clone();
        let mut volume = cloud.volume.clone();
        let mut domain = cloud.domain.clone();
        for (w, wall) in walls.iter().enumerate() {
            for i in 0..n_fluid {
                let xi = &cloud.x[i];
                let Some(foot) = wall.surface.project(xi) else {
                    continue;
                };
                let signed: f64 = (0..D)
                    .map(|d| (xi[d] - foot.point[d]) * foot.normal[d])
                    .sum();
                let band = GHOST_DEPTH * cloud.h[i];
                if signed.abs() >= band || foot.curvature * signed.abs() >= MAX_CURVED_DEPTH {
                    continue;
                }
                if signed >= 0.0 {
                    return Err(SolverError::WallSide {
                        particle: i,
                        position: xi.to_vec(),
                        wall: w,
                        distance: signed,
                    });
                }
                if let WallKind::NoSlip { velocity, .. } = &wall.kind {
                    let normal: f64 = (0..D).map(|d| velocity[d] * foot.normal[d]).sum();
                    let speed = velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if normal.abs() > 1e-12 * speed {
                        return Err(SolverError::invalid(
                            "wall_velocity",
                            format!("{velocity:?}"),
                            format!(
                                "wall {w} at {:?}: walls do not move, so the wall velocity \
                                 must be tangential (normal part {normal:e})",
                                foot.point
                            ),
                        ));
                    }
                }
                let image: Point<D> = std::array::from_fn(|d| 2.0 * foot.point[d] - xi[d]);
                for d in 0..D {
                    if domain.periodic[d] {
                        if image[d] < domain.lo[d] || image[d] > domain.hi[d] {
                            return Err(SolverError::invalid(
                                "walls",
                                w,
                                format!(
                                    "wall {w} mirrors particle {i} at {xi:?} to {image:?}, across \
                                     the periodic axis {d}: a wall must not cut a periodic direction"
                                ),
                            ));
                        }
                    } else {
                        domain.lo[d] = domain.lo[d].min(image[d]);
                        domain.hi[d] = domain.hi[d].max(image[d]);
                    }
                }
                ghosts.push(Ghost {
                    partner: i,
                    wall: w,
                    foot: foot.point,
                    normal: foot.normal,
                    depth: -signed,
                });
                x.push(image);
                volume.push(cloud.volume[i] * volume_ratio::<D>(foot.curvature, signed.abs()));
            }
        }
        let full = Cloud::new(domain, x, volume, cloud.sigma)?;
        Ok((
            Self {
                walls,
                taylor_start: vec![0; ghosts.len() + 1],
                taylor: Vec::new(),
                ghosts,
                n_fluid,
            },
            full,
        ))
    }

    /// Builds the Taylor terms of the ghosts of the [`NoSlipGhosts::Taylor`]
    /// walls on the mirrored cloud and its neighbours (once: walls and
    /// particles do not move). For each such ghost, `∂_nn u` at its foot is
    /// the second derivative along the normal of a quadratic MLS fit (cubic
    /// spline) centred on the foot. The fit takes the fluid particles of the
    /// support of the fluid particle nearest the foot, and the foot itself,
    /// where the velocity is the wall's. Error: a fit too one-sided for the
    /// quadratic basis, naming the ghost and its partner.
    pub fn fit_wall_curvature(&mut self, cloud: &Cloud<D>, nb: &Neighbours<D>) -> Result<()> {
        let basis = Basis::<D>::new(2)?;
        let mut start = vec![0];
        let mut terms = Vec::new();
        for (k, g) in self.ghosts.iter().enumerate() {
            if let WallKind::NoSlip {
                ghosts: NoSlipGhosts::Taylor,
                ..
            } = self.walls[g.wall].kind
            {
                let near = self.nearest_fluid(cloud, nb, g.partner, &g.foot);
                let to_near = cloud.domain.separation(&g.foot, &cloud.x[near]);
                let (fluid, mut separations) = nb.seen_from(near, &to_near, self.n_fluid);
                separations.push([0.0; D]);
                let h = cloud.h[near];
                let weights = point_second_derivative(
                    &basis,
                    Weight::CubicSpline,
                    &separations,
                    h,
                    &g.normal,
                )
                .map_err(|(term, pivot, weighted)| {
                    SolverError::invalid(
                        "wall_ghosts",
                        self.n_fluid + k,
                        format!(
                            "the Taylor term of the ghost {} of fluid particle {} (wall {}, foot \
                             {:?}): the one-sided quadratic fit over {weighted} points around \
                             fluid particle {near} is singular (term {term}, relative pivot \
                             {pivot:.1e})",
                            self.n_fluid + k,
                            g.partner,
                            g.wall,
                            g.foot
                        ),
                    )
                })?;
                // The foot's own weight multiplies u - u_w = 0 there.
                let d2 = g.depth * g.depth;
                terms.extend(fluid.iter().zip(&weights).map(|(&j, a)| (j, a * d2)));
            }
            start.push(terms.len());
        }
        self.taylor_start = start;
        self.taylor = terms;
        Ok(())
    }

    /// The fluid particle nearest `x`, by descent through the supports from
    /// `from`: each step moves to the support's fluid particle nearest `x`.
    fn nearest_fluid(
        &self,
        cloud: &Cloud<D>,
        nb: &Neighbours<D>,
        from: usize,
        x: &Point<D>,
    ) -> usize {
        let dist2 = |i: usize| -> f64 {
            let s = cloud.domain.separation(x, &cloud.x[i]);
            s.iter().map(|c| c * c).sum()
        };
        let mut best = (from, dist2(from));
        loop {
            let step = nb
                .of(best.0)
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| j < self.n_fluid)
                .map(|j| (j, dist2(j)))
                .fold(best, |a, b| if b.1 < a.1 { b } else { a });
            if step.0 == best.0 {
                return best.0;
            }
            best = step;
        }
    }

    /// The walls, in the order their ghosts name them.
    pub fn walls(&self) -> &[Wall<D>] {
        &self.walls
    }

    /// The ghosts; ghost k is particle `n_fluid + k`.
    pub fn ghosts(&self) -> &[Ghost<D>] {
        &self.ghosts
    }

    /// Number of fluid particles (the ghosts follow them).
    pub fn n_fluid(&self) -> usize {
        self.n_fluid
    }

    /// Sets every ghost state from its mirror partner (DESIGN.md 3), and adds
    /// the Taylor term of its velocity where [`Boundary::fit_wall_curvature`]
    /// built one (the internal energy kept); `states` holds the fluid states
    /// followed by the ghost states.
    pub fn refresh(&self, states: &mut [State<D>]) {
        let (fluid, ghost_states) = states.split_at_mut(self.n_fluid);
        for (k, (g, u)) in self.ghosts.iter().zip(ghost_states).enumerate() {
            let kind = &self.walls[g.wall].kind;
            *u = kind.ghost_state(&fluid[g.partner], &g.normal);
            // Only the ghosts of Taylor no-slip walls have terms.
            let terms = &self.taylor[self.taylor_start[k]..self.taylor_start[k + 1]];
            if let (false, WallKind::NoSlip { velocity, .. }) = (terms.is_empty(), kind) {
                let mut taylor = [0.0; D];
                for &(j, a) in terms {
                    for (d, t) in taylor.iter_mut().enumerate() {
                        *t += a * (fluid[j].mom[d] / fluid[j].rho - velocity[d]);
                    }
                }
                let kinetic = |mom: &[f64; D]| 0.5 * mom.iter().map(|c| c * c).sum::<f64>() / u.rho;
                let before = kinetic(&u.mom);
                for (m, t) in u.mom.iter_mut().zip(taylor) {
                    *m += u.rho * t;
                }
                u.energy += kinetic(&u.mom) - before;
            }
        }
    }

    /// The fluid states followed by their ghosts' states.
    pub fn with_ghost_states(&self, fluid: &[State<D>]) -> Vec<State<D>> {
        let mut states = fluid.to_vec();
        // Placeholders, every one overwritten by the refresh.
        states.resize(self.n_fluid + self.ghosts.len(), State::zero());
        self.refresh(&mut states);
        states
    }

    /// Checks that every fluid particle, and every ghost a fluid particle
    /// sees, has a full support: in each direction e of the stencil
    /// `{-1, 0, 1}^D \ 0` (normalised) the reach `max_j (x_j - x_i) . e / h_i`
    /// is at least [`MIN_REACH`]. A shorter reach means a boundary without a
    /// wall, a gap at a corner of two walls, or a fluid region too thin for
    /// two supports of ghosts. Far-field ghosts are exempt: they all hold the
    /// one free-stream state, which any fit reproduces exactly (partition of
    /// unity), so their supports may be one-sided, as they are outside a
    /// stretched polar cloud, whose ghosts grow with the distance from the wall.
    pub fn check_supports(&self, cloud: &Cloud<D>, nb: &Neighbours<D>) -> Result<()> {
        let mut seen = vec![false; cloud.len()];
        for i in 0..self.n_fluid {
            seen[i] = true;
            for &j in nb.of(i) {
                let j = j as usize;
                let far_field = j.checked_sub(self.n_fluid).is_some_and(|k| {
                    matches!(
                        self.walls[self.ghosts[k].wall].kind,
                        WallKind::FarField { .. }
                    )
                });
                seen[j] |= !far_field;
            }
        }
        let directions = stencil_directions::<D>();
        for i in (0..cloud.len()).filter(|&i| seen[i]) {
            let (reach, e) = shortest_reach(nb, &directions, i, cloud.h[i]);
            if reach < MIN_REACH {
                let role = match i.checked_sub(self.n_fluid).map(|k| self.ghosts[k]) {
                    Some(g) => format!(
                        "ghost of fluid particle {} across wall {}",
                        g.partner, g.wall
                    ),
                    None => "fluid".to_string(),
                };
                return Err(SolverError::IncompleteSupport {
                    particle: i,
                    position: cloud.x[i].to_vec(),
                    neighbours: nb.count(i),
                    reach,
                    direction: e.to_vec(),
                    role,
                });
            }
        }
        Ok(())
    }
}

/// The volume of a ghost over that of its partner at distance d from a wall
/// of curvature kappa: the ratio of the area elements at the two distances,
/// `((1 - kappa d) / (1 + kappa d))^(D - 1)` (exact on a circle and a sphere).
fn volume_ratio<const D: usize>(kappa: f64, d: f64) -> f64 {
    ((1.0 - kappa * d) / (1.0 + kappa * d)).powi(D as i32 - 1)
}

/// The unit vectors along `{-1, 0, 1}^D \ 0`: 2, 8 or 26 directions.
fn stencil_directions<const D: usize>() -> Vec<Point<D>> {
    let mut out = Vec::new();
    for code in 0..3usize.pow(D as u32) {
        let mut rest = code;
        let v: Point<D> = std::array::from_fn(|_| {
            let c = (rest % 3) as f64 - 1.0;
            rest /= 3;
            c
        });
        let norm = v.iter().map(|c| c * c).sum::<f64>().sqrt();
        if norm > 0.0 {
            out.push(v.map(|c| c / norm));
        }
    }
    out
}

/// The shortest reach `min_e max_j (x_j - x_i) . e / h` of particle i over the
/// directions e, and the direction that gives it.
fn shortest_reach<const D: usize>(
    nb: &Neighbours<D>,
    directions: &[Point<D>],
    i: usize,
    h: f64,
) -> (f64, Point<D>) {
    let mut best = (f64::INFINITY, [0.0; D]);
    for e in directions {
        let reach = nb
            .separations(i)
            .iter()
            .map(|s| (0..D).map(|d| s[d] * e[d]).sum::<f64>())
            .fold(0.0f64, f64::max)
            / h;
        if reach < best.0 {
            best = (reach, *e);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::Domain;

    fn state(rho: f64, u: [f64; 2], energy: f64) -> State<2> {
        State {
            rho,
            mom: [rho * u[0], rho * u[1]],
            energy,
        }
    }

    #[test]
    fn segment_projects_with_right_hand_normal() {
        // Tilted wall from (0, 0) to (2, 2): fluid on the left (above).
        let s = Segment::new([0.0, 0.0], [2.0, 2.0]).unwrap();
        let p = s.project(&[0.5, 1.5]).unwrap();
        assert!((p.point[0] - 1.0).abs() < 1e-15 && (p.point[1] - 1.0).abs() < 1e-15);
        let r = 0.5f64.sqrt();
        assert!((p.normal[0] - r).abs() < 1e-15 && (p.normal[1] + r).abs() < 1e-15);
        assert!(s.project(&[-1.0, -0.5]).is_none(), "beyond the end at a");
        assert!(s.project(&[3.0, 2.5]).is_none(), "beyond the end at b");
        assert!(Segment::new([1.0, 1.0], [1.0, 1.0]).is_err());
    }

    #[test]
    fn ghost_states_follow_the_wall_kind() {
        let n = [0.6, -0.8];
        let m = state(1.3, [0.7, -0.2], 3.1);
        let internal =
            |u: &State<2>| u.energy - 0.5 * (u.mom[0].powi(2) + u.mom[1].powi(2)) / u.rho;
        // No-slip: mean velocity of partner and ghost is the wall velocity.
        let g = WallKind::NoSlip {
            velocity: [0.8, 0.6],
            ghosts: NoSlipGhosts::Odd,
        }
        .ghost_state(&m, &n);
        assert_eq!(g.rho, m.rho);
        for d in 0..2 {
            assert!(((g.mom[d] + m.mom[d]) / (2.0 * m.rho) - [0.8, 0.6][d]).abs() < 1e-15);
        }
        assert!(
            (internal(&g) - internal(&m)).abs() < 1e-14,
            "pressure and temperature even"
        );
        // Slip: normal part reversed, tangential kept, energy unchanged.
        let g = WallKind::Slip.ghost_state(&m, &n);
        let dot = |a: &[f64; 2], b: &[f64; 2]| a[0] * b[0] + a[1] * b[1];
        let t = [0.8, 0.6];
        assert!((dot(&g.mom, &n) + dot(&m.mom, &n)).abs() < 1e-15);
        assert!((dot(&g.mom, &t) - dot(&m.mom, &t)).abs() < 1e-15);
        assert_eq!((g.rho, g.energy), (m.rho, m.energy));
        // Far field: the given state.
        let inf = state(1.0, [0.1, 0.0], 2.5);
        assert_eq!(WallKind::FarField { state: inf }.ghost_state(&m, &n), inf);
    }

    /// A channel periodic in x between walls at y = 0 and y = 1.
    fn channel(n: usize) -> (Domain<2>, Cloud<2>) {
        let dom = Domain::new([0.0, 0.0], [0.5, 1.0], [true, false]).unwrap();
        let cloud = Cloud::lattice(dom.clone(), [n / 2, n], 1.5).unwrap();
        (dom, cloud)
    }

    fn no_slip(a: [f64; 2], b: [f64; 2]) -> Wall<2> {
        Wall::new(
            WallKind::NoSlip {
                velocity: [0.0; 2],
                ghosts: NoSlipGhosts::Odd,
            },
            Segment::new(a, b).unwrap(),
        )
    }

    #[test]
    fn channel_ghosts_are_two_supports_of_mirror_images() {
        let n = 16;
        let (_, cloud) = channel(n);
        let walls = vec![
            no_slip([0.0, 0.0], [0.5, 0.0]),
            no_slip([0.5, 1.0], [0.0, 1.0]),
        ];
        let (boundary, full) = Boundary::mirror(walls, &cloud).unwrap();
        // 4h = 6 dx: six rows of ghosts below and above.
        assert_eq!(boundary.ghosts().len(), 2 * 6 * n / 2);
        let dx = 1.0 / n as f64;
        assert!((full.domain.lo[1] + 5.5 * dx).abs() < 1e-14);
        assert!((full.domain.hi[1] - 1.0 - 5.5 * dx).abs() < 1e-14);
        for (k, g) in boundary.ghosts().iter().enumerate() {
            let (xg, xm) = (full.x[boundary.n_fluid() + k], cloud.x[g.partner]);
            let wall_y = if g.wall == 0 { 0.0 } else { 1.0 };
            assert!((xg[0] - xm[0]).abs() < 1e-15);
            assert!((xg[1] + xm[1] - 2.0 * wall_y).abs() < 1e-14);
            assert_eq!(full.volume[boundary.n_fluid() + k], cloud.volume[g.partner]);
        }
        let nb = Neighbours::search_cells(&full).unwrap();
        boundary.check_supports(&full, &nb).unwrap();
        // Every support reaches its full radius 2h = 3 dx along the axes.
        let dirs = stencil_directions::<2>();
        assert_eq!(dirs.len(), 8);
        for i in 0..boundary.n_fluid() {
            let axes: Vec<[f64; 2]> = dirs
                .iter()
                .filter(|e| e[0] * e[1] == 0.0)
                .copied()
                .collect();
            let (reach, _) = shortest_reach(&nb, &axes, i, full.h[i]);
            assert!((reach - 2.0).abs() < 1e-12, "particle {i}: reach {reach}");
        }
    }

    #[test]
    fn jittered_channel_supports_pass_the_reach_check() {
        // The paper's random clouds (+-V/2, Section 4.1) with both walls.
        let dom = Domain::new([0.0, 0.0], [0.5, 1.0], [true, false]).unwrap();
        let cloud = Cloud::jittered(dom, [16, 32], 1.5, 0.5, 3).unwrap();
        let walls = vec![
            no_slip([0.0, 0.0], [0.5, 0.0]),
            no_slip([0.5, 1.0], [0.0, 1.0]),
        ];
        let (boundary, full) = Boundary::mirror(walls, &cloud).unwrap();
        let nb = Neighbours::search_cells(&full).unwrap();
        let dirs = stencil_directions::<2>();
        let lo = (0..boundary.n_fluid())
            .map(|i| shortest_reach(&nb, &dirs, i, full.h[i]).0)
            .fold(f64::INFINITY, f64::min);
        println!("jittered channel: shortest reach {lo:.3} h");
        assert!(lo > 1.1, "shortest reach {lo}");
        boundary.check_supports(&full, &nb).unwrap();
    }

    #[test]
    fn a_missing_wall_leaves_an_incomplete_support() {
        let (_, cloud) = channel(16);
        let walls = vec![no_slip([0.0, 0.0], [0.5, 0.0])];
        let (boundary, full) = Boundary::mirror(walls, &cloud).unwrap();
        let nb = Neighbours::search_cells(&full).unwrap();
        let e = boundary.check_supports(&full, &nb).unwrap_err();
        match e {
            SolverError::IncompleteSupport {
                position,
                reach,
                direction,
                ..
            } => {
                assert!(
                    position[1] > 0.9,
                    "the particle is near the open top: {position:?}"
                );
                assert!(
                    reach < MIN_REACH && direction[1] > 0.0,
                    "{reach} along {direction:?}"
                );
            }
            other => panic!("unexpected error {other}"),
        }
    }

    /// The velocities of the no-slip ghosts of a boundary on `cloud` for the
    /// fluid velocity field `u`, against `u` itself at the ghosts: the
    /// largest error. The internal energy of every ghost is its partner's.
    fn ghost_velocity_error(
        walls: Vec<Wall<2>>,
        cloud: &Cloud<2>,
        u: impl Fn(&Point<2>) -> [f64; 2],
    ) -> f64 {
        let (mut boundary, full) = Boundary::mirror(walls, cloud).unwrap();
        let nb = Neighbours::search_cells(&full).unwrap();
        boundary.fit_wall_curvature(&full, &nb).unwrap();
        let fluid: Vec<State<2>> = cloud.x.iter().map(|x| state(1.2, u(x), 5.0)).collect();
        let states = boundary.with_ghost_states(&fluid);
        let internal =
            |s: &State<2>| s.energy - 0.5 * (s.mom[0].powi(2) + s.mom[1].powi(2)) / s.rho;
        let mut worst = 0.0f64;
        for (k, g) in states[boundary.n_fluid()..].iter().enumerate() {
            let wall = &boundary.walls()[boundary.ghosts()[k].wall];
            if !matches!(wall.kind, WallKind::NoSlip { .. }) {
                continue;
            }
            let exact = u(&full.x[boundary.n_fluid() + k]);
            for d in 0..2 {
                worst = worst.max((g.mom[d] / g.rho - exact[d]).abs());
            }
            let partner = &fluid[boundary.ghosts()[k].partner];
            assert!(
                (internal(g) - internal(partner)).abs() < 1e-12,
                "ghost {k}: internal energy"
            );
        }
        worst
    }

    #[test]
    fn taylor_ghosts_continue_a_quadratic_velocity_exactly() {
        // A jittered channel: u = y (1 - y) (1, 0.3) vanishes on both walls;
        // the odd ghost misses it by 2 d² at depth d.
        let dom = Domain::new([0.0, 0.0], [0.5, 1.0], [true, false]).unwrap();
        let cloud = Cloud::jittered(dom, [16, 32], 1.5, 0.5, 3).unwrap();
        let parabola = |x: &Point<2>| [x[1] * (1.0 - x[1]), 0.3 * x[1] * (1.0 - x[1])];
        let channel = |ghosts| {
            let kind = WallKind::NoSlip {
                velocity: [0.0; 2],
                ghosts,
            };
            vec![
                Wall::new(kind, Segment::new([0.0, 0.0], [0.5, 0.0]).unwrap()),
                Wall::new(kind, Segment::new([0.5, 1.0], [0.0, 1.0]).unwrap()),
            ]
        };
        let odd = ghost_velocity_error(channel(NoSlipGhosts::Odd), &cloud, parabola);
        let taylor = ghost_velocity_error(channel(NoSlipGhosts::Taylor), &cloud, parabola);
        println!("channel: odd ghosts {odd:.3e}, Taylor ghosts {taylor:.3e}");
        assert!(odd > 1e-2, "the odd ghost misses 2 d²: {odd:e}");
        assert!(taylor < 1e-12, "Taylor ghost error {taylor:e}");
        // Outside a circle of radius R: u = (r² - R²) (1, -0.5), quadratic
        // along every normal line (r = R + s).
        let radius = 0.5;
        let polar = crate::cloud::PolarCloud::new(48, radius, 2.0, 1.0).unwrap();
        let ring = polar.build(1.5).unwrap();
        let swirl = |x: &Point<2>| {
            let q = x[0] * x[0] + x[1] * x[1] - radius * radius;
            [q, -0.5 * q]
        };
        let body = |ghosts| {
            vec![
                Wall::new(
                    WallKind::NoSlip {
                        velocity: [0.0; 2],
                        ghosts,
                    },
                    Circle::new([0.0, 0.0], radius, Side::Outside).unwrap(),
                ),
                Wall::new(
                    WallKind::FarField {
                        state: state(1.0, [0.0; 2], 1.0),
                    },
                    Circle::new([0.0, 0.0], polar.outer_radius(), Side::Inside).unwrap(),
                ),
            ]
        };
        let odd = ghost_velocity_error(body(NoSlipGhosts::Odd), &ring, swirl);
        let taylor = ghost_velocity_error(body(NoSlipGhosts::Taylor), &ring, swirl);
        println!("circle: odd ghosts {odd:.3e}, Taylor ghosts {taylor:.3e}");
        assert!(odd > 1e-3, "the odd ghost misses 2 d²: {odd:e}");
        assert!(taylor < 1e-12, "Taylor ghost error {taylor:e}");
    }

    #[test]
    fn particles_behind_a_wall_and_periodic_cuts_are_refused() {
        let (_, cloud) = channel(16);
        // Reversed orientation: the fluid is behind the bottom wall.
        let e = Boundary::mirror(vec![no_slip([0.5, 0.0], [0.0, 0.0])], &cloud).unwrap_err();
        assert!(matches!(e, SolverError::WallSide { wall: 0, .. }), "{e}");
        assert!(e.to_string().contains("wall 0"));
        // A wall across the periodic x axis.
        let e = Boundary::mirror(vec![no_slip([0.0, 1.0], [0.0, 0.0])], &cloud).unwrap_err();
        assert!(e.to_string().contains("periodic axis 0"), "{e}");
        // A moving wall with a normal velocity.
        let wall = Wall::new(
            WallKind::NoSlip {
                velocity: [0.0, 1.0],
                ghosts: NoSlipGhosts::Odd,
            },
            Segment::new([0.0, 0.0], [0.5, 0.0]).unwrap(),
        );
        let e = Boundary::mirror(vec![wall], &cloud).unwrap_err();
        assert!(e.to_string().contains("wall_velocity"), "{e}");
    }
}
