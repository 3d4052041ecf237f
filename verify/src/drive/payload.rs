//! What the harness stores in a checkpoint beside the solver's state: the
//! driver's record of the run and the case's named series, in the solver
//! checkpoint's extra data ([`sphmls::checkpoint::Checkpoint::extra`]), with
//! a version of its own, so the solver's format version stays put when only
//! the harness's data change.
//!
//! Layout (f64 values): minus [`HARNESS_PAYLOAD_VERSION`], the wall seconds,
//! the next output and checkpoint times, the output count and times, the
//! series count, then per series its name (length, then one value per byte)
//! and its values (count, then the values). Version 1 had no version marker:
//! it began with the (non-negative) wall seconds and ended with the case's
//! values by position; it is refused.

use std::path::Path;

use anyhow::{bail, Result};

/// Version of the harness payload this build writes and reads.
pub const HARNESS_PAYLOAD_VERSION: u32 = 2;

/// The case's data a checkpoint carries across a restart: named series of
/// numbers (a time series, say), read back by name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CaseData {
    series: Vec<(String, Vec<f64>)>,
}

impl CaseData {
    /// No series.
    pub fn new() -> Self {
        Self::default()
    }

    /// `self` with the series `name` set to `values` (replacing one of that name).
    pub fn with(mut self, name: &str, values: impl IntoIterator<Item = f64>) -> Self {
        let values = values.into_iter().collect();
        match self.series.iter_mut().find(|(n, _)| n == name) {
            Some((_, v)) => *v = values,
            None => self.series.push((name.to_string(), values)),
        }
        self
    }

    /// `self` with the series `name` holding `rows` of `N` values each, row after row.
    pub fn with_rows<const N: usize>(
        self,
        name: &str,
        rows: impl IntoIterator<Item = [f64; N]>,
    ) -> Self {
        self.with(name, rows.into_iter().flatten())
    }

    /// The series `name`, if there is one.
    pub fn series(&self, name: &str) -> Option<&[f64]> {
        self.series
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The single value of the series `name`; `None` if it is missing or not one value.
    pub fn value(&self, name: &str) -> Option<f64> {
        match self.series(name)? {
            [v] => Some(*v),
            _ => None,
        }
    }

    /// The series `name` as rows of `N` values; `None` if it is missing or
    /// its length is not a multiple of `N`.
    pub fn rows<const N: usize>(&self, name: &str) -> Option<Vec<[f64; N]>> {
        let values = self.series(name)?;
        values.len().is_multiple_of(N).then(|| {
            values
                .chunks_exact(N)
                .map(|c| c.try_into().expect("chunks of N"))
                .collect()
        })
    }
}

/// The harness payload of one checkpoint.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Payload {
    /// Wall seconds spent on the run so far, over every process.
    pub wall_seconds: f64,
    /// Simulated time of the next ParaView output.
    pub next_output: f64,
    /// Simulated time of the next checkpoint.
    pub next_checkpoint: f64,
    /// Simulated times of the outputs written so far.
    pub output_times: Vec<f64>,
    /// The case's data.
    pub case: CaseData,
}

impl Payload {
    /// As the extra data of a solver checkpoint (see the module's layout).
    pub fn encode(&self) -> Vec<f64> {
        let mut data = vec![
            -f64::from(HARNESS_PAYLOAD_VERSION),
            self.wall_seconds,
            self.next_output,
            self.next_checkpoint,
            self.output_times.len() as f64,
        ];
        data.extend(&self.output_times);
        data.push(self.case.series.len() as f64);
        for (name, values) in &self.case.series {
            data.push(name.len() as f64);
            data.extend(name.bytes().map(f64::from));
            data.push(values.len() as f64);
            data.extend(values);
        }
        data
    }

    /// The inverse of [`Payload::encode`] for the extra data of the
    /// checkpoint `path`; an error names the file and, for another payload
    /// version, both versions.
    pub fn decode(data: &[f64], path: &Path) -> Result<Self> {
        let version = match data.first() {
            Some(&v) if v < 0.0 => -v,
            Some(_) => 1.0,
            None => bail!(
                "checkpoint {} lacks the harness's run record",
                path.display()
            ),
        };
        if version != f64::from(HARNESS_PAYLOAD_VERSION) {
            bail!(
                "checkpoint {} holds harness payload version {version}, this build reads version \
                 {HARNESS_PAYLOAD_VERSION}: run without --resume to start afresh",
                path.display()
            );
        }
        Self::fields(&data[1..]).ok_or_else(|| {
            anyhow::anyhow!(
                "checkpoint {}: the harness's run record is damaged",
                path.display()
            )
        })
    }

    /// The fields after the version marker; `None` if `data` does not have their layout.
    fn fields(data: &[f64]) -> Option<Self> {
        let mut r = Reader(data);
        let (wall_seconds, next_output, next_checkpoint) = (r.value()?, r.value()?, r.value()?);
        let output_times = r.list()?;
        let mut case = CaseData::new();
        for _ in 0..r.count()? {
            let name = r.list()?;
            let name = name
                .iter()
                .map(|&b| (0.0..=255.0).contains(&b).then_some(b as u8))
                .collect::<Option<Vec<u8>>>()?;
            case.series.push((String::from_utf8(name).ok()?, r.list()?));
        }
        r.0.is_empty().then_some(Payload {
            wall_seconds,
            next_output,
            next_checkpoint,
            output_times,
            case,
        })
    }
}

/// Reads a payload's values from the front.
struct Reader<'a>(&'a [f64]);

impl Reader<'_> {
    fn value(&mut self) -> Option<f64> {
        let (&v, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(v)
    }

    /// A count: a whole number no larger than the values left.
    fn count(&mut self) -> Option<usize> {
        let c = self.value()?;
        (c >= 0.0 && c.fract() == 0.0 && c <= self.0.len() as f64).then_some(c as usize)
    }

    /// A count, then that many values.
    fn list(&mut self) -> Option<Vec<f64>> {
        let n = self.count()?;
        let (values, rest) = self.0.split_at(n);
        self.0 = rest;
        Some(values.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn payload() -> Payload {
        Payload {
            wall_seconds: 12.5,
            next_output: 2.0,
            next_checkpoint: f64::INFINITY,
            output_times: vec![0.0, 1.0],
            case: CaseData::new()
                .with("k", [3.0])
                .with_rows("samples", [[0.0, 1.0], [0.5, 0.25]])
                .with("empty", []),
        }
    }

    #[test]
    fn a_payload_survives_encoding() {
        let p = payload();
        let back = Payload::decode(&p.encode(), Path::new("x.ckpt")).unwrap();
        assert_eq!(back, p);
        assert_eq!(back.case.value("k"), Some(3.0));
        assert_eq!(back.case.rows::<2>("samples").unwrap()[1], [0.5, 0.25]);
        assert_eq!(back.case.rows::<3>("samples"), None);
        assert_eq!(back.case.series("empty"), Some(&[][..]));
        assert_eq!(back.case.value("missing"), None);
    }

    #[test]
    fn damaged_and_old_payloads_are_refused_naming_the_file() {
        let data = payload().encode();
        let path = Path::new("runs/x.ckpt");
        for cut in [1, 4, data.len() - 1] {
            let e = Payload::decode(&data[..cut], path).unwrap_err().to_string();
            assert_eq!(
                e,
                "checkpoint runs/x.ckpt: the harness's run record is damaged"
            );
        }
        let mut longer = data.clone();
        longer.push(0.0);
        assert!(Payload::decode(&longer, path).is_err());
        // Version 1: the wall seconds first, no marker.
        let e = Payload::decode(&[3.0, 0.0, 1.0, 0.0], path)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "checkpoint runs/x.ckpt holds harness payload version 1, this build reads version 2: \
             run without --resume to start afresh"
        );
        assert!(Payload::decode(&[], path).is_err());
    }
}
