//! The halo exchange: before every Runge-Kutta stage each rank sends the
//! states and volumes of its owned particles that other ranks hold as halo
//! copies, and receives those of its own copies. The plan (who sends what
//! to whom, in increasing global index) is agreed once, by one all-to-all
//! of the indices each rank asks for.

use super::halo::Halo;
use super::ranks::Ranks;
use crate::physics::State;

/// Which local particles go to and come from each rank.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Exchange {
    /// `send[s]`: the local indices of the owned particles rank s copies.
    send: Vec<Vec<usize>>,
    /// `receive[s]`: the local indices of the copies rank s owns.
    receive: Vec<Vec<usize>>,
}

/// f64 values per particle in a message: the state's D + 2 and the volume.
const fn values<const D: usize>() -> usize {
    D + 3
}

impl Exchange {
    /// Agrees the plan with the other ranks: `owner[k]` is the rank owning
    /// local particle k of `halo`.
    pub fn plan(halo: &Halo, owner: &[usize], ranks: &(impl Ranks + ?Sized)) -> Self {
        let mut receive = vec![Vec::new(); ranks.size()];
        for (k, &o) in owner.iter().enumerate() {
            if !halo.owned[k] {
                receive[o].push(k);
            }
        }
        let asked: Vec<Vec<u64>> = receive
            .iter()
            .map(|ks| ks.iter().map(|&k| halo.particles[k] as u64).collect())
            .collect();
        let send = ranks
            .all_to_all_u64(&asked)
            .into_iter()
            .map(|globals| {
                globals
                    .into_iter()
                    .map(|g| local_index(halo, g as usize))
                    .collect()
            })
            .collect();
        Self { send, receive }
    }

    /// Halo copies this rank receives from others, and owned particles it sends.
    pub fn counts(&self) -> (usize, usize) {
        let total = |v: &[Vec<usize>]| v.iter().map(Vec::len).sum();
        (total(&self.receive), total(&self.send))
    }

    /// Refreshes the halo copies' states and volumes from their owners.
    pub fn run<const D: usize>(
        &self,
        ranks: &(impl Ranks + ?Sized),
        states: &mut [State<D>],
        volume: &mut [f64],
    ) {
        let messages: Vec<Vec<f64>> = self
            .send
            .iter()
            .map(|ks| {
                let mut m = Vec::with_capacity(ks.len() * values::<D>());
                for &k in ks {
                    let u = &states[k];
                    m.push(u.rho);
                    m.extend_from_slice(&u.mom);
                    m.push(u.energy);
                    m.push(volume[k]);
                }
                m
            })
            .collect();
        let received = ranks.all_to_all_f64(&messages);
        for (ks, message) in self.receive.iter().zip(received) {
            assert_eq!(message.len(), ks.len() * values::<D>(), "halo message size");
            for (&k, v) in ks.iter().zip(message.chunks_exact(values::<D>())) {
                states[k] = State {
                    rho: v[0],
                    mom: std::array::from_fn(|d| v[1 + d]),
                    energy: v[D + 1],
                };
                volume[k] = v[D + 2];
            }
        }
    }
}

/// The local index of global particle g, which the rank holds.
fn local_index(halo: &Halo, g: usize) -> usize {
    halo.particles
        .binary_search(&g)
        .expect("a rank asks only for particles the owner holds")
}
