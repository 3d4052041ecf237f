//! Ranks that are threads of one process ([`ThreadRanks`]), exchanging
//! messages over channels, so the default build tests the distributed run.

use sphmls::parallel::Ranks;
use std::sync::mpsc::{channel, Receiver, Sender};

/// One rank of an in-process run: a channel to and from every rank.
pub struct ThreadRanks {
    rank: usize,
    to: Vec<Sender<Vec<u64>>>,
    from: Vec<Receiver<Vec<u64>>>,
}

impl ThreadRanks {
    /// The ranks of a run of `size`, one for each thread.
    pub fn all(size: usize) -> Vec<Self> {
        let mut senders: Vec<Vec<Sender<Vec<u64>>>> = (0..size).map(|_| Vec::new()).collect();
        let mut receivers: Vec<Vec<Receiver<Vec<u64>>>> = (0..size).map(|_| Vec::new()).collect();
        // Channel (from a, to b): its sender goes to a, its receiver to b.
        for to_a in senders.iter_mut() {
            for from_b in receivers.iter_mut() {
                let (s, r) = channel();
                to_a.push(s);
                from_b.push(r);
            }
        }
        senders
            .into_iter()
            .zip(receivers)
            .enumerate()
            .map(|(rank, (to, from))| Self { rank, to, from })
            .collect()
    }
}

impl Ranks for ThreadRanks {
    fn rank(&self) -> usize {
        self.rank
    }
    fn size(&self) -> usize {
        self.to.len()
    }
    fn all_to_all_u64(&self, send: &[Vec<u64>]) -> Vec<Vec<u64>> {
        for (to, message) in self.to.iter().zip(send) {
            to.send(message.clone()).unwrap();
        }
        self.from.iter().map(|r| r.recv().unwrap()).collect()
    }
    fn all_to_all_f64(&self, send: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let bits: Vec<Vec<u64>> = send
            .iter()
            .map(|m| m.iter().map(|x| x.to_bits()).collect())
            .collect();
        self.all_to_all_u64(&bits)
            .into_iter()
            .map(|m| m.into_iter().map(f64::from_bits).collect())
            .collect()
    }
    fn min(&self, x: f64) -> f64 {
        let all = self.all_to_all_f64(&vec![vec![x]; self.size()]);
        all.iter().map(|m| m[0]).fold(f64::INFINITY, f64::min)
    }
    fn sum(&self, values: &[f64]) -> Vec<f64> {
        let all = self.all_to_all_f64(&vec![values.to_vec(); self.size()]);
        (0..values.len())
            .map(|k| all.iter().map(|m| m[k]).sum())
            .collect()
    }
}

/// `run` on each of `size` thread ranks at once: the results in rank order.
pub fn on_thread_ranks<T: Send>(size: usize, run: impl Fn(ThreadRanks) -> T + Sync) -> Vec<T> {
    std::thread::scope(|scope| {
        let run = &run;
        let handles: Vec<_> = ThreadRanks::all(size)
            .into_iter()
            .map(|ranks| scope.spawn(move || run(ranks)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}
