//! The size limits of the harness's sources (issue 26 item 3): no function in
//! `verify/src` over [`MAX_FN_LINES`] lines, no file in `verify/src/cases` over
//! [`MAX_CASE_FILE_LINES`].

use std::path::{Path, PathBuf};

/// Most lines of a function, from its `fn` line to its closing brace.
const MAX_FN_LINES: usize = 120;
/// Most lines of a file under `verify/src/cases`.
const MAX_CASE_FILE_LINES: usize = 600;

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files.sort();
    files
}

/// `source` with comments, string and character literals blanked (newlines
/// kept), so that the braces left are the code's.
fn code_only(source: &str) -> Vec<u8> {
    let s = source.as_bytes();
    let mut out = s.to_vec();
    let blank = |out: &mut Vec<u8>, from: usize, to: usize| {
        for b in &mut out[from..to.min(s.len())] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    };
    let find = |from: usize, pat: &[u8]| {
        (from..s.len())
            .find(|&k| s[k..].starts_with(pat))
            .map_or(s.len(), |k| k + pat.len())
    };
    let mut i = 0;
    while i < s.len() {
        let ident_before = i > 0 && (s[i - 1].is_ascii_alphanumeric() || s[i - 1] == b'_');
        let end = if s[i..].starts_with(b"//") {
            find(i, b"\n") - 1
        } else if s[i..].starts_with(b"/*") {
            find(i, b"*/")
        } else if s[i] == b'r' && !ident_before && matches!(s.get(i + 1), Some(b'"' | b'#')) {
            let hashes = s[i + 1..].iter().take_while(|&&b| b == b'#').count();
            if s.get(i + 1 + hashes) != Some(&b'"') {
                i += 1;
                continue;
            }
            let mut close = vec![b'"'];
            close.extend(std::iter::repeat_n(b'#', hashes));
            find(i + 2 + hashes, &close)
        } else if s[i] == b'"' {
            let mut k = i + 1;
            while k < s.len() && s[k] != b'"' {
                k += if s[k] == b'\\' { 2 } else { 1 };
            }
            k + 1
        } else if s[i] == b'\'' {
            // A character literal ('x', '\n', '\u{..}'), not a lifetime.
            let rest = &s[i + 1..];
            let len = if rest.first() == Some(&b'\\') {
                rest.iter().position(|&b| b == b'\'').map(|p| p + 1)
            } else {
                let c = source[i + 1..].chars().next().map_or(1, char::len_utf8);
                (rest.get(c) == Some(&b'\'')).then_some(c + 1)
            };
            match len {
                Some(len) => i + 1 + len,
                None => {
                    i += 1;
                    continue;
                }
            }
        } else {
            i += 1;
            continue;
        };
        blank(&mut out, i, end);
        i = end;
    }
    out
}

/// (name, first line, length in lines) of every function with a body in `source`.
fn functions(source: &str) -> Vec<(String, usize, usize)> {
    let code = code_only(source);
    let line_of = |at: usize| code[..at].iter().filter(|&&b| b == b'\n').count() + 1;
    let word = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut found = Vec::new();
    for at in 0..code.len().saturating_sub(3) {
        if &code[at..at + 3] != b"fn " || (at > 0 && word(code[at - 1])) {
            continue;
        }
        let name: String = code[at + 3..]
            .iter()
            .take_while(|&&b| word(b))
            .map(|&b| b as char)
            .collect();
        // The body opens at the first `{` before any `;` (a declaration without a body).
        let Some(open) = (at..code.len()).find(|&k| matches!(code[k], b'{' | b';')) else {
            continue;
        };
        if code[open] == b';' {
            continue;
        }
        let mut depth = 0;
        let close = (open..code.len()).find(|&k| {
            match code[k] {
                b'{' => depth += 1,
                b'}' => depth -= 1,
                _ => {}
            }
            depth == 0
        });
        let close = close.unwrap_or(code.len() - 1);
        found.push((name, line_of(at), line_of(close) - line_of(at) + 1));
    }
    found
}

#[test]
fn no_function_of_the_harness_is_over_the_limit() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut long = Vec::new();
    let mut count = 0;
    for path in rust_files(&src) {
        let source = std::fs::read_to_string(&path).unwrap();
        for (name, line, len) in functions(&source) {
            count += 1;
            if len > MAX_FN_LINES {
                long.push(format!("{}:{line} fn {name}: {len} lines", path.display()));
            }
        }
    }
    assert!(
        count > 100,
        "only {count} functions found under {}",
        src.display()
    );
    assert!(
        long.is_empty(),
        "functions over {MAX_FN_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn no_case_file_is_over_the_limit() {
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cases");
    let long: Vec<String> = rust_files(&cases)
        .into_iter()
        .filter_map(|path| {
            let lines = std::fs::read_to_string(&path).unwrap().lines().count();
            (lines > MAX_CASE_FILE_LINES).then(|| format!("{}: {lines} lines", path.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files of verify/src/cases over {MAX_CASE_FILE_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_function_scan_sees_through_strings_and_comments() {
    let source = "fn a() {\n    let s = \"}\"; // }\n    let c = '}';\n    /* } */\n}\nfn b<'x>(v: &'x str) -> &'x str {\n    v\n}\nfn decl();\n";
    let found = functions(source);
    assert_eq!(
        found,
        vec![("a".to_string(), 1, 5), ("b".to_string(), 6, 3)]
    );
}
