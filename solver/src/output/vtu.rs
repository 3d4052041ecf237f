//! ParaView output: the particles of a [`Simulation`] as a VTK XML
//! UnstructuredGrid (`.vtu`, one `VTK_VERTEX` cell per particle, binary data
//! in a raw appended block with UInt64 headers, little endian) and a `.pvd`
//! collection that indexes the files by time.
//!
//! Point data: `volume`, `h`, `density`, `velocity` (3 components, zero
//! beyond D), `pressure`, `temperature`, `vorticity` (2D: the scalar
//! `dv/dx - du/dy`; 3D: the curl, 3 components; absent in 1D) and
//! `neighbours` (the support size, the particle itself included). Velocity
//! gradients are MLS derivatives at the particles, `grad u_i = sum_j g_ij u_j`.
//!
//! Only the fluid particles are written: the ghosts of walls
//! ([`Simulation::with_walls`]) lie outside the fluid and carry mirrored
//! states, so they are left out (they still enter the gradients and
//! neighbour counts of the fluid particles near a wall).

use crate::cloud::{Cloud, Point};
use crate::physics::{IdealGas, State};
use crate::scheme::Geometry;
use crate::time::Simulation;
use std::io::Write;
use std::path::Path;

/// VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// One array of the appended block.
enum Data {
    F64(Vec<f64>),
    I64(Vec<i64>),
    I32(Vec<i32>),
    U8(Vec<u8>),
}

impl Data {
    fn type_name(&self) -> &'static str {
        match self {
            Data::F64(_) => "Float64",
            Data::I64(_) => "Int64",
            Data::I32(_) => "Int32",
            Data::U8(_) => "UInt8",
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Data::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Data::I64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Data::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Data::U8(v) => v.clone(),
        }
    }
}

/// A named array with its number of components.
struct Array {
    name: &'static str,
    components: usize,
    data: Data,
}

/// The particles one `.vtu` file holds: `indices` of a cloud with its
/// geometry and states (the fluid particles of a [`Simulation`], or a
/// rank's own particles of a distributed run).
pub(crate) struct Piece<'a, const D: usize> {
    pub time: f64,
    pub gas: &'a IdealGas,
    pub cloud: &'a Cloud<D>,
    pub geometry: &'a Geometry<D>,
    /// The states of every particle of `cloud` (the gradients read them).
    pub states: &'a [State<D>],
    pub indices: &'a [usize],
}

impl<const D: usize> Piece<'_, D> {
    /// The MLS gradient `[d u_a / d x_b]` at each written particle,
    /// `grad u_i = sum_j g_ij u_j`.
    fn velocity_gradients(&self) -> Vec<[Point<D>; D]> {
        let u: Vec<Point<D>> = self
            .states
            .iter()
            .map(|s| std::array::from_fn(|d| s.mom[d] / s.rho))
            .collect();
        let g = self.geometry;
        self.indices
            .iter()
            .map(|&i| {
                let mut du = [[0.0; D]; D];
                for (slot, &j) in g.neighbours.slots(i).zip(g.neighbours.of(i)) {
                    let w = g.operators.gradient_weight(i, slot);
                    for a in 0..D {
                        for b in 0..D {
                            du[a][b] += w[b] * u[j as usize][a];
                        }
                    }
                }
                du
            })
            .collect()
    }

    /// The point data, in file order.
    fn point_data(&self) -> Vec<Array> {
        let gas = self.gas;
        let pick = |v: &[f64]| self.indices.iter().map(|&i| v[i]).collect::<Vec<_>>();
        let prim: Vec<_> = self
            .indices
            .iter()
            .map(|&i| gas.primitive(&self.states[i]))
            .collect();
        let grad = self.velocity_gradients();
        let scalar = |name, v: Vec<f64>| Array {
            name,
            components: 1,
            data: Data::F64(v),
        };
        let mut arrays = vec![
            scalar("volume", pick(&self.cloud.volume)),
            scalar("h", pick(&self.cloud.h)),
            scalar("density", prim.iter().map(|w| w.rho).collect()),
            Array {
                name: "velocity",
                components: 3,
                data: Data::F64(
                    self.indices
                        .iter()
                        .map(|&i| &self.states[i])
                        .flat_map(|s| {
                            (0..3).map(move |d| if d < D { s.mom[d] / s.rho } else { 0.0 })
                        })
                        .collect(),
                ),
            },
            scalar("pressure", prim.iter().map(|w| w.p).collect()),
            scalar(
                "temperature",
                prim.iter().map(|w| gas.temperature(w)).collect(),
            ),
        ];
        arrays.extend(vorticity(&grad));
        let nb = &self.geometry.neighbours;
        arrays.push(Array {
            name: "neighbours",
            components: 1,
            data: Data::I32(self.indices.iter().map(|&i| nb.count(i) as i32).collect()),
        });
        arrays
    }

    /// The points and the cells, one vertex per point.
    fn points_and_cells(&self) -> (Array, [Array; 3]) {
        let n = self.indices.len();
        let x = &self.cloud.x;
        let points = Array {
            name: "Points",
            components: 3,
            data: Data::F64(
                self.indices
                    .iter()
                    .flat_map(|&i| (0..3).map(move |d| if d < D { x[i][d] } else { 0.0 }))
                    .collect(),
            ),
        };
        let cells = [
            Array {
                name: "connectivity",
                components: 1,
                data: Data::I64((0..n as i64).collect()),
            },
            Array {
                name: "offsets",
                components: 1,
                data: Data::I64((1..=n as i64).collect()),
            },
            Array {
                name: "types",
                components: 1,
                data: Data::U8(vec![VTK_VERTEX; n]),
            },
        ];
        (points, cells)
    }

    /// Writes the piece to `path` (via `<path>.tmp` and a rename, so
    /// ParaView never opens a half-written file).
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let n = self.indices.len();
        let (points, cells) = self.points_and_cells();
        let mut xml = String::new();
        let mut block = Vec::new();
        let mut entry = |xml: &mut String, a: &Array| {
            xml.push_str(&format!(
                "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{}\"/>\n",
                a.data.type_name(),
                a.name,
                a.components,
                block.len()
            ));
            let bytes = a.data.bytes();
            block.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
            block.extend_from_slice(&bytes);
        };
        xml.push_str(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
             \x20 <UnstructuredGrid>\n",
        );
        xml.push_str(&format!(
            "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:e}</DataArray>\n    </FieldData>\n",
            self.time
        ));
        xml.push_str(&format!(
            "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n      <PointData>\n"
        ));
        for a in &self.point_data() {
            entry(&mut xml, a);
        }
        xml.push_str("      </PointData>\n      <Points>\n");
        entry(&mut xml, &points);
        xml.push_str("      </Points>\n      <Cells>\n");
        for a in &cells {
            entry(&mut xml, a);
        }
        xml.push_str(
            "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _",
        );
        let mut bytes = xml.into_bytes();
        bytes.extend_from_slice(&block);
        bytes.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
        write_atomic(path, &bytes)
    }

    /// The `.pvtu` index of pieces like this one, the files `sources`
    /// (relative to the index's folder, one per rank): the arrays' names,
    /// types and components, which every piece shares.
    pub fn write_index(&self, path: &Path, sources: &[String]) -> std::io::Result<()> {
        let declare = |a: &Array| {
            format!(
                "      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n",
                a.data.type_name(),
                a.name,
                a.components
            )
        };
        // The layout alone: the arrays of no particle.
        let layout = Piece {
            indices: &[],
            ..*self
        };
        let mut xml = String::from(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
             \x20 <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData>\n",
        );
        for a in &layout.point_data() {
            xml.push_str(&declare(a));
        }
        xml.push_str("    </PPointData>\n    <PPoints>\n");
        xml.push_str(&declare(&layout.points_and_cells().0));
        xml.push_str("    </PPoints>\n");
        for source in sources {
            xml.push_str(&format!("    <Piece Source=\"{source}\"/>\n"));
        }
        xml.push_str("  </PUnstructuredGrid>\n</VTKFile>\n");
        write_atomic(path, xml.as_bytes())
    }
}

/// The vorticity from the velocity gradients `grad[a][b] = d u_a / d x_b`:
/// 2D the scalar `dv/dx - du/dy`, 3D the curl; none in 1D.
fn vorticity<const D: usize>(grad: &[[Point<D>; D]]) -> Option<Array> {
    let at = |g: &[Point<D>; D], a: usize, b: usize| g[a][b];
    match D {
        2 => Some(Array {
            name: "vorticity",
            components: 1,
            data: Data::F64(grad.iter().map(|g| at(g, 1, 0) - at(g, 0, 1)).collect()),
        }),
        3 => Some(Array {
            name: "vorticity",
            components: 3,
            data: Data::F64(
                grad.iter()
                    .flat_map(|g| {
                        [
                            at(g, 2, 1) - at(g, 1, 2),
                            at(g, 0, 2) - at(g, 2, 0),
                            at(g, 1, 0) - at(g, 0, 1),
                        ]
                    })
                    .collect(),
            ),
        }),
        _ => None,
    }
}

/// Writes `bytes` to `path` through `<path>.tmp` and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        f.write_all(bytes)?;
        f.flush()?;
    }
    std::fs::rename(&tmp, path)
}

/// Writes the fluid particles of `sim` to `path` as a `.vtu` file (via
/// `<path>.tmp` and a rename, so ParaView never opens a half-written file).
pub fn write_vtu<const D: usize>(path: &Path, sim: &Simulation<D>) -> std::io::Result<()> {
    let fluid: Vec<usize> = (0..sim.n_fluid()).collect();
    Piece {
        time: sim.time,
        gas: &sim.options.gas,
        cloud: &sim.cloud,
        geometry: sim.geometry(),
        states: &sim.states,
        indices: &fluid,
    }
    .write(path)
}

/// Writes a ParaView collection listing `(time, file)` pairs; the file names
/// are written as given, relative to the `.pvd` file's folder.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> std::io::Result<()> {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in entries {
        xml.push_str(&format!(
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"
        ));
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(path, xml.as_bytes())
}

/// Reads back the array `name` of a `.vtu` file as this module writes it
/// (raw binary appended data, a UInt64 byte count before each array): its
/// `type` attribute and its bytes, or `None` when the file has no such array
/// or is cut short. For tests and post-processing scripts.
pub fn read_array<'a>(file: &'a [u8], name: &str) -> Option<(&'a str, &'a [u8])> {
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = file.windows(marker.len()).position(|w| w == marker)?;
    let header = std::str::from_utf8(&file[..at]).ok()?;
    let start = at + file[at..].iter().position(|&b| b == b'_')? + 1;
    let tag = header
        .lines()
        .find(|l| l.contains(&format!("Name=\"{name}\"")))?;
    let attr = |key: &str| -> Option<&'a str> {
        let from = tag.find(&format!("{key}=\""))? + key.len() + 2;
        Some(&tag[from..from + tag[from..].find('"')?])
    };
    let offset: usize = attr("offset")?.parse().ok()?;
    let len_bytes: [u8; 8] = file
        .get(start + offset..start + offset + 8)?
        .try_into()
        .ok()?;
    let len = usize::try_from(u64::from_le_bytes(len_bytes)).ok()?;
    let data = file.get(start + offset + 8..start + offset + 8 + len)?;
    Some((attr("type")?, data))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cloud, Domain, IdealGas, Primitive, SchemeOptions, Transport};

    /// [`read_array`], which must find the array.
    fn read<'a>(file: &'a [u8], name: &str) -> (&'a str, &'a [u8]) {
        read_array(file, name).unwrap_or_else(|| panic!("no array {name}"))
    }

    fn f64s(bytes: &[u8]) -> Vec<f64> {
        bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    /// A solid-body rotation u = (-y, x) about the box centre has vorticity 2;
    /// the MLS gradient of the quadratic basis is exact for it away from the
    /// periodic seam, so the interior particles read back 2.
    #[test]
    fn written_fields_read_back() {
        let gas = IdealGas::default();
        let domain = Domain::periodic([0.0, 0.0], [1.0, 1.0]).unwrap();
        let cloud = Cloud::lattice(domain, [16, 16], 1.5).unwrap();
        let states: Vec<_> = cloud
            .x
            .iter()
            .map(|x| {
                gas.conservative(&Primitive {
                    rho: 1.0 + x[0],
                    u: [-(x[1] - 0.5), x[0] - 0.5],
                    p: 2.0,
                })
            })
            .collect();
        let sim =
            Simulation::new(cloud, states, SchemeOptions::default(), Transport::Eulerian).unwrap();
        let path = std::env::temp_dir().join(format!("sphmls-vtu-{}.vtu", std::process::id()));
        write_vtu(&path, &sim).unwrap();
        let file = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert!(file.ends_with(b"</VTKFile>\n"));

        let (ty, pts) = read(&file, "Points");
        assert_eq!(ty, "Float64");
        let pts = f64s(pts);
        assert_eq!(pts.len(), 3 * 256);
        let (_, rho) = read(&file, "density");
        let rho = f64s(rho);
        let (_, p) = read(&file, "pressure");
        let (_, vel) = read(&file, "velocity");
        let vel = f64s(vel);
        let (_, w) = read(&file, "vorticity");
        let w = f64s(w);
        for i in 0..256 {
            let x = sim.cloud.x[i];
            assert_eq!(
                [pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]],
                [x[0], x[1], 0.0]
            );
            assert!((rho[i] - (1.0 + x[0])).abs() < 1e-14);
            assert!((vel[3 * i + 1] - (x[0] - 0.5)).abs() < 1e-14);
            let interior = x.iter().all(|c| (0.2..0.8).contains(c));
            if interior {
                assert!((w[i] - 2.0).abs() < 1e-10, "vorticity {} at {x:?}", w[i]);
            }
        }
        assert!(f64s(p).iter().all(|&v| (v - 2.0).abs() < 1e-12));
        let (ty, nb) = read(&file, "neighbours");
        assert_eq!(ty, "Int32");
        let counts: Vec<i32> = nb
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(counts[0] as usize, sim.geometry().neighbours.count(0));
        assert!(counts.iter().all(|&c| c > 6));
        let (ty, types) = read(&file, "types");
        assert_eq!((ty, types.len()), ("UInt8", 256));
        assert!(types.iter().all(|&t| t == VTK_VERTEX));
        let (_, offsets) = read(&file, "offsets");
        assert_eq!(&offsets[offsets.len() - 8..], 256i64.to_le_bytes());
    }

    /// Writes `sim` to a temporary file and returns its bytes.
    fn written<const D: usize>(sim: &Simulation<D>, tag: &str) -> Vec<u8> {
        let path =
            std::env::temp_dir().join(format!("sphmls-vtu-{tag}-{}.vtu", std::process::id()));
        write_vtu(&path, sim).unwrap();
        let file = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        file
    }

    /// In 3D a solid-body rotation about z, u = (-(y - c), x - c, 0), has
    /// the vorticity (0, 0, 2): the curl is written with three components.
    #[test]
    fn three_dimensional_fields_read_back() {
        let gas = IdealGas::default();
        let domain = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
        let cloud = Cloud::lattice(domain, [10, 10, 10], 1.5).unwrap();
        let states: Vec<_> = cloud
            .x
            .iter()
            .map(|x| {
                gas.conservative(&Primitive {
                    rho: 1.0,
                    u: [-(x[1] - 0.5), x[0] - 0.5, 0.0],
                    p: 2.0 + x[2],
                })
            })
            .collect();
        let sim =
            Simulation::new(cloud, states, SchemeOptions::default(), Transport::Eulerian).unwrap();
        let file = written(&sim, "3d");
        let pts = f64s(read(&file, "Points").1);
        let p = f64s(read(&file, "pressure").1);
        let (_, w) = read(&file, "vorticity");
        let w = f64s(w);
        assert_eq!((pts.len(), w.len()), (3000, 3000));
        for (i, x) in sim.cloud.x.iter().enumerate() {
            assert_eq!(&pts[3 * i..3 * i + 3], x);
            assert!((p[i] - (2.0 + x[2])).abs() < 1e-12);
            if x[..2].iter().all(|c| (0.25..0.75).contains(c)) {
                let wi = &w[3 * i..3 * i + 3];
                assert!(
                    wi[0].abs() < 1e-10 && wi[1].abs() < 1e-10 && (wi[2] - 2.0).abs() < 1e-10,
                    "vorticity {wi:?} at {x:?}"
                );
            }
        }
    }

    /// With walls only the fluid particles are written, not their ghosts.
    #[test]
    fn ghosts_of_walls_are_not_written() {
        use crate::boundary::{Segment, Wall, WallKind};
        let gas = IdealGas::default();
        let domain = Domain::new([0.0, 0.0], [1.0, 1.0], [true, false]).unwrap();
        let cloud = Cloud::lattice(domain, [8, 8], 1.5).unwrap();
        let states: Vec<_> = cloud
            .x
            .iter()
            .map(|_| {
                gas.conservative(&Primitive {
                    rho: 1.0,
                    u: [0.5, 0.0],
                    p: 1.0,
                })
            })
            .collect();
        let walls = vec![
            Wall::new(
                WallKind::Slip,
                Segment::new([0.0, 0.0], [1.0, 0.0]).unwrap(),
            ),
            Wall::new(
                WallKind::Slip,
                Segment::new([1.0, 1.0], [0.0, 1.0]).unwrap(),
            ),
        ];
        let sim = Simulation::with_walls(
            cloud,
            states,
            SchemeOptions::default(),
            Transport::Eulerian,
            walls,
        )
        .unwrap();
        assert!(sim.cloud.len() > sim.n_fluid());
        let file = written(&sim, "walls");
        let text = String::from_utf8_lossy(&file);
        assert!(text.contains("NumberOfPoints=\"64\""));
        let pts = f64s(read(&file, "Points").1);
        assert_eq!(pts.len(), 3 * 64);
        assert!(pts.chunks(3).all(|p| (0.0..=1.0).contains(&p[1])));
        for name in [
            "density",
            "volume",
            "h",
            "pressure",
            "temperature",
            "vorticity",
        ] {
            assert_eq!(f64s(read(&file, name).1).len(), 64, "{name}");
        }
        assert_eq!(read(&file, "neighbours").1.len(), 4 * 64);
    }
}
