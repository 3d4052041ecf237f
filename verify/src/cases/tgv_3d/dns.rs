//! The 512³ spectral DNS of the Re = 1600 vortex: the typed scalars of
//! `reference-data/` and the time series of the reference directory.

use crate::harness::Context;
use anyhow::{bail, Context as _};

/// Typed DNS values (peak dissipation, Ek(9), Ek(10)), with their citation.
const DNS_VALUES: &str = include_str!("../../../../reference-data/tgv3d-re1600-dns.csv");
/// The DNS time series under the reference directory.
pub const DNS_FILE: &str = "tgv_re1600_spectral/spectral_Re1600_512.gdiag";

/// The typed DNS scalars.
pub struct DnsValues {
    pub peak_time: f64,
    pub peak: f64,
    pub ek9: f64,
    pub ek10: f64,
}

pub fn values() -> anyhow::Result<DnsValues> {
    let mut peak = None;
    let mut ek = (f64::NAN, f64::NAN);
    for line in DNS_VALUES.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let [quantity, time, value] = f[..] else {
            bail!("reference-data/tgv3d-re1600-dns.csv: bad line `{line}`");
        };
        let (t, v): (f64, f64) = (time.parse()?, value.parse()?);
        match quantity {
            "peak dissipation -dEk/dt" => peak = Some((t, v)),
            "kinetic energy" if t == 9.0 => ek.0 = v,
            "kinetic energy" if t == 10.0 => ek.1 = v,
            _ => bail!("reference-data/tgv3d-re1600-dns.csv: unknown quantity `{quantity}`"),
        }
    }
    let (t, v) = peak.context("reference-data/tgv3d-re1600-dns.csv has no peak dissipation")?;
    Ok(DnsValues {
        peak_time: t,
        peak: v,
        ek9: ek.0,
        ek10: ek.1,
    })
}

/// The DNS time series `(t, Ek, -dEk/dt, enstrophy)`, if the reference
/// directory has it.
pub fn series(ctx: &Context) -> anyhow::Result<Option<Vec<[f64; 4]>>> {
    let Some(dir) = &ctx.reference_dir else {
        return Ok(None);
    };
    let path = dir.join(DNS_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows = Vec::new();
    for (k, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty())
    {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .with_context(|| format!("{}: bad line `{line}`", path.display()))?;
        if v.iter().any(|x| !x.is_finite()) {
            bail!(
                "{}: line {}: a value is not finite in `{line}`",
                path.display(),
                k + 1
            );
        }
        let [t, e, d, z] = v[..] else {
            bail!("{}: expected 4 columns in `{line}`", path.display());
        };
        rows.push([t, e, d, z]);
    }
    Ok(Some(rows))
}
