//! Particle clouds read from files: a CSV of positions and volumes (columns
//! `x,volume`, `x,y,volume` or `x,y,z,volume` with that header; `#` lines
//! and blank lines are skipped), or a `.vtu` file of [`sphmls::vtu`] (its
//! `Points` and `volume` arrays). Every value is checked before any work:
//! an error names the file, the line and the field.

use anyhow::{anyhow, bail, Context as _, Result};
use sphmls::{Cloud, Point};
use std::fmt::Write as _;
use std::path::Path;

/// Positions and volumes of a cloud read from a file.
pub type Particles<const D: usize> = (Vec<Point<D>>, Vec<f64>);

/// The column names of a `D`-dimensional cloud file.
fn columns<const D: usize>() -> Vec<&'static str> {
    let mut names = ["x", "y", "z"][..D].to_vec();
    names.push("volume");
    names
}

/// Reads a cloud file: `.vtu` by its extension, CSV otherwise.
pub fn read_cloud<const D: usize>(path: &Path) -> Result<Particles<D>> {
    let particles = match path.extension().and_then(|e| e.to_str()) {
        Some("vtu") => read_vtu(path)?,
        _ => read_csv(path)?,
    };
    if particles.0.is_empty() {
        bail!("{}: the file holds no particles", path.display());
    }
    Ok(particles)
}

/// Reads a CSV cloud file (see the module notes).
pub fn read_csv<const D: usize>(path: &Path) -> Result<Particles<D>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the cloud file {}", path.display()))?;
    parse_csv(&text).map_err(|e| anyhow!("{}:{e}", path.display()))
}

/// Parses the text of a CSV cloud file; errors start with the line number.
fn parse_csv<const D: usize>(text: &str) -> Result<Particles<D>> {
    let names = columns::<D>();
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let header = lines
        .next()
        .map_or(Vec::new(), |(_, l)| l.split(',').map(str::trim).collect());
    if header != names {
        bail!(
            " expected the header `{}`, found `{}`",
            names.join(","),
            header.join(",")
        );
    }
    let (mut x, mut volume) = (Vec::new(), Vec::new());
    for (line, text) in lines {
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            bail!(
                "{line}: expected {} columns ({}), found {}",
                names.len(),
                names.join(", "),
                fields.len()
            );
        }
        let values = fields
            .iter()
            .zip(&names)
            .map(|(field, name)| value(field, name).map_err(|e| anyhow!("{line}: {e}")))
            .collect::<Result<Vec<f64>>>()?;
        x.push(std::array::from_fn(|d| values[d]));
        volume.push(values[D]);
    }
    Ok((x, volume))
}

/// One field of a CSV line, checked by [`check`].
fn value(field: &str, name: &str) -> Result<f64> {
    let v: f64 = field
        .parse()
        .map_err(|_| anyhow!("field `{name}` is not a number: `{field}`"))?;
    check(v, name)?;
    Ok(v)
}

/// A value of the column `name`: finite, and positive for the volume.
fn check(v: f64, name: &str) -> Result<()> {
    if !v.is_finite() {
        bail!("field `{name}` is not finite: {v}");
    }
    if name == "volume" && v <= 0.0 {
        bail!("field `volume` must be positive, found {v}");
    }
    Ok(())
}

/// Writes positions and volumes as a CSV cloud file that [`read_csv`] reads
/// back exactly, after the `#` comment lines of `comment`.
pub fn write_csv<const D: usize>(path: &Path, cloud: &Cloud<D>, comment: &str) -> Result<()> {
    let mut text: String = comment.lines().map(|l| format!("# {l}\n")).collect();
    text.push_str(&columns::<D>().join(","));
    text.push('\n');
    for (x, v) in cloud.x.iter().zip(&cloud.volume) {
        for c in x {
            write!(text, "{c:?},")?;
        }
        writeln!(text, "{v:?}")?;
    }
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Reads the `Points` and `volume` arrays of a `.vtu` file written by
/// [`sphmls::vtu::write_vtu`]; the particles must lie in the first `D` axes.
pub fn read_vtu<const D: usize>(path: &Path) -> Result<Particles<D>> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("reading the cloud file {}", path.display()))?;
    let array = |name: &str| -> Result<Vec<f64>> {
        match sphmls::vtu::read_array(&bytes, name) {
            Some(("Float64", data)) => Ok(data
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default()))
                .collect()),
            _ => bail!(
                "{}: no Float64 array `{name}` in the appended data",
                path.display()
            ),
        }
    };
    let (points, volume) = (array("Points")?, array("volume")?);
    if points.len() != 3 * volume.len() {
        bail!(
            "{}: {} points but {} volumes",
            path.display(),
            points.len() / 3,
            volume.len()
        );
    }
    let names = columns::<D>();
    for (i, p) in points.chunks_exact(3).enumerate() {
        let fields = p.iter().take(D).chain(std::iter::once(&volume[i]));
        for (v, name) in fields.zip(&names) {
            check(*v, name).map_err(|e| anyhow!("{}: point {i}: {e}", path.display()))?;
        }
        if p[D..].iter().any(|&c| c != 0.0) {
            bail!(
                "{}: point {i} {p:?} lies outside the first {D} axes",
                path.display()
            );
        }
    }
    let x = points
        .chunks_exact(3)
        .map(|p| std::array::from_fn(|d| p[d]))
        .collect();
    Ok((x, volume))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sphmls::Domain;

    fn error(text: &str) -> String {
        parse_csv::<2>(text).unwrap_err().to_string()
    }

    #[test]
    fn csv_errors_name_the_line_and_the_field() {
        assert_eq!(
            error("x,y\n0,0\n"),
            " expected the header `x,y,volume`, found `x,y`"
        );
        assert_eq!(error(""), " expected the header `x,y,volume`, found ``");
        let head = "# a comment\nx,y,volume\n\n";
        assert_eq!(
            error(&format!("{head}0,0,1\n1,2\n")),
            "5: expected 3 columns (x, y, volume), found 2"
        );
        assert_eq!(
            error(&format!("{head}0,NaN,1\n")),
            "4: field `y` is not finite: NaN"
        );
        assert_eq!(
            error(&format!("{head}0,a,1\n")),
            "4: field `y` is not a number: `a`"
        );
        assert_eq!(
            error(&format!("{head}0,0,0\n")),
            "4: field `volume` must be positive, found 0"
        );
        assert_eq!(
            error(&format!("{head}0,0,-1e-3\n")),
            "4: field `volume` must be positive, found -0.001"
        );
        let (x, v) = parse_csv::<2>(&format!("{head} 0.5 , 1 , 2e-2\n")).unwrap();
        assert_eq!((x, v), (vec![[0.5, 1.0]], vec![0.02]));
    }

    #[test]
    fn a_cloud_reads_back_exactly_from_csv_and_from_vtu() -> Result<()> {
        let dir = std::env::temp_dir().join(format!("sphmls-cloud-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        let domain = Domain::periodic([0.0, 0.0], [1.0, 2.0])?;
        let cloud = Cloud::jittered(domain, [12, 16], 1.5, 0.4, 7)?;
        let csv = dir.join("cloud.csv");
        write_csv(&csv, &cloud, "a test cloud\nline two")?;
        assert_eq!(
            read_cloud::<2>(&csv)?,
            (cloud.x.clone(), cloud.volume.clone())
        );
        let states = vec![
            sphmls::IdealGas::default().conservative(&sphmls::Primitive {
                rho: 1.0,
                u: [0.0; 2],
                p: 1.0
            });
            cloud.len()
        ];
        let sim = sphmls::Simulation::new(
            cloud.clone(),
            states,
            Default::default(),
            sphmls::Transport::Eulerian,
        )?;
        let vtu = dir.join("cloud.vtu");
        sphmls::vtu::write_vtu(&vtu, &sim)?;
        assert_eq!(read_cloud::<2>(&vtu)?, (cloud.x, cloud.volume));
        let missing = read_cloud::<2>(&dir.join("none.csv")).unwrap_err();
        assert!(format!("{missing:#}").contains("none.csv"));
        std::fs::write(&csv, "x,y,volume\n")?;
        assert!(read_cloud::<2>(&csv)
            .unwrap_err()
            .to_string()
            .ends_with("cloud.csv: the file holds no particles"));
        std::fs::remove_dir_all(&dir)?;
        Ok(())
    }
}
