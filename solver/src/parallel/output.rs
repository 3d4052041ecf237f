//! ParaView output of a distributed run (issue 25), ParaView's parallel
//! format: every rank writes its own particles as one piece (`.vtu`), and
//! rank 0 the `.pvtu` index of the pieces, which ParaView opens as one
//! data set. No rank holds the whole cloud.

use super::rank::RankSimulation;
use super::ranks::Ranks;
use crate::output::vtu::Piece;
use std::io;
use std::path::{Path, PathBuf};

impl<const D: usize> RankSimulation<D> {
    /// Writes the run's particles as the `.pvtu` index `path` (on rank 0)
    /// and one piece per rank beside it, `<stem>_<rank>.vtu` ([`piece_path`]),
    /// with the point data of [`write_vtu`](crate::vtu::write_vtu). Every
    /// rank must call it (the halo copies are refreshed for the gradients);
    /// a failure to write on any rank fails every rank.
    pub fn write_pvtu(&self, path: &Path, ranks: &(impl Ranks + ?Sized)) -> io::Result<()> {
        let states = self.current_states(ranks);
        let local = self.local();
        let piece = Piece {
            time: self.time,
            gas: &self.options().gas,
            cloud: &local.cloud,
            geometry: &local.geometry,
            states: &states,
            indices: &local.owned,
        };
        let mut written = piece.write(&piece_path(path, ranks.rank()));
        if written.is_ok() && ranks.rank() == 0 {
            let sources: Vec<String> = (0..ranks.size())
                .map(|r| piece_path(path, r))
                .filter_map(|p| Some(p.file_name()?.to_string_lossy().into_owned()))
                .collect();
            written = piece.write_index(path, &sources);
        }
        let everywhere = ranks.min(if written.is_ok() { 1.0 } else { 0.0 }) == 1.0;
        match written {
            Err(e) => Err(e),
            Ok(()) if !everywhere => Err(io::Error::other(format!(
                "another rank could not write its piece of {}",
                path.display()
            ))),
            Ok(()) => Ok(()),
        }
    }
}

/// The piece of `rank` of the `.pvtu` index `path`: `<stem>_<rank>.vtu` in
/// the index's folder.
pub fn piece_path(path: &Path, rank: usize) -> PathBuf {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    path.with_file_name(format!("{stem}_{rank}.vtu"))
}
