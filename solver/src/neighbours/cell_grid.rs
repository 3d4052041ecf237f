//! The cell list of [`Neighbours::search_cells`](super::Neighbours::search_cells):
//! the particles binned into a uniform grid of cells, queried for every
//! particle within a radius.

use super::support_radius;
use crate::cloud::{Cloud, Point};

/// The cell size of the cell list in units of the mean particle spacing.
/// About one particle per cell: then a row of cells along axis 0 meets the
/// particles of one lattice row in order, and the lists of a spatially
/// ordered cloud come out nearly sorted.
const CELL_SPACING: f64 = 1.0;

/// A uniform grid of cells over the bounding box of the particles, with the
/// particles sorted by cell (axis 0 fastest, then by index within a cell),
/// so that a row of cells along axis 0 is one contiguous run.
pub(super) struct CellGrid<const D: usize> {
    origin: Point<D>,
    /// Inverse cell size.
    inverse: f64,
    cells: [usize; D],
    /// `start[c]..start[c + 1]`: the particles of cell c in `items`/`points`.
    start: Vec<u32>,
    items: Vec<u32>,
    points: Vec<Point<D>>,
}

impl<const D: usize> CellGrid<D> {
    pub(super) fn new(cloud: &Cloud<D>) -> Self {
        let n = cloud.len();
        let mut lo = [f64::INFINITY; D];
        let mut hi = [f64::NEG_INFINITY; D];
        for x in &cloud.x {
            for d in 0..D {
                lo[d] = lo[d].min(x[d]);
                hi[d] = hi[d].max(x[d]);
            }
        }
        let r_max = (0..n).map(|i| support_radius(cloud, i)).fold(0.0, f64::max);
        let extent: Point<D> = std::array::from_fn(|d| {
            let e = hi[d] - lo[d];
            if e.is_finite() && e > 0.0 {
                e
            } else {
                0.0
            }
        });
        // Cells about the mean spacing (between a quarter and one support
        // radius), coarsened until there are at most a few per particle.
        let spacing = (cloud.volume.iter().sum::<f64>() / n.max(1) as f64).powf(1.0 / D as f64);
        let mut size = (CELL_SPACING * spacing).clamp(0.25 * r_max, r_max);
        if !(size.is_finite() && size > 0.0) {
            size = extent.iter().fold(1.0, |a, &e| f64::max(a, e));
        }
        let max_cells = (4 * n + 64) as f64;
        let count = |size: f64| -> Point<D> {
            std::array::from_fn(|d| (extent[d] / size).floor().min(max_cells) + 1.0)
        };
        while count(size).iter().product::<f64>() > max_cells {
            size *= 2.0;
        }
        let cells: [usize; D] = count(size).map(|c| c as usize);
        let inverse = 1.0 / size;
        let origin: Point<D> = std::array::from_fn(|d| if lo[d].is_finite() { lo[d] } else { 0.0 });
        let mut grid = Self {
            origin,
            inverse,
            cells,
            start: Vec::new(),
            items: Vec::new(),
            points: Vec::new(),
        };
        let total: usize = cells.iter().product();
        let cell_of: Vec<u32> = cloud
            .x
            .iter()
            .map(|x| {
                let mut c = 0;
                for d in (0..D).rev() {
                    let k = grid.coordinate(x[d], d).clamp(0, cells[d] as isize - 1);
                    c = c * cells[d] + k as usize;
                }
                c as u32
            })
            .collect();
        let mut start = vec![0u32; total + 1];
        for &c in &cell_of {
            start[c as usize + 1] += 1;
        }
        for c in 0..total {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; n];
        let mut points = vec![[0.0; D]; n];
        for (i, &c) in cell_of.iter().enumerate() {
            let k = fill[c as usize] as usize;
            fill[c as usize] += 1;
            items[k] = i as u32;
            points[k] = cloud.x[i];
        }
        grid.start = start;
        grid.items = items;
        grid.points = points;
        grid
    }

    /// The (unclamped) cell coordinate of x along axis d; monotone in x.
    #[inline]
    fn coordinate(&self, x: f64, d: usize) -> isize {
        ((x - self.origin[d]) * self.inverse).floor() as isize
    }

    /// Appends every particle j with `|x_j - q|² <= r²`, the distance summed
    /// axis by axis as the k-d tree does, with its separation `x_j - q`.
    #[inline]
    pub(super) fn within(&self, q: &Point<D>, r: f64, found: &mut Vec<(u32, Point<D>)>) {
        let r2 = r * r;
        let mut first = [0usize; D];
        let mut last = [0usize; D];
        for d in 0..D {
            // A margin well above the rounding of q ± r and of the distance
            // test: the cells cover every point the test can accept.
            let reach = r * (1.0 + 1e-12) + 1e-14 * q[d].abs();
            let a = self.coordinate(q[d] - reach, d);
            let b = self.coordinate(q[d] + reach, d);
            let top = self.cells[d] as isize - 1;
            if b < 0 || a > top {
                return;
            }
            first[d] = a.max(0) as usize;
            last[d] = b.min(top) as usize;
        }
        // Odometer over the cell rows (axes 1..D); each row is one run along axis 0.
        let mut row = first;
        loop {
            let mut base = 0;
            for d in (1..D).rev() {
                base = base * self.cells[d] + row[d];
            }
            base *= self.cells[0];
            let begin = self.start[base + first[0]] as usize;
            let end = self.start[base + last[0] + 1] as usize;
            for (p, &j) in self.points[begin..end].iter().zip(&self.items[begin..end]) {
                let s: Point<D> = std::array::from_fn(|d| p[d] - q[d]);
                let mut dist = 0.0;
                for c in &s {
                    dist += c * c;
                }
                if dist <= r2 {
                    found.push((j, s));
                }
            }
            let mut d = 1;
            loop {
                if d >= D {
                    return;
                }
                if row[d] < last[d] {
                    row[d] += 1;
                    break;
                }
                row[d] = first[d];
                d += 1;
            }
        }
    }
}
