//! Checkpoints: the full state of a [`Simulation`] (time, step count, cloud,
//! conservative states) plus caller data, in a small binary file that is
//! written atomically and checked on reading.
//!
//! Layout, little endian: the magic `SPHMLSCK`, the format version (u32), the
//! dimension (u32), the payload length (u64), an FNV-1a 64 checksum of the
//! payload (u64), then the payload: the label (u64 length + UTF-8), time
//! (f64), steps (u64), sigma (f64), the domain (`lo`, `hi` as f64, `periodic`
//! as u8 per axis), the particle count (u64), positions, volumes, smoothing
//! lengths and states (f64, `(rho, rho u, rho E)` per particle), and the extra
//! data (u64 count + f64). Options, transport and sources are not stored: the
//! caller rebuilds the simulation as at its start and calls
//! [`Simulation::restore`].

use crate::cloud::{Cloud, Domain};
use crate::error::SolverError;
use crate::physics::State;
use crate::time::Simulation;
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// First bytes of every checkpoint file.
pub const MAGIC: &[u8; 8] = b"SPHMLSCK";
/// Version of the layout this build writes and reads. 2: the same layout, but
/// the extra data that callers store changed meaning (the verify harness's
/// begins with the run's wall time), so files of version 1 are refused.
/// Callers version their extra data themselves (the harness's payload has a
/// version of its own), so a change of theirs leaves this one as it is.
pub const VERSION: u32 = 2;
const HEADER_LEN: usize = 8 + 4 + 4 + 8 + 8;

/// Why a checkpoint could not be written, read or restored; each names the file.
#[derive(Debug, Error)]
pub enum CheckpointError {
    #[error("checkpoint {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Not a checkpoint, another version or dimension, truncated or damaged.
    #[error("checkpoint {} is unusable: {reason}", path.display())]
    Corrupt { path: PathBuf, reason: String },
    /// Readable, but its state does not fit the simulation it should resume
    /// (boxed: a `SolverError` carries a particle's state and position).
    #[error("checkpoint {} does not fit this run: {source}", path.display())]
    Mismatch {
        path: PathBuf,
        source: Box<SolverError>,
    },
}

/// A saved simulation state.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint<const D: usize> {
    /// What run the state belongs to (the caller's run label and settings),
    /// compared on resume so a checkpoint is not applied to another run.
    pub label: String,
    pub time: f64,
    pub steps: usize,
    pub cloud: Cloud<D>,
    pub states: Vec<State<D>>,
    /// Caller data to carry across a restart (e.g. a sampled time series).
    pub extra: Vec<f64>,
}

impl<const D: usize> Checkpoint<D> {
    /// The state of `sim` now.
    pub fn of(sim: &Simulation<D>, label: impl Into<String>, extra: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            time: sim.time,
            steps: sim.steps,
            cloud: sim.cloud.clone(),
            states: sim.states.clone(),
            extra,
        }
    }

    /// The file contents: header and payload.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut p = Vec::new();
        put_u64(&mut p, self.label.len() as u64);
        p.extend_from_slice(self.label.as_bytes());
        put_f64(&mut p, self.time);
        put_u64(&mut p, self.steps as u64);
        let c = &self.cloud;
        put_f64(&mut p, c.sigma);
        c.domain.lo.iter().for_each(|v| put_f64(&mut p, *v));
        c.domain.hi.iter().for_each(|v| put_f64(&mut p, *v));
        p.extend(c.domain.periodic.iter().map(|&b| b as u8));
        put_u64(&mut p, c.len() as u64);
        c.x.iter().flatten().for_each(|v| put_f64(&mut p, *v));
        c.volume.iter().for_each(|v| put_f64(&mut p, *v));
        c.h.iter().for_each(|v| put_f64(&mut p, *v));
        for u in &self.states {
            u.to_vec().iter().for_each(|v| put_f64(&mut p, *v));
        }
        put_u64(&mut p, self.extra.len() as u64);
        self.extra.iter().for_each(|v| put_f64(&mut p, *v));

        let mut out = Vec::with_capacity(HEADER_LEN + p.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(D as u32).to_le_bytes());
        put_u64(&mut out, p.len() as u64);
        put_u64(&mut out, fnv1a(&p));
        out.extend_from_slice(&p);
        out
    }

    /// Parses file contents; `Err` says what is wrong (the caller adds the path).
    pub fn from_bytes(bytes: &[u8]) -> std::result::Result<Self, String> {
        if bytes.len() < HEADER_LEN || &bytes[..8] != MAGIC {
            return Err(if bytes.starts_with(MAGIC) || MAGIC.starts_with(bytes) {
                format!("truncated header ({} bytes)", bytes.len())
            } else {
                "not a sphmls checkpoint (wrong magic bytes)".to_string()
            });
        }
        let mut r = Reader { bytes, at: 8 };
        let version = r.u32()?;
        if version != VERSION {
            return Err(format!(
                "format version {version}, this build reads version {VERSION}"
            ));
        }
        let dim = r.u32()?;
        if dim as usize != D {
            return Err(format!("a {dim}D state, expected {D}D"));
        }
        let len = r.u64()?;
        let sum = r.u64()?;
        let payload = &bytes[HEADER_LEN..];
        if payload.len() as u64 != len {
            return Err(format!(
                "truncated or padded: payload of {} bytes, the header says {len}",
                payload.len()
            ));
        }
        if fnv1a(payload) != sum {
            return Err("checksum mismatch: the file is damaged".to_string());
        }
        let mut r = Reader {
            bytes: payload,
            at: 0,
        };
        let label_len = r.count(1)?;
        let label = String::from_utf8(r.take(label_len)?.to_vec())
            .map_err(|_| "the label is not UTF-8".to_string())?;
        let time = r.f64()?;
        let steps = r.u64()? as usize;
        let sigma = r.f64()?;
        let lo = r.point::<D>()?;
        let hi = r.point::<D>()?;
        let mut periodic = [false; D];
        for p in periodic.iter_mut() {
            *p = r.take(1)?[0] != 0;
        }
        let n = r.count(8 * (2 * D + 4))?;
        let x = (0..n).map(|_| r.point::<D>()).collect::<Result<_, _>>()?;
        let volume = (0..n).map(|_| r.f64()).collect::<Result<_, _>>()?;
        let h = (0..n).map(|_| r.f64()).collect::<Result<_, _>>()?;
        let states = (0..n)
            .map(|_| {
                Ok(State {
                    rho: r.f64()?,
                    mom: r.point::<D>()?,
                    energy: r.f64()?,
                })
            })
            .collect::<Result<_, String>>()?;
        let extra_len = r.count(8)?;
        let extra = (0..extra_len).map(|_| r.f64()).collect::<Result<_, _>>()?;
        if r.at != payload.len() {
            return Err(format!("{} unread bytes at the end", payload.len() - r.at));
        }
        let domain = Domain { lo, hi, periodic };
        Ok(Self {
            label,
            time,
            steps,
            cloud: Cloud {
                domain,
                x,
                volume,
                h,
                sigma,
            },
            states,
            extra,
        })
    }

    /// Writes the checkpoint to `<path>.tmp`, syncs it and renames it onto
    /// `path`: a reader, or a run killed at any moment, sees the old file or
    /// the new one, never a partial one.
    pub fn write(&self, path: &Path) -> Result<(), CheckpointError> {
        let io = |source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        {
            let mut f = std::fs::File::create(&tmp).map_err(io)?;
            f.write_all(&self.to_bytes()).map_err(io)?;
            f.sync_all().map_err(io)?;
        }
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Reads and checks the checkpoint at `path`.
    pub fn read(path: &Path) -> Result<Self, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes).map_err(|reason| CheckpointError::Corrupt {
            path: path.to_path_buf(),
            reason,
        })
    }

    /// Puts this state into `sim` (see [`Simulation::restore`]); `path` is
    /// named in the error.
    pub fn restore_into(self, sim: &mut Simulation<D>, path: &Path) -> Result<(), CheckpointError> {
        sim.restore(self.cloud, self.states, self.time, self.steps)
            .map_err(|source| CheckpointError::Mismatch {
                path: path.to_path_buf(),
                source: Box::new(source),
            })
    }
}

fn put_u64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_f64(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// FNV-1a, 64 bit: enough to tell a damaged file from a good one.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A cursor over bytes whose reads fail, instead of panicking, past the end.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| format!("truncated at byte {}", self.at))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or([0; 4]),
        ))
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }

    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }

    fn point<const D: usize>(&mut self) -> Result<[f64; D], String> {
        let mut p = [0.0; D];
        for v in p.iter_mut() {
            *v = self.f64()?;
        }
        Ok(p)
    }

    /// A count of items of `item_bytes` each, checked against what is left.
    fn count(&mut self, item_bytes: usize) -> Result<usize, String> {
        let n = self.u64()?;
        let left = (self.bytes.len() - self.at) as u64;
        if n.saturating_mul(item_bytes as u64) > left {
            return Err(format!("truncated: a count of {n} does not fit the file"));
        }
        Ok(n as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{IdealGas, Primitive, SchemeOptions, Transport};

    fn vortex_like(transport: Transport<2>) -> Simulation<2> {
        let gas = IdealGas::default();
        let domain = Domain::periodic([0.0, 0.0], [1.0, 1.0]).unwrap();
        let cloud = Cloud::jittered(domain, [12, 12], 1.5, 0.2, 3).unwrap();
        let states = cloud
            .x
            .iter()
            .map(|x| {
                let (s, c) = (2.0 * std::f64::consts::PI * x[0]).sin_cos();
                gas.conservative(&Primitive {
                    rho: 1.0 + 0.1 * s,
                    u: [0.3 * c, 0.2 * s],
                    p: 1.0,
                })
            })
            .collect();
        Simulation::new(cloud, states, SchemeOptions::default(), transport).unwrap()
    }

    fn steps(sim: &mut Simulation<2>, n: usize) {
        for _ in 0..n {
            let dt = sim.stable_dt(0.4);
            sim.step(dt).unwrap();
        }
    }

    /// 20 steps straight and 10 + checkpoint file + resume + 10 give the same
    /// bytes, for fixed and for moving particles.
    #[test]
    fn resume_continues_bit_for_bit() {
        let dir = std::env::temp_dir().join(format!("sphmls-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for transport in [Transport::Eulerian, Transport::Shifted { coefficient: 0.1 }] {
            let name = transport.name();
            let mut straight = vortex_like(transport.clone());
            steps(&mut straight, 20);

            let mut first = vortex_like(transport.clone());
            steps(&mut first, 10);
            let path = dir.join(format!("{name}.ckpt"));
            Checkpoint::of(&first, name, vec![1.5, -2.0])
                .write(&path)
                .unwrap();
            drop(first);
            let saved = Checkpoint::<2>::read(&path).unwrap();
            assert_eq!(saved.extra, [1.5, -2.0]);
            assert_eq!(saved.steps, 10);
            let mut resumed = vortex_like(transport);
            saved.restore_into(&mut resumed, &path).unwrap();
            steps(&mut resumed, 10);

            let a = Checkpoint::of(&straight, name, vec![]).to_bytes();
            let b = Checkpoint::of(&resumed, name, vec![]).to_bytes();
            assert_eq!(a.len(), b.len(), "{name}");
            assert!(
                a == b,
                "{name}: resumed state differs from the straight run"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn damaged_files_are_refused_with_a_reason() {
        let sim = vortex_like(Transport::Lagrangian);
        let bytes = Checkpoint::of(&sim, "run", vec![]).to_bytes();
        assert_eq!(
            Checkpoint::<2>::from_bytes(&bytes).unwrap().states,
            sim.states
        );
        let cut = Checkpoint::<2>::from_bytes(&bytes[..bytes.len() / 2]).unwrap_err();
        assert!(cut.contains("truncated"), "{cut}");
        let head = Checkpoint::<2>::from_bytes(&bytes[..10]).unwrap_err();
        assert!(head.contains("truncated header"), "{head}");
        let mut flipped = bytes.clone();
        *flipped.last_mut().unwrap() ^= 1;
        let sum = Checkpoint::<2>::from_bytes(&flipped).unwrap_err();
        assert!(sum.contains("checksum"), "{sum}");
        let wrong_dim = Checkpoint::<3>::from_bytes(&bytes).unwrap_err();
        assert!(wrong_dim.contains("2D state, expected 3D"), "{wrong_dim}");
        let junk = Checkpoint::<2>::from_bytes(b"hello world, not a checkpoint").unwrap_err();
        assert!(junk.contains("magic"), "{junk}");

        let path = std::env::temp_dir().join(format!("sphmls-ckpt-cut-{}", std::process::id()));
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        let e = Checkpoint::<2>::read(&path).unwrap_err().to_string();
        assert!(
            e.contains(&path.display().to_string()) && e.contains("truncated"),
            "{e}"
        );
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn a_state_of_another_run_is_refused() {
        let mut sim = vortex_like(Transport::Eulerian);
        let mut other = Checkpoint::of(&sim, "run", vec![]);
        other.cloud.x[3][0] += 0.01;
        let e = other
            .restore_into(&mut sim, Path::new("x.ckpt"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.ckpt") && e.contains("positions"), "{e}");
        let mut fewer = Checkpoint::of(&sim, "run", vec![]);
        fewer.states.pop();
        fewer.cloud.x.pop();
        assert!(fewer.restore_into(&mut sim, Path::new("y.ckpt")).is_err());
    }
}
