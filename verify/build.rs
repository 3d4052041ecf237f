//! Embeds the commit the binary is built from as `VERIFY_COMMIT`: the short
//! hash of HEAD, `-dirty` when `git status --porcelain` lists changes, and
//! `unknown` when git or the repository is missing. Reports and checkpoints
//! name it, wherever the binary runs.
//!
//! The script re-runs when HEAD moves (a commit, a checkout) or the sources
//! of the binary change, not on every build.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let commit = match git(&manifest, &["rev-parse", "--short", "HEAD"]) {
        Some(hash) => match git(&manifest, &["status", "--porcelain"]) {
            Some(changes) if !changes.is_empty() => format!("{hash}-dirty"),
            _ => hash,
        },
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=VERIFY_COMMIT={commit}");
    watch(&manifest);
}

/// The trimmed output of `git <args>` run in `dir`, if it succeeds with
/// some output. `--no-optional-locks` keeps `git status` from rewriting the
/// index, which other builds would see as a change.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("--no-optional-locks")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
    (out.status.success() && !text.is_empty()).then_some(text)
}

/// Asks cargo to re-run the script when HEAD, the branch it names or the
/// sources of the binary (this crate, the solver, the workspace manifests)
/// change.
fn watch(manifest: &Path) {
    println!("cargo:rerun-if-changed=build.rs");
    let root = manifest.parent().unwrap_or(manifest);
    let mut paths = vec![
        manifest.join("src"),
        manifest.join("Cargo.toml"),
        root.join("solver/src"),
        root.join("solver/Cargo.toml"),
        root.join("Cargo.toml"),
        root.join("Cargo.lock"),
    ];
    if let Some(git_dir) = git(manifest, &["rev-parse", "--absolute-git-dir"]) {
        let git_dir = PathBuf::from(git_dir);
        let common = git(
            manifest,
            &["rev-parse", "--path-format=absolute", "--git-common-dir"],
        )
        .map_or(git_dir.clone(), PathBuf::from);
        let head = std::fs::read_to_string(git_dir.join("HEAD")).unwrap_or_default();
        if let Some(branch) = head.trim().strip_prefix("ref: ") {
            paths.push(common.join(branch));
        }
        paths.push(git_dir.join("HEAD"));
        paths.push(common.join("packed-refs"));
    }
    // A path that does not exist would make cargo re-run the script always.
    for path in paths.iter().filter(|path| path.exists()) {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}
