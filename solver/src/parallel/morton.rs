//! The Morton (Z-order) space-filling curve over the domain box: each
//! position is quantised to `63 / D` bits per axis and the bits interleaved,
//! so that particles close on the curve are close in space and a contiguous
//! range of the curve is a compact piece of the domain.

use crate::cloud::{Domain, Point};

/// Bits of each axis in a key: 63 in 1D, 31 in 2D, 21 in 3D.
const fn bits_per_axis(dim: usize) -> u32 {
    63 / dim as u32
}

/// The Morton key of x in `domain`: bit b of axis d's quantised coordinate
/// is bit `b D + d` of the key. Positions outside the box (moved but not yet
/// wrapped) are clamped to its faces.
pub fn key<const D: usize>(domain: &Domain<D>, x: &Point<D>) -> u64 {
    let bits = bits_per_axis(D);
    let cells = (1u64 << bits) as f64;
    let lengths = domain.lengths();
    let mut key = 0u64;
    for d in 0..D {
        let t = (x[d] - domain.lo[d]) / lengths[d];
        let q = (t * cells).clamp(0.0, cells - 1.0) as u64;
        for b in 0..bits {
            key |= ((q >> b) & 1) << (b as usize * D + d);
        }
    }
    key
}

/// The particle indices sorted along the curve; ties (two particles in one
/// cell of the quantisation) keep increasing index, so the order is unique.
pub fn order<const D: usize>(domain: &Domain<D>, x: &[Point<D>]) -> Vec<usize> {
    let mut keyed: Vec<(u64, usize)> = x
        .iter()
        .enumerate()
        .map(|(i, p)| (key(domain, p), i))
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaves_the_axes_bit_by_bit() {
        let dom = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
        // The four quadrants in Z order: (lo, lo), (hi, lo), (lo, hi), (hi, hi).
        let quadrants = [[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]];
        let keys: Vec<u64> = quadrants.iter().map(|x| key(&dom, x)).collect();
        assert!(keys.windows(2).all(|w| w[0] < w[1]), "{keys:?}");
        assert_eq!(key(&dom, &[0.0, 0.0]), 0);
        assert_eq!(key(&dom, &[1.0, 1.0]), (1u64 << 62) - 1);
        // The top bit of axis 0 is bit 60, of axis 1 bit 61.
        assert_eq!(key(&dom, &[0.5, 0.0]), 1 << 60);
        assert_eq!(key(&dom, &[0.0, 0.5]), 1 << 61);
    }

    #[test]
    fn order_is_a_permutation_with_ties_by_index() {
        let dom = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
        let x = vec![
            [0.9, 0.9, 0.9],
            [0.1, 0.1, 0.1],
            [0.9, 0.9, 0.9],
            [0.5, 0.1, 0.1],
        ];
        assert_eq!(order(&dom, &x), vec![1, 3, 0, 2]);
    }
}
