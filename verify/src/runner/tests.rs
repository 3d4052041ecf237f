//! The runner against fake cases: reports, errors, panics, the index.
use super::*;
use crate::harness::{Cell, Criterion, ParamKind, ParamSpec, Section, Size, Table};

/// A case that passes one gate and fails one, errors, or panics.
struct Fake {
    name: &'static str,
    outcome: Outcome,
}

#[derive(Clone, Copy)]
enum Outcome {
    Gates,
    Error,
    Panic,
}

impl Case for Fake {
    fn name(&self) -> &'static str {
        self.name
    }
    fn title(&self) -> &'static str {
        "fake"
    }
    fn paper_section(&self) -> &'static str {
        "none"
    }
    fn describe_size(&self, size: Size) -> String {
        size.as_str().to_string()
    }
    fn parameters(&self) -> Vec<ParamSpec> {
        match self.outcome {
            Outcome::Gates => vec![ParamSpec {
                name: "level",
                help: "a level",
                kind: ParamKind::Int {
                    default: 1,
                    min: 1,
                    max: 9,
                },
                unset: None,
            }],
            Outcome::Error => vec![ParamSpec {
                name: "level",
                help: "a level, narrower",
                kind: ParamKind::Int {
                    default: 1,
                    min: 1,
                    max: 3,
                },
                unset: None,
            }],
            Outcome::Panic => Vec::new(),
        }
    }
    fn run(&self, _ctx: &Context) -> Result<CaseReport> {
        match self.outcome {
            Outcome::Gates => Ok(CaseReport {
                sections: vec![Section {
                    heading: "numbers".into(),
                    tables: vec![Table {
                        name: "numbers".into(),
                        caption: "numbers".into(),
                        columns: vec!["n".into()],
                        rows: vec![vec![Cell::Int(1)]],
                    }],
                    ..Section::default()
                }],
                gates: vec![
                    Gate::new("good", 2.0, Criterion::AtLeast(1.0)),
                    Gate::new("bad | piped", 0.5, Criterion::AtLeast(1.0)),
                ],
                ..CaseReport::default()
            }),
            Outcome::Error => Err(anyhow!("no reference\nfound")),
            Outcome::Panic => panic!("boom"),
        }
    }
}

#[test]
fn runs_cases_and_keeps_earlier_rows_in_the_index() {
    let out = std::env::temp_dir().join(format!("verify-runner-test-{}", std::process::id()));
    let _ = fs::remove_dir_all(&out);
    let ctx = Context {
        size: Size::Quick,
        out_dir: out.clone(),
        reference_dir: None,
        threads: 1,
        overrides: BTreeMap::from([("level".to_string(), "2".to_string())]),
        control: Default::default(),
        ranks: None,
    };
    let gates = Fake {
        name: "gates",
        outcome: Outcome::Gates,
    };
    let error = Fake {
        name: "error",
        outcome: Outcome::Error,
    };
    let panics = Fake {
        name: "panics",
        outcome: Outcome::Panic,
    };

    let summary = run_cases(&[&gates, &error, &panics], &ctx).expect("run");
    assert_eq!(
        summary,
        RunSummary {
            failed_gates: 1,
            errors: vec![
                "error: no reference found".to_string(),
                "panics: panicked: boom".to_string()
            ],
            passed_gates: 1,
            interrupted: false,
        }
    );
    assert!(!summary.success());
    let gates_report = fs::read_to_string(out.join("gates/report.md")).expect("report");
    assert!(
        gates_report.contains("- Parameters set on the command line: level = 2 "),
        "{gates_report}"
    );
    assert!(
        gates_report.contains("; set on the command line: level = 2) · **commit:**"),
        "the heading names the overrides beside the size: {gates_report}"
    );
    for file in ["report.md", "numbers.csv", SUMMARY] {
        assert!(out.join("gates").join(file).is_file(), "{file}");
    }
    let error_report = fs::read_to_string(out.join("error/report.md")).expect("report");
    assert!(
        error_report.contains("no reference found"),
        "{error_report}"
    );

    // A second run of one case keeps the other cases' rows, and links a
    // report set in a sub-folder.
    let nested = out.join("paper");
    fs::create_dir_all(&nested).expect("sub-folder");
    fs::write(nested.join("README.md"), "# Verification reports\n").expect("nested index");
    fs::write(out.join("notes.md"), "# Notes\n").expect("a page beside the index");
    fs::write(out.join("notes.txt"), "not a page").expect("a file beside the index");
    let summary = run_cases(&[&gates], &ctx).expect("rerun");
    assert!(summary.errors.is_empty());
    let index = fs::read_to_string(out.join("README.md")).expect("index");
    assert!(
        index.contains("| [gates](gates/report.md) | quick | good | 2 | >= 1 | PASS |"),
        "{index}"
    );
    assert!(index.contains("bad \\| piped"), "{index}");
    assert!(
        index.contains("report sets here, each with its own index: [paper](paper/README.md)."),
        "{index}"
    );
    assert!(
        index.contains("\n\nOther pages here: [notes.md](notes.md).\n\n"),
        "{index}"
    );
    assert!(!index.contains("notes.txt"), "{index}");
    assert!(index.contains("panicked: boom"), "{index}");
    assert!(index.contains("| ERROR |"), "{index}");
    assert!(
        index.contains("1 gate(s) passed, 1 failed; 2 case error(s)"),
        "{index}"
    );
    let _ = fs::remove_dir_all(&out);
}

#[test]
fn summary_table_lists_each_case_and_the_total() {
    let table = summary_table(
        &[("mls-1d", 8.0, 12, 0, false), ("vortex", 75.0, 3, 1, true)],
        83.5,
    );
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines[1], "summary:");
    assert_eq!(lines[2], "  case       wall time  passed  failed");
    assert_eq!(lines[3], "  mls-1d        8.00 s      12       0");
    assert_eq!(lines[4], "  vortex    1 min 15 s       3       1  ERROR");
    assert_eq!(lines[5], "  total     1 min 24 s      15       1");
    assert_eq!(lines.len(), 6);
}

#[test]
fn overrides_are_checked_against_every_case_that_declares_them() {
    let gates = Fake {
        name: "gates",
        outcome: Outcome::Gates,
    };
    let narrow = Fake {
        name: "narrow",
        outcome: Outcome::Error,
    };
    let none = Fake {
        name: "none",
        outcome: Outcome::Panic,
    };
    let set = |k: &str, v: &str| BTreeMap::from([(k.to_string(), v.to_string())]);
    let check = |cases: &[&dyn Case], k: &str, v: &str| {
        check_overrides(cases, &set(k, v)).map_err(|e| e.to_string())
    };

    assert!(check(&[&gates, &none], "level", "9").is_ok());
    assert!(check_overrides(&[&none], &BTreeMap::new()).is_ok());
    assert_eq!(
        check(&[&gates, &narrow], "level", "9"),
        Err("invalid value `9` for parameter `level` of narrow: must lie in [1, 3]".into())
    );
    assert_eq!(
        check(&[&gates, &narrow], "level", "x"),
        Err(
            "invalid value `x` for parameter `level` of gates: expected an integer in [1, 9]"
                .into()
        )
    );
    assert_eq!(
        check(&[&gates, &none], "levle", "2"),
        Err("unknown parameter `levle`; gates accepts level; none accepts none".into())
    );
    // Declared by a case that is not selected: still unknown.
    assert!(check(&[&none], "level", "2").is_err());
}
