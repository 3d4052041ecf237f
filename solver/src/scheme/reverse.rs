//! The neighbour lists seen from the other side ([`Reverse`]), which the
//! pairs of eq. (10) need: j in i's support or i in j's.

use crate::neighbours::Neighbours;

/// Slot markers of [`Reverse`]: no such slot.
pub(super) const NO_SLOT: u32 = u32::MAX;

/// The neighbour lists seen from the other side: for every slot (i, j), the
/// slot of i in j's list if j's support holds i; and for each particle i the
/// particles j (in increasing j) whose support holds i while i's does not
/// hold j, with the slot of i in j's list.
pub(super) struct Reverse {
    pub(super) slot: Vec<u32>,
    only_offsets: Vec<usize>,
    only: Vec<(u32, u32)>,
}

impl Reverse {
    /// One pass over the lists in increasing i: the i looked up in j's list
    /// come in increasing order, so a cursor per list finds each in turn.
    /// The slots must fit in u32 (checked by the caller).
    pub(super) fn of<const D: usize>(nb: &Neighbours<D>) -> Self {
        let n = nb.len();
        let mut cursor: Vec<usize> = (0..n).map(|j| nb.slots(j).start).collect();
        let mut slot = vec![NO_SLOT; nb.total()];
        let mut lonely = 0;
        for i in 0..n {
            for (k, &j) in nb.slots(i).zip(nb.of(i)) {
                let j = j as usize;
                let list = nb.of(j);
                let start = nb.slots(j).start;
                let mut c = cursor[j];
                while c - start < list.len() && (list[c - start] as usize) < i {
                    c += 1;
                }
                cursor[j] = c;
                if c - start < list.len() && list[c - start] as usize == i {
                    slot[k] = c as u32;
                } else {
                    lonely += 1;
                }
            }
        }
        // The slots (j, i) without a reverse, bucketed by i.
        let mut only_offsets = vec![0usize; n + 1];
        let mut only = Vec::new();
        if lonely > 0 {
            for j in 0..n {
                for (k, &i) in nb.slots(j).zip(nb.of(j)) {
                    if slot[k] == NO_SLOT {
                        only_offsets[i as usize + 1] += 1;
                    }
                }
            }
            for i in 0..n {
                only_offsets[i + 1] += only_offsets[i];
            }
            let mut fill = only_offsets[..n].to_vec();
            only = vec![(0u32, 0u32); only_offsets[n]];
            for j in 0..n {
                for (k, &i) in nb.slots(j).zip(nb.of(j)) {
                    if slot[k] == NO_SLOT {
                        let i = i as usize;
                        only[fill[i]] = (j as u32, k as u32);
                        fill[i] += 1;
                    }
                }
            }
        }
        Self {
            slot,
            only_offsets,
            only,
        }
    }

    /// Every slot has its reverse: no support holds a particle whose own
    /// support does not hold it back (always so with uniform h).
    #[inline]
    pub(super) fn symmetric(&self) -> bool {
        self.only.is_empty()
    }

    /// The particles j whose support holds i but not i's support j.
    #[inline]
    pub(super) fn only_of(&self, i: usize) -> &[(u32, u32)] {
        if self.only.is_empty() {
            &[]
        } else {
            &self.only[self.only_offsets[i]..self.only_offsets[i + 1]]
        }
    }
}
