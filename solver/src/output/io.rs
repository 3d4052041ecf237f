//! Plain output of particle states, so a failed run leaves its last good
//! state on disk.

use crate::cloud::Cloud;
use crate::physics::{IdealGas, State};
use std::io::Write;
use std::path::Path;

/// Writes one row per particle: position, volume, h, density, velocity,
/// pressure, temperature. The file is written to `<path>.tmp` and renamed,
/// so a reader never sees a half-written file.
pub fn write_particles_csv<const D: usize>(
    path: &Path,
    cloud: &Cloud<D>,
    states: &[State<D>],
    gas: &IdealGas,
) -> std::io::Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        let axes = ["x", "y", "z"];
        let vel = ["u", "v", "w"];
        let mut header: Vec<String> = axes[..D].iter().map(|s| s.to_string()).collect();
        header.extend(["volume", "h", "rho"].map(String::from));
        header.extend(vel[..D].iter().map(|s| s.to_string()));
        header.extend(["p", "T"].map(String::from));
        writeln!(f, "{}", header.join(","))?;
        for (i, u) in states.iter().enumerate() {
            let prim = gas.primitive(u);
            let mut row: Vec<String> = cloud.x[i].iter().map(|v| format!("{v:.17e}")).collect();
            row.push(format!("{:.17e}", cloud.volume[i]));
            row.push(format!("{:.17e}", cloud.h[i]));
            row.push(format!("{:.17e}", prim.rho));
            row.extend(prim.u.iter().map(|v| format!("{v:.17e}")));
            row.push(format!("{:.17e}", prim.p));
            row.push(format!("{:.17e}", gas.temperature(&prim)));
            writeln!(f, "{}", row.join(","))?;
        }
        f.flush()?;
    }
    std::fs::rename(tmp, path)
}
