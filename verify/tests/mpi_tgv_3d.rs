//! Issue 25's acceptance: `verify run tgv-3d --size quick` under `mpiexec
//! -n 2` (feature `mpi`) exits 0 with the gate values of the single-process
//! run; and so does `hit`. Runs the binary both ways, each into its own output folder, reads
//! the gates of both `summary.csv` files, prints them side by side and
//! fails when a gate differs by more than 1e-12 of max(|value|, 1), or
//! either run fails a gate. The ranks' sums are reduced in another order
//! than the single process's, so the values agree to round-off, not bit
//! for bit: every gate is dimensionless (a ratio to Ek(0), a relative
//! drift, a ratio of losses), and those that are round-off themselves (the
//! drifts, about 1e-14) or differences of nearly equal samples (the rise
//! of Ek between samples) differ by far more than 1e-12 of their own size,
//! hence the bound below 1. The sampled statistics underneath (every
//! column of the time series but `-dEk/dt`, a difference of samples)
//! agree to 1e-12 of each column's largest value. Then a run on two ranks
//! with checkpoints and `.pvtu` output, stopped by Ctrl-C and resumed in
//! one process, ends with the single-process run's gates. Also checks that
//! a case that does not run on ranks is refused on two ranks in one line. Harness-free (one `main`, no test threads), as
//! sphmls's `tests/mpi.rs`; needs MPICH's `mpiexec`.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Output};

/// Ranks of the distributed run.
const RANKS: usize = 2;
/// The largest difference between the gate values of the two runs, relative
/// to the larger value (or to 1 below 1).
const TOLERANCE: f64 = 1e-12;

fn main() -> ExitCode {
    refusals();
    let hit = same_gates_on_ranks("hit");
    let one = run_case("tgv-3d", "one", false);
    let two = run_case("tgv-3d", "two", true);
    assert_eq!(
        two.stdout.matches("total: 1 case(s)").count(),
        1,
        "only rank 0 prints"
    );
    let says_ranks = |run: &Run| {
        let report = std::fs::read_to_string(run.dir.join("tgv-3d/report.md")).expect("the report");
        report.contains(&format!("Ran on {RANKS} MPI ranks"))
    };
    assert!(
        says_ranks(&two) && !says_ranks(&one),
        "the report says it ran on ranks"
    );
    let (a, b) = (gates(&one.dir, "tgv-3d"), gates(&two.dir, "tgv-3d"));
    let series = same_time_series(&one.dir, &two.dir, "tgv-3d");
    let agree = side_by_side(&a, &b, &format!("{RANKS} ranks"));
    let resumed = stopped_on_ranks_resumed_alone(&one);
    let _ = std::fs::remove_dir_all(&one.dir);
    let _ = std::fs::remove_dir_all(&two.dir);
    if agree && series && resumed && hit {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// A finished run of the binary: its output folder and stdout.
struct Run {
    dir: PathBuf,
    stdout: String,
}

/// Whether `case` at the quick size gives the same gates and time series
/// on [`RANKS`] ranks as in one process (printed side by side).
fn same_gates_on_ranks(case: &str) -> bool {
    let one = run_case(case, &format!("{case}-one"), false);
    let two = run_case(case, &format!("{case}-two"), true);
    let series = same_time_series(&one.dir, &two.dir, case);
    let agree = side_by_side(
        &gates(&one.dir, case),
        &gates(&two.dir, case),
        &format!("{RANKS} ranks"),
    );
    let _ = std::fs::remove_dir_all(&one.dir);
    let _ = std::fs::remove_dir_all(&two.dir);
    series && agree
}

/// `verify run <case> --size quick` into a fresh folder named by `tag`, on
/// [`RANKS`] ranks when `ranks`; asserts it exits 0.
fn run_case(case: &str, tag: &str, ranks: bool) -> Run {
    let dir = fresh_dir(tag);
    let mut args = common_args(&dir);
    args.extend(["run", case, "--size", "quick"].map(String::from));
    let output = verify(&args, ranks);
    let stdout = String::from_utf8_lossy(&output.stdout).to_string();
    assert!(
        output.status.success(),
        "verify {} on {} rank(s): {:?}\nstdout:\n{stdout}\nstderr:\n{}",
        args.join(" "),
        if ranks { RANKS } else { 1 },
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    Run { dir, stdout }
}

/// A fresh output folder of this test named by `tag`.
fn fresh_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("verify-mpi-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The arguments before the command: the output folder `dir`, the
/// reference curves where they are, one thread.
fn common_args(dir: &Path) -> Vec<String> {
    let mut args = vec!["--out".into(), dir.display().to_string()];
    if let Some(reference) = reference_dir() {
        args.extend(["--reference-dir".into(), reference.display().to_string()]);
    }
    args.extend(["--threads", "1"].map(String::from));
    args
}

/// The binary with `args`, under `mpiexec -n RANKS` when `ranks`.
fn verify(args: &[String], ranks: bool) -> Output {
    let exe = env!("CARGO_BIN_EXE_verify");
    let mut command = if ranks {
        let mut c = Command::new("mpiexec");
        c.args(["-n", &RANKS.to_string(), exe]);
        c
    } else {
        Command::new(exe)
    };
    command
        .args(args)
        .output()
        .expect("starting verify (mpiexec needs MPICH: Debian's mpich)")
}

/// The public reference curves beside the checkout (`../shared/reference`
/// of the workspace), where they are.
fn reference_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/reference");
    dir.is_dir().then_some(dir)
}

/// The column of the time series that is no sample but the difference
/// of two, cancelling most of their digits.
const DIFFERENCED: &str = "minus_dEk_dt";

/// Whether the time series the two runs wrote under `one` and `two` (each
/// run's `timeseries-*.csv`, but [`DIFFERENCED`]) agree to [`TOLERANCE`]
/// of each column's largest value; prints the largest difference of each file.
fn same_time_series(one: &Path, two: &Path, case: &str) -> bool {
    let mut names: Vec<PathBuf> = std::fs::read_dir(one.join(case))
        .expect("the case folder")
        .filter_map(|e| Some(e.ok()?.path()))
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("timeseries-"))
        })
        .collect();
    names.sort();
    let mut ok = !names.is_empty();
    for path in &names {
        let name = path.file_name().expect("a file name");
        let (a, b) = (table(path), table(&two.join(case).join(name)));
        let worst = worst_difference(&a, &b);
        ok &= worst <= TOLERANCE;
        println!(
            "{}: largest difference / column's largest value {worst:.1e}",
            name.to_string_lossy()
        );
    }
    ok
}

/// The numbers of a time series, row by row, without [`DIFFERENCED`].
fn table(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).expect("a time series");
    let mut lines = text.lines();
    let header = lines.next().expect("a header");
    let kept: Vec<bool> = header.split(',').map(|h| h != DIFFERENCED).collect();
    lines
        .map(|line| {
            line.split(',')
                .zip(&kept)
                .filter(|(_, &k)| k)
                .map(|(x, _)| x.parse().expect("a number"))
                .collect()
        })
        .collect()
}

/// The largest difference between two tables of the same shape, each
/// column's relative to its largest value (infinite if the shapes differ).
fn worst_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    if a.len() != b.len() || a.iter().zip(b).any(|(x, y)| x.len() != y.len()) {
        return f64::INFINITY;
    }
    let columns = a.first().map_or(0, Vec::len);
    (0..columns)
        .map(|c| {
            let scale = a.iter().chain(b).fold(0.0f64, |m, row| m.max(row[c].abs()));
            let diff = a
                .iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x[c] - y[c]).abs()));
            if scale > 0.0 {
                diff / scale
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

/// A gate of `summary.csv`: name, measured value, status.
type GateRow = (String, f64, String);

/// The gates in the `summary.csv` of the folder of `case` under `dir`.
fn gates(dir: &Path, case: &str) -> Vec<GateRow> {
    let path = dir.join(case).join("summary.csv");
    let text = std::fs::read_to_string(&path).expect("summary.csv written");
    let mut lines = text.lines();
    let header = fields(lines.next().expect("a header"));
    let column = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (gate, measured, status) = (column("gate"), column("measured"), column("status"));
    lines
        .map(|line| {
            let f = fields(line);
            let value = f[measured].parse().expect("a measured value");
            (f[gate].clone(), value, f[status].clone())
        })
        .collect()
}

/// The fields of a CSV line, double-quoted ones unquoted.
fn fields(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(std::mem::take(&mut field)),
            c => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// Prints the gates of one rank (`a`) and of another run (`b`, titled
/// `b_title`) side by side with their relative difference; whether they
/// are the same gates, all passed, and agree to [`TOLERANCE`].
fn side_by_side(a: &[GateRow], b: &[GateRow], b_title: &str) -> bool {
    let mut ok = !a.is_empty() && a.len() == b.len();
    println!(
        "{:<112} {:>22} {:>22} {:>10}",
        "gate (quick size)", "1 rank", b_title, "rel. diff"
    );
    for ((name, x, status_x), (other, y, status_y)) in a.iter().zip(b) {
        let scale = x.abs().max(y.abs());
        let relative = if scale > 0.0 {
            (x - y).abs() / scale
        } else {
            0.0
        };
        let agrees = (x - y).abs() <= TOLERANCE * scale.max(1.0);
        let passed = status_x == "PASS" && status_y == "PASS";
        ok &= name == other && agrees && passed;
        println!(
            "{name:<112} {x:>22.15e} {y:>22.15e} {relative:>10.1e}{}",
            match (agrees, passed) {
                (true, true) => "",
                (false, _) => "  DIFFERS",
                (_, false) => "  FAILED",
            }
        );
    }
    println!(
        "{} gates; values agree to {TOLERANCE:e} of max(|value|, 1): {}",
        a.len(),
        if ok { "yes" } else { "NO" }
    );
    ok
}

/// A case that does not run on ranks is refused on [`RANKS`] ranks with
/// one line on stderr and the usage exit code.
fn refusals() {
    let args: Vec<String> = ["run", "vortex", "--size", "quick"]
        .map(String::from)
        .to_vec();
    let expected =
        "case vortex does not run on several ranks (only tgv-3d, hit do); run it without mpiexec";
    let output = verify(&args, true);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: one line on stderr: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert!(lines[0].contains(expected), "{args:?}: {stderr}");
    println!("refused on {RANKS} ranks: {}", lines[0]);
}

/// The flags of the interrupted and resumed runs: checkpoints and ParaView
/// output every sample of the quick size.
const EVERY: [&str; 4] = ["--checkpoint-every", "0.025", "--output-every", "0.025"];

/// The tgv-3d run of [`run_case`] on [`RANKS`] ranks with checkpoints and ParaView
/// output, stopped by a Ctrl-C (SIGINT to `mpiexec`, which passes it to
/// every rank) at its third step, then resumed from its checkpoint in one
/// process: whether the resumed run's gates are those of the uninterrupted
/// single-process run `one` (to [`TOLERANCE`]), the ranks wrote each
/// output as a `.pvtu` index with a piece per rank, and the resumed run's
/// `.pvd` lists those and its own `.vtu` files.
fn stopped_on_ranks_resumed_alone(one: &Run) -> bool {
    use std::io::{BufRead, BufReader};
    let stopped = fresh_dir("stopped");
    let mut args = common_args(&stopped);
    args.push("-v".into());
    args.extend(["run", "tgv-3d", "--size", "quick"].map(String::from));
    args.extend(EVERY.map(String::from));
    let mut child = Command::new("mpiexec")
        .args(["-n", &RANKS.to_string(), env!("CARGO_BIN_EXE_verify")])
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("starting mpiexec (MPICH)");
    let stdout = child.stdout.take().expect("piped stdout");
    let mut sent = false;
    for line in BufReader::new(stdout).lines() {
        let line = line.expect("a line of stdout");
        if !sent && line.contains(" step 3 t = ") {
            let status = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status()
                .expect("kill");
            assert!(status.success());
            sent = true;
        }
    }
    // MPICH's mpiexec may exit 0 after passing the signal on while the
    // ranks exit 130 and 1: the stop shows in the checkpoints instead, one
    // run's alone (a run to the end leaves one for each of its runs).
    let status = child.wait().expect("mpiexec ends");
    let vtu = stopped.join("tgv-3d/vtu");
    let stem = first_stem(&vtu);
    let checkpoints: Vec<_> = std::fs::read_dir(stopped.join("tgv-3d/checkpoints"))
        .expect("the checkpoints of the stopped run")
        .filter_map(|e| Some(e.ok()?.file_name().to_string_lossy().into_owned()))
        .collect();
    assert!(
        sent && checkpoints == [format!("{stem}.ckpt")],
        "stopped by Ctrl-C in {stem} (mpiexec: {status:?}), checkpoints {checkpoints:?}"
    );
    let index = vtu.join(&stem).join(format!("{stem}-00000.pvtu"));
    let pieces = (0..RANKS).all(|r| {
        vtu.join(&stem)
            .join(format!("{stem}-00000_{r}.vtu"))
            .is_file()
    });
    let pvtu = index.is_file() && pieces;
    println!(
        "{RANKS} ranks stopped by Ctrl-C after step 3 of {stem}: {} (a .pvtu index and {RANKS} pieces)",
        if pvtu { "wrote" } else { "did NOT write" }
    );

    let resumed = fresh_dir("resumed");
    let mut args = common_args(&resumed);
    args.extend(["run", "tgv-3d", "--size", "quick"].map(String::from));
    args.extend(EVERY.map(String::from));
    args.extend(["--resume".into(), stopped.display().to_string()]);
    let output = verify(&args, false);
    assert!(
        output.status.success(),
        "resumed in one process: {output:?}"
    );
    let pvd = std::fs::read_to_string(resumed.join(format!("tgv-3d/vtu/{stem}.pvd")))
        .expect("the resumed run's .pvd");
    let both = pvd.contains(".pvtu\"") && pvd.contains(".vtu\"");
    println!(
        "resumed in one process: the .pvd lists the ranks' .pvtu and its own .vtu files: {}",
        if both { "yes" } else { "NO" }
    );
    let title = format!("{RANKS} ranks, resumed on 1");
    let same = side_by_side(
        &gates(&one.dir, "tgv-3d"),
        &gates(&resumed, "tgv-3d"),
        &title,
    );
    let _ = std::fs::remove_dir_all(&stopped);
    let _ = std::fs::remove_dir_all(&resumed);
    pvtu && both && same
}

/// The stem of the first run under a `vtu/` folder (its `.pvd` file's).
fn first_stem(vtu: &Path) -> String {
    let mut stems: Vec<String> = std::fs::read_dir(vtu)
        .expect("the vtu folder")
        .filter_map(|e| {
            let name = e.ok()?.file_name().to_string_lossy().into_owned();
            Some(name.strip_suffix(".pvd")?.to_string())
        })
        .collect();
    stems.sort();
    assert_eq!(
        stems.len(),
        1,
        "one run started before the Ctrl-C: {stems:?}"
    );
    stems.remove(0)
}
