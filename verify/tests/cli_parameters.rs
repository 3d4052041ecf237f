//! Case parameters on the command line: `--set`, `--config` case files and
//! `verify show`, each bad one refused with one line naming the key.

mod common;

use common::*;

#[test]
fn misspelt_parameter_names_the_key_and_the_accepted_ones() {
    fails(
        "typo",
        &["--set", "sigmaa=1.5", "run", "mls-1d"],
        USAGE,
        &["`sigmaa`", "mls-1d accepts sigma, degree"],
    );
}

#[test]
fn parameter_of_a_case_not_selected_is_unknown() {
    fails(
        "other",
        &["run", "mls-1d", "mls-2d", "--set", "n=32"],
        USAGE,
        &[
            "`n`",
            "mls-1d accepts sigma, degree; mls-2d accepts sigma, degree",
        ],
    );
}

#[test]
fn non_numeric_value_names_key_value_and_range() {
    fails(
        "abc",
        &["--set", "sigma=abc", "run", "mls-1d"],
        USAGE,
        &["`abc`", "`sigma`", "[0.1, 4]"],
    );
}

#[test]
fn value_out_of_range_names_key_value_and_range() {
    fails(
        "negative",
        &["--set", "sigma=-1", "run", "mls-1d"],
        USAGE,
        &["`-1`", "`sigma`", "[0.1, 4]"],
    );
    fails(
        "degree",
        &["--set", "degree=4", "run", "mls-2d"],
        USAGE,
        &["`4`", "`degree`", "[1, 3]"],
    );
    fails(
        "fraction",
        &["--set", "degree=2.5", "run", "mls-1d"],
        USAGE,
        &["`2.5`", "integer", "[1, 3]"],
    );
    fails(
        "n",
        &["--set", "n=4", "run", "vortex"],
        USAGE,
        &["`4`", "`n`", "[8, 1024]"],
    );
    fails(
        "t_end",
        &["--set", "t_end=0", "run", "vortex"],
        USAGE,
        &["`0`", "`t_end`", "[1e-9, 1000]"],
    );
    fails(
        "cfl",
        &["run", "vortex", "--set", "cfl=inf"],
        USAGE,
        &["`inf`", "`cfl`", "finite"],
    );
}

#[test]
fn set_needs_name_equals_value() {
    fails(
        "noequals",
        &["--set", "n32", "run", "vortex"],
        USAGE,
        &["n32", "NAME=VALUE"],
    );
    fails(
        "noname",
        &["--set", "=32", "run", "vortex"],
        USAGE,
        &["=32", "name"],
    );
    fails(
        "twice",
        &["--set", "n=32", "--set", "n=64", "run", "vortex"],
        USAGE,
        &["`n`", "more than once"],
    );
}

#[test]
fn show_prints_a_case_file_that_reads_back() {
    let output = verify_raw(&["show", "vortex", "--set", "n=24", "--set", "cfl=0.3"]);
    assert!(output.status.success(), "{output:?}");
    let shown = String::from_utf8_lossy(&output.stdout).to_string();
    for line in [
        "n = 24",
        "cfl = 0.3",
        "sigma = 1.5",
        "degree = 2",
        "reconstruction = \"conservative\"",
        "t_end = 5.0",
        "# ale = \"eulerian\"",
        "# not set: both",
        "# output_every = 1.0",
    ] {
        assert!(
            shown.lines().any(|l| l == line),
            "`{line}` missing:\n{shown}"
        );
    }
    let file = temp_file("show", "vortex.toml", shown.as_bytes());
    let again = verify_raw(&["show", "vortex", "--config", file.to_str().unwrap()]);
    assert!(again.status.success(), "{again:?}");
    assert_eq!(String::from_utf8_lossy(&again.stdout), shown);
    // --set wins over the file.
    let over = verify_raw(&[
        "show",
        "vortex",
        "--config",
        file.to_str().unwrap(),
        "--set",
        "n=40",
    ]);
    assert!(String::from_utf8_lossy(&over.stdout)
        .lines()
        .any(|l| l == "n = 40"));
    let tgv = verify_raw(&["show", "tgv-2d"]);
    let tgv = String::from_utf8_lossy(&tgv.stdout).to_string();
    for key in [
        "re = 100.0",
        "mach = 0.1",
        "shift = 0.2",
        "# n = 50",
        "cfl = 0.4",
        "# reading = \"jump-damping\"",
    ] {
        assert!(tgv.lines().any(|l| l == key), "`{key}` missing:\n{tgv}");
    }
    let _ = std::fs::remove_dir_all(fresh_out("show-file"));
}

#[test]
fn walls_parameters_are_shown_and_checked() {
    let shown = verify_raw(&["show", "walls", "--set", "re=20"]);
    assert!(shown.status.success(), "{shown:?}");
    let shown = String::from_utf8_lossy(&shown.stdout).to_string();
    for line in [
        "# n = 16",
        "sigma = 1.5",
        "degree = 2",
        "reconstruction = \"conservative\"",
        "area = \"symmetric\"",
        "re = 20.0",
        "mach = 0.025",
        "t_end = 0.05",
        "cfl = 0.4",
        "# riemann = \"rusanov\"",
        "wall_ghosts = \"taylor\"",
        "face_gradient = \"corrected\"",
        "jump_damping = 0.0",
        "# output_every = 1.0",
    ] {
        assert!(
            shown.lines().any(|l| l == line),
            "`{line}` missing:\n{shown}"
        );
    }
    fails(
        "walls-re",
        &["run", "walls", "--set", "re=-10"],
        USAGE,
        &["`-10`", "`re`", "of walls", "[0.001, 1e6]"],
    );
    fails(
        "walls-mach",
        &["run", "walls", "--set", "mach=1.5"],
        USAGE,
        &["`1.5`", "`mach`", "[0.001, 0.9]"],
    );
    fails(
        "walls-n",
        &["run", "walls", "--set", "n=4"],
        USAGE,
        &["`4`", "`n`", "[8, 1024]"],
    );
    fails(
        "walls-sigma",
        &["run", "walls", "--set", "sigma=0.6"],
        USAGE,
        &[
            "walls",
            "`sigma` = 0.6",
            "too few neighbours",
            "allowed: sigma >=",
        ],
    );
    fails(
        "walls-area",
        &["run", "walls", "--set", "area=round"],
        USAGE,
        &["`round`", "`area`", "one of symmetric, strong"],
    );
}
