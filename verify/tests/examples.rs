//! The examples of `verify/examples/` (issue 26 item 2): each is at most
//! [`MAX_LINES`] lines, opens with a doc comment describing its flow, and
//! is run by `.ci/run`, whose run checks it; README's "Your own flow"
//! walks through one of them.

use std::path::{Path, PathBuf};

/// The most lines an example may have.
const MAX_LINES: usize = 150;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The examples' names and their text.
fn examples() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut found: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("reading verify/examples")
        .map(|entry| entry.expect("an entry of verify/examples").path())
        .filter(|path| path.extension().is_some_and(|e| e == "rs"))
        .map(|path| {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            (
                name,
                std::fs::read_to_string(&path).expect("reading an example"),
            )
        })
        .collect();
    found.sort();
    found
}

#[test]
fn every_example_is_short_documented_and_run_by_ci() {
    let examples = examples();
    assert!(
        examples.len() >= 3,
        "at least three examples, found {}",
        examples.len()
    );
    let ci = std::fs::read_to_string(root().join(".ci/run")).expect("reading .ci/run");
    let listed = ci
        .lines()
        .find_map(|l| l.trim().strip_prefix("for example in "))
        .and_then(|l| l.strip_suffix("; do"))
        .expect(".ci/run has a `for example in ...; do` loop");
    let listed: Vec<&str> = listed.split_whitespace().collect();
    for (name, text) in &examples {
        let lines = text.lines().count();
        assert!(
            lines <= MAX_LINES,
            "verify/examples/{name}.rs has {lines} lines, more than {MAX_LINES}"
        );
        assert!(
            text.starts_with("//! "),
            "verify/examples/{name}.rs must open with a doc comment"
        );
        assert!(
            listed.contains(&name.as_str()),
            "verify/examples/{name}.rs is not run by .ci/run"
        );
    }
    for name in listed {
        assert!(
            examples.iter().any(|(n, _)| n == name),
            ".ci/run runs a missing example {name}"
        );
    }
}

#[test]
fn readme_walks_through_an_example() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("reading README.md");
    let section = readme
        .split("\n## Your own flow\n")
        .nth(1)
        .expect("README.md has a section `## Your own flow`");
    let section = section.split("\n## ").next().unwrap_or(section);
    let named = examples()
        .into_iter()
        .find(|(name, _)| section.contains(&format!("--example {name}")));
    assert!(
        named.is_some(),
        "`## Your own flow` runs none of the examples"
    );
}
