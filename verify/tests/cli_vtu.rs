//! ParaView output (`--output-every`) of every case with a time loop: `.vtu`
//! files and a `.pvd` index whose fields read back.

mod common;

use common::*;

/// The raw bytes of the array `name` of a `.vtu` file, with its type.
fn vtu_array<'a>(file: &'a [u8], name: &str) -> (&'a str, &'a [u8]) {
    sphmls::vtu::read_array(file, name).unwrap_or_else(|| panic!("no array {name}"))
}

/// The Float64 array `name` of a `.vtu` file.
fn vtu_f64(file: &[u8], name: &str) -> Vec<f64> {
    let (ty, data) = vtu_array(file, name);
    assert_eq!(ty, "Float64", "{name}");
    data.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Runs `verify --out OUT -q ARGS --output-every EVERY` and returns the
/// `.vtu` files of run `stem`, in time order, as listed by its `.pvd`.
fn vtu_outputs(out: &std::path::Path, args: &[&str], every: &str, stem: &str) -> Vec<Vec<u8>> {
    let mut all = vec!["--out", out.to_str().unwrap(), "-q", "--threads", "1"];
    all.extend(args);
    all.extend(["--output-every", every]);
    let output = verify_raw(&all);
    assert!(output.status.success(), "{output:?}");
    let case = args[args.iter().position(|a| *a == "run").unwrap() + 1];
    let vtu = out.join(case).join("vtu");
    let pvd = std::fs::read_to_string(vtu.join(format!("{stem}.pvd"))).expect("pvd index");
    pvd.lines()
        .filter_map(|l| l.split("file=\"").nth(1)?.split('"').next())
        .map(|file| std::fs::read(vtu.join(file)).expect("vtu file"))
        .collect()
}

#[test]
fn output_every_writes_vtu_files_and_a_pvd_index() {
    let out = fresh_out("vtu");
    let mut args = vec!["--out", out.to_str().unwrap(), "-q"];
    args.extend(SMALL_VORTEX);
    args.extend([
        "--set",
        "t_end=0.1",
        "--set",
        "ale=eulerian",
        "--output-every",
        "0.05",
    ]);
    let output = verify_raw(&args);
    assert!(output.status.success(), "{output:?}");
    let vtu = out.join("vortex/vtu");
    let pvd = std::fs::read_to_string(vtu.join("convected-eulerian-symmetric-16.pvd"))
        .expect("pvd index");
    let files: Vec<&str> = pvd
        .lines()
        .filter_map(|l| l.split("file=\"").nth(1)?.split('"').next())
        .collect();
    // t = 0, the first step past 0.05 and t = 0.1, the end (dt is about 0.067).
    assert_eq!(files.len(), 3, "{pvd}");
    for file in &files {
        let bytes = std::fs::read(vtu.join(file)).expect("vtu file");
        assert!(bytes.starts_with(b"<?xml"), "{file}");
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("NumberOfPoints=\"256\""), "{file}");
        assert!(text.contains("Name=\"vorticity\""), "{file}");
    }
    assert!(pvd.contains("timestep=\"0e0\""), "{pvd}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The walls write only their fluid particles, whose state at t = 0 is the
/// start-up state: at rest, rho = 1, p = 1 / (gamma M²).
#[test]
fn walls_output_every_writes_fluid_particles_that_read_back() {
    let out = fresh_out("walls-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "walls",
        "--set",
        "n=8",
        "--set",
        "mach=0.1",
        "--set",
        "riemann=rusanov",
    ];
    let files = vtu_outputs(&out, &args, "0.25", "couette-rusanov-8");
    // t = 0, the first steps past 0.25 and t = 0.5, the end.
    assert_eq!(files.len(), 3);
    let first = &files[0];
    let points = vtu_f64(first, "Points");
    assert_eq!(points.len(), 3 * 8 * 8, "8 columns of 8 fluid particles");
    assert!(points.chunks(3).all(|p| (0.0..=1.0).contains(&p[1])));
    assert!(vtu_f64(first, "density").iter().all(|&r| r == 1.0));
    assert!(vtu_f64(first, "velocity").iter().all(|&u| u == 0.0));
    let p = 1.0 / (1.4 * 0.1 * 0.1);
    assert!(vtu_f64(first, "pressure")
        .iter()
        .all(|&v| (v - p).abs() < 1e-9 * p));
    // At the end the top wall has dragged the fluid along: u grows with y.
    let last = &files[2];
    let (y, u): (Vec<f64>, Vec<f64>) = vtu_f64(last, "Points")
        .chunks(3)
        .zip(vtu_f64(last, "velocity").chunks(3))
        .map(|(x, v)| (x[1], v[0]))
        .unzip();
    let top = (0..y.len()).max_by(|&a, &b| y[a].total_cmp(&y[b])).unwrap();
    let bottom = (0..y.len()).min_by(|&a, &b| y[a].total_cmp(&y[b])).unwrap();
    assert!(u[top] > 0.5 && u[bottom] < 0.1, "{} {}", u[top], u[bottom]);
    let _ = std::fs::remove_dir_all(&out);
}

/// The 3D Taylor-Green vortex writes 3D points, 3-component velocity and
/// vorticity; at t = 0 the velocity is that of eq. (32).
#[test]
fn tgv_3d_output_every_writes_3d_fields_that_read_back() {
    let out = fresh_out("tgv-3d-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "tgv-3d",
        "--set",
        "n=8",
        "--set",
        "degree=2",
        "--set",
        "reading=paper",
        "--set",
        "t_end=0.05",
    ];
    let files = vtu_outputs(&out, &args, "0.05", "inviscid-k2-paper-8");
    assert_eq!(files.len(), 2, "t = 0 and t = 0.05");
    let first = &files[0];
    let points = vtu_f64(first, "Points");
    let velocity = vtu_f64(first, "velocity");
    assert_eq!((points.len(), velocity.len()), (3 * 512, 3 * 512));
    for (x, u) in points.chunks(3).zip(velocity.chunks(3)) {
        let exact = [
            x[0].sin() * x[1].cos() * x[2].cos(),
            -x[0].cos() * x[1].sin() * x[2].cos(),
            0.0,
        ];
        for d in 0..3 {
            assert!((u[d] - exact[d]).abs() < 1e-12, "{u:?} at {x:?}");
        }
    }
    assert!(vtu_f64(first, "density").iter().all(|&r| r == 1.0));
    let vorticity = vtu_f64(first, "vorticity");
    assert_eq!(vorticity.len(), 3 * 512);
    assert!(vorticity.iter().any(|w| w.abs() > 0.5));
    let text = String::from_utf8_lossy(&files[1]);
    let time: f64 = text
        .split("Name=\"TimeValue\"")
        .nth(1)
        .and_then(|t| t.split('>').nth(1)?.split('<').next()?.parse().ok())
        .expect("a TimeValue");
    assert!((time - 0.05).abs() < 1e-12, "{time}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Decaying turbulence, run in fixed steps, writes its particles too.
#[test]
fn hit_output_every_writes_files_that_read_back() {
    let out = fresh_out("hit-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "hit",
        "--set",
        "degree=2",
        "--set",
        "reading=paper",
    ];
    let files = vtu_outputs(&out, &args, "1e-9", "k2-paper-16");
    assert_eq!(files.len(), 5, "t = 0 and each of the four steps");
    for file in &files {
        let rho = vtu_f64(file, "density");
        assert_eq!(rho.len(), 4096);
        let mean = rho.iter().sum::<f64>() / 4096.0;
        assert!(
            (mean - 1.0).abs() < 0.05 && rho.iter().all(|&r| r > 0.0),
            "{mean}"
        );
        assert_eq!(vtu_f64(file, "vorticity").len(), 3 * 4096);
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The cylinder writes its fluid particles only, none of the ghosts inside
/// the body or beyond the far field; at t = 0 they hold the free stream of
/// the impulsive start, after a few local steps the wall has slowed the
/// flow next to it.
#[test]
fn cylinder_output_every_writes_fluid_particles_that_read_back() {
    let out = fresh_out("cylinder-vtu");
    let args = [
        "--size",
        "quick",
        "run",
        "cylinder-40",
        "--set",
        "riemann=rusanov",
        "--set",
        "steps=4",
    ];
    let files = vtu_outputs(&out, &args, "1e-9", "k2-fixes-40");
    assert_eq!(files.len(), 5, "t = 0 and each of the four steps");
    for file in &files {
        let points = vtu_f64(file, "Points");
        assert_eq!(points.len(), 3 * 40 * 18, "40 around, 18 rings");
        assert!(points
            .chunks(3)
            .all(|x| (0.5..8.0).contains(&x[0].hypot(x[1]))));
    }
    let first = &files[0];
    assert!(vtu_f64(first, "density").iter().all(|&r| r == 1.0));
    let velocity = vtu_f64(first, "velocity");
    assert!(velocity.chunks(3).all(|u| u == [1.0, 0.0, 0.0]));
    let last = &files[4];
    let near_wall: Vec<f64> = vtu_f64(last, "Points")
        .chunks(3)
        .zip(vtu_f64(last, "velocity").chunks(3))
        .filter(|(x, _)| x[0].hypot(x[1]) < 0.6)
        .map(|(_, u)| u[0].hypot(u[1]))
        .collect();
    assert_eq!(near_wall.len(), 40, "the first ring");
    assert!(near_wall.iter().all(|&s| s < 0.9), "{near_wall:?}");
    let _ = std::fs::remove_dir_all(&out);
}
