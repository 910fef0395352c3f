//! Rules of the code that review alone does not keep: no function in `crates/` longer than
//! 80 lines (from its `fn` to its closing brace; tests aside) or with more than 7 arguments,
//! and no `allow` of clippy's `too_many_arguments`; no issue numbers in the docs, the tests
//! or the code's comments; every crate's unit tests run, `test = false` only in a crate
//! that has none.
//!
//! The functions are found by a small scanner of Rust text: comments, strings and character
//! literals blanked (their braces and parentheses are not code), then each `fn NAME` with a
//! body measured from its opening brace to the matching one. Its own tests plant what it must
//! and must not find.

use std::path::{Path, PathBuf};

use skinbot_workspace::workspace_root;

/// Longest function, lines.
const MAX_LINES: usize = 80;
/// Most arguments (`self` aside).
const MAX_ARGS: usize = 7;

/// `src` with every comment, string literal and character literal replaced by spaces (line
/// breaks kept, so that line numbers stay), so that only code is left to scan.
fn blank(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = b.to_vec();
    let mut i = 0;
    let clear = |out: &mut Vec<u8>, from: usize, to: usize| {
        for c in out.iter_mut().take(to).skip(from) {
            if *c != b'\n' {
                *c = b' ';
            }
        }
    };
    while i < b.len() {
        let end = match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => line_end(b, i),
            b'/' if b.get(i + 1) == Some(&b'*') => block_comment_end(b, i),
            b'r' | b'b' if raw_string_start(b, i).is_some() => raw_string_end(b, i),
            b'"' => string_end(b, i),
            b'\'' => char_end(b, i).unwrap_or(i + 1),
            _ => i + 1,
        };
        if end > i + 1 || b[i] == b'"' {
            clear(&mut out, i, end);
        }
        i = end.max(i + 1);
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn line_end(b: &[u8], i: usize) -> usize {
    b[i..]
        .iter()
        .position(|&c| c == b'\n')
        .map_or(b.len(), |n| i + n)
}

/// The end of the block comment at `i` (they nest).
fn block_comment_end(b: &[u8], mut i: usize) -> usize {
    let mut depth = 0;
    while i < b.len() {
        if b[i..].starts_with(b"/*") {
            depth += 1;
            i += 2;
        } else if b[i..].starts_with(b"*/") {
            depth -= 1;
            i += 2;
            if depth == 0 {
                return i;
            }
        } else {
            i += 1;
        }
    }
    b.len()
}

/// The hashes of a raw string starting at `i` (`r"`, `r#"`, `br"`, ...), if one does (and
/// `i` does not continue an identifier).
fn raw_string_start(b: &[u8], i: usize) -> Option<usize> {
    if i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_') {
        return None;
    }
    let mut j = i + usize::from(b[i] == b'b');
    if b.get(j) != Some(&b'r') {
        return None;
    }
    j += 1;
    let hashes = b[j..].iter().take_while(|&&c| c == b'#').count();
    (b.get(j + hashes) == Some(&b'"')).then_some(hashes)
}

fn raw_string_end(b: &[u8], i: usize) -> usize {
    let hashes = raw_string_start(b, i).unwrap_or(0);
    let open = b[i..]
        .iter()
        .position(|&c| c == b'"')
        .map_or(b.len(), |n| i + n);
    let mut close = vec![b'"'];
    close.extend(std::iter::repeat_n(b'#', hashes));
    b[open + 1..]
        .windows(close.len())
        .position(|w| w == close.as_slice())
        .map_or(b.len(), |n| open + 1 + n + close.len())
}

fn string_end(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

/// The end of the character literal at `i` (`'a'`, `'\n'`, `'\u{1F}'`), or none for a
/// lifetime (`'a`).
fn char_end(b: &[u8], i: usize) -> Option<usize> {
    if b.get(i + 1) == Some(&b'\\') {
        let close = b[i + 2..].iter().position(|&c| c == b'\'')?;
        return Some(i + 2 + close + 1);
    }
    // one character, however many bytes it takes in UTF-8
    let len = match b.get(i + 1)? {
        c if *c < 0x80 => 1,
        c if *c >= 0xF0 => 4,
        c if *c >= 0xE0 => 3,
        _ => 2,
    };
    (b.get(i + 1 + len) == Some(&b'\'')).then_some(i + 2 + len)
}

/// A function found: its name, its first line (from 1), its length in lines and its
/// arguments.
#[derive(Debug, PartialEq)]
struct Function {
    name: String,
    line: usize,
    lines: usize,
    args: usize,
}

/// The index after the bracket matching the one at `open` (`(`, `[`, `{`), in code.
fn matching(code: &[u8], open: usize) -> usize {
    let mut depth = 0i32;
    for (k, &c) in code.iter().enumerate().skip(open) {
        match c {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            _ => {}
        }
    }
    code.len()
}

/// The arguments of the parameter list `params` (between its parentheses), `self` aside.
fn count_args(params: &[u8]) -> usize {
    let mut depth = 0i32;
    let mut args = Vec::new();
    let mut cur = Vec::new();
    for (k, &c) in params.iter().enumerate() {
        let arrow = c == b'>' && k > 0 && params[k - 1] == b'-';
        match c {
            b'(' | b'[' | b'{' | b'<' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            b'>' if !arrow => depth -= 1,
            b',' if depth == 0 => {
                args.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    args.push(cur);
    args.iter()
        .map(|a| String::from_utf8_lossy(a).trim().to_string())
        .filter(|a| !a.is_empty())
        .filter(|a| !is_self(a))
        .count()
}

/// Whether an argument is the method's receiver.
fn is_self(arg: &str) -> bool {
    let a = arg.trim_start_matches('&').trim_start();
    let a = match a.strip_prefix('\'') {
        Some(rest) => rest
            .trim_start_matches(|c: char| c.is_alphanumeric() || c == '_')
            .trim_start(),
        None => a,
    };
    let a = a.strip_prefix("mut ").unwrap_or(a).trim_start();
    a == "self" || a.starts_with("self:") || a.starts_with("self :")
}

/// The first index at or after `from` of `c` at bracket depth 0 (the `{` of a function's
/// body, or its `;` when it has none).
fn body_or_end(code: &[u8], from: usize) -> Option<(usize, u8)> {
    let mut depth = 0i32;
    for (k, &c) in code.iter().enumerate().skip(from) {
        match c {
            b'(' | b'[' => depth += 1,
            b')' | b']' => depth -= 1,
            b'{' | b';' if depth == 0 => return Some((k, c)),
            _ => {}
        }
    }
    None
}

/// The spans (byte ranges) of the `#[cfg(test)]` modules written inline in `code`.
fn test_modules(code: &str) -> Vec<(usize, usize)> {
    let b = code.as_bytes();
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = code[from..].find("#[cfg(test)]") {
        let at = from + k;
        from = at + 1;
        let rest = code[at + 12..].trim_start();
        let start = code.len() - rest.len();
        let rest = rest.strip_prefix("pub ").unwrap_or(rest);
        if !rest.starts_with("mod ") {
            continue;
        }
        if let Some((open, b'{')) = body_or_end(b, start) {
            out.push((at, matching(b, open)));
        }
    }
    out
}

/// Every function with a body in `src`, but those of its inline test modules.
fn functions(src: &str) -> Vec<Function> {
    let code = blank(src);
    let b = code.as_bytes();
    let tests = test_modules(&code);
    let line_of = |k: usize| code[..k].matches('\n').count() + 1;
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = code[from..].find("fn ") {
        let at = from + k;
        from = at + 3;
        let keyword = at == 0 || !(b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_');
        let rest = &code[at + 3..];
        let name: String = rest
            .trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if !keyword || name.is_empty() || tests.iter().any(|(s, e)| (*s..*e).contains(&at)) {
            continue;
        }
        let Some(paren) = params_start(b, at + 3) else {
            continue;
        };
        let close = matching(b, paren);
        let Some((open, b'{')) = body_or_end(b, close) else {
            continue;
        };
        let end = matching(b, open);
        out.push(Function {
            name,
            line: line_of(at),
            lines: line_of(end.saturating_sub(1)) - line_of(at) + 1,
            args: count_args(&b[paren + 1..close - 1]),
        });
    }
    out
}

/// The `(` of the parameter list of the function whose name begins after `from`, past its
/// generic parameters.
fn params_start(b: &[u8], from: usize) -> Option<usize> {
    let mut depth = 0i32;
    for (k, &c) in b.iter().enumerate().skip(from) {
        match c {
            b'<' => depth += 1,
            b'>' if b.get(k.wrapping_sub(1)) != Some(&b'-') => depth -= 1,
            b'(' if depth == 0 => return Some(k),
            b'{' | b';' if depth == 0 => return None,
            _ => {}
        }
    }
    None
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The files of `src` that are `#[cfg(test)] mod NAME;` modules of the file beside them
/// (`src/a.rs` declaring `mod tests;` has `src/a/tests.rs`; `lib.rs` and `mod.rs` have
/// `NAME.rs` beside them).
fn test_module_files(files: &[PathBuf]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for f in files {
        let code = blank(&std::fs::read_to_string(f).unwrap());
        let dir = match f.file_stem().and_then(|s| s.to_str()) {
            Some("lib" | "main" | "mod") => f.parent().unwrap().to_path_buf(),
            Some(stem) => f.parent().unwrap().join(stem),
            None => continue,
        };
        let mut rest = code.as_str();
        while let Some(k) = rest.find("#[cfg(test)]") {
            rest = &rest[k + 12..];
            let decl = rest.trim_start();
            let decl = decl.strip_prefix("pub ").unwrap_or(decl);
            if let Some(tail) = decl.strip_prefix("mod ") {
                let name: String = tail
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if tail[name.len()..].trim_start().starts_with(';') {
                    out.push(dir.join(format!("{name}.rs")));
                    out.push(dir.join(&name).join("mod.rs"));
                }
            }
        }
    }
    out
}

#[test]
fn no_function_is_over_80_lines_or_7_arguments() {
    let mut files = Vec::new();
    rust_files(&workspace_root().join("crates"), &mut files);
    let tests = test_module_files(&files);
    let mut bad = Vec::new();
    let mut seen = 0;
    for f in files.iter().filter(|f| !tests.contains(f)) {
        let text = std::fs::read_to_string(f).unwrap();
        let shown = f
            .strip_prefix(workspace_root())
            .unwrap()
            .display()
            .to_string();
        if text.contains("clippy::too_many_arguments") {
            bad.push(format!("{shown}: allows clippy::too_many_arguments"));
        }
        for func in functions(&text) {
            seen += 1;
            if func.lines > MAX_LINES || func.args > MAX_ARGS {
                bad.push(format!(
                    "{shown}:{} {}: {} lines, {} arguments",
                    func.line, func.name, func.lines, func.args
                ));
            }
        }
    }
    assert!(seen > 500, "found only {seen} functions");
    assert!(
        bad.is_empty(),
        "split these (at most {MAX_LINES} lines and {MAX_ARGS} arguments):\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_scanner_measures_what_it_should() {
    // 81 lines of body and the braces a string and a comment hold do not count as code
    let body: String = (0..79)
        .map(|i| format!("    let a{i} = \"{{\"; // }}\n"))
        .collect();
    let src = format!(
        "fn long(a: u8, b: Vec<(u8, u8)>, c: impl Fn(u8) -> u8) {{\n{body}}}\n\
         impl X {{ pub fn short<'a, T: Into<u8>>(&'a mut self, x: T) -> u8 {{ x.into() }} }}\n\
         trait Y {{ fn declared(&self); }}\n\
         fn pointer(f: fn(u8) -> u8) -> char {{ let c = '}}'; let l: &'static str = r#\"}}\"#; c }}\n\
         #[cfg(test)]\nmod tests {{\n    fn hidden() {{}}\n}}\n"
    );
    let got = functions(&src);
    let names: Vec<&str> = got.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["long", "short", "pointer"]);
    assert_eq!((got[0].lines, got[0].args), (81, 3));
    assert_eq!((got[1].lines, got[1].args), (1, 1));
    assert_eq!((got[2].lines, got[2].args), (1, 1));
    assert!(is_self("&'a mut self") && is_self("self: Box<Self>") && !is_self("selfish: u8"));
}

/// Where the project's text is: the docs, the tests, the crates (and the benches and the
/// firmware's and the fuzzer's code).
fn text_files() -> Vec<PathBuf> {
    let root = workspace_root();
    let mut out = Vec::new();
    for dir in ["crates", "tests", "docs", "benches", "firmware", "fuzz"] {
        walk_text(&root.join(dir), &mut out);
    }
    out.push(root.join("README.md"));
    out.push(root.join("ARCHITECTURE.md"));
    out
}

fn walk_text(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy();
        if p.is_dir() {
            if name != "target" && !name.starts_with('.') {
                walk_text(&p, out);
            }
        } else if ["rs", "md", "py", "toml", "sh"]
            .iter()
            .any(|x| p.extension().is_some_and(|e| e == *x))
        {
            out.push(p);
        }
    }
}

/// The issue numbers `text` names (`issue 23`, `issue #23`, `issues 12 and 13`).
fn issue_numbers(text: &str) -> Vec<String> {
    let lower = text.to_lowercase();
    let mut out = Vec::new();
    let mut rest = lower.as_str();
    while let Some(k) = rest.find("issue") {
        let after = rest[k + 5..].trim_start_matches('s').trim_start();
        let after = after.strip_prefix('#').unwrap_or(after);
        if after.starts_with(|c: char| c.is_ascii_digit()) {
            let n: String = after.chars().take_while(char::is_ascii_digit).collect();
            out.push(format!("issue {n}"));
        }
        rest = &rest[k + 5..];
    }
    out
}

#[test]
fn no_issue_numbers_in_the_docs_the_tests_or_the_code() {
    assert_eq!(
        issue_numbers("see issue 23 and Issue #4; the issues 12 and an issue, tissue 9"),
        ["issue 23", "issue 4", "issue 12", "issue 9"]
    );
    let me = file!();
    let mut found = Vec::new();
    for f in text_files().iter().filter(|f| f.is_file()) {
        if f.ends_with(me) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for n in issue_numbers(&text) {
            found.push(format!("{}: {n}", f.display()));
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn every_crate_with_unit_tests_runs_them() {
    let mut crates: Vec<PathBuf> = std::fs::read_dir(workspace_root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    crates.push(workspace_root().join("benches"));
    let mut bad = Vec::new();
    for c in &crates {
        let manifest = std::fs::read_to_string(c.join("Cargo.toml")).unwrap();
        if !manifest
            .lines()
            .any(|l| l.trim().replace(' ', "") == "test=false")
        {
            continue;
        }
        let mut files = Vec::new();
        rust_files(c, &mut files);
        for f in files {
            let code = blank(&std::fs::read_to_string(&f).unwrap());
            if code.contains("#[test]") || code.contains("#[cfg(test)]") {
                bad.push(format!("{}: has tests, under test = false", f.display()));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The relative link targets of the markdown `text` (`[x](docs/a.md)`, `![x](a.png)`), without
/// their `#anchor`; web addresses and in-page anchors aside.
fn relative_links(text: &str) -> Vec<&str> {
    text.split("](")
        .skip(1)
        .filter_map(|part| part.split(')').next())
        .map(|t| t.split('#').next().unwrap_or(""))
        .filter(|t| !t.is_empty() && !t.contains("://") && !t.starts_with("mailto:"))
        .collect()
}

/// The README is for users and stays so: under 400 lines, the two commands of a new user first
/// (the paper's run and the tests), and every file it or a document under docs/ links there.
#[test]
fn the_readme_is_short_starts_with_the_two_commands_and_its_links_resolve() {
    assert_eq!(
        relative_links("[a](docs/a.md#x) ![b](b.png) [c](https://x.org/y) [d](#here)"),
        ["docs/a.md", "b.png"]
    );
    let root = workspace_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(lines < 400, "the README has {lines} lines");
    let first_block: Vec<&str> = readme
        .split("```")
        .nth(1)
        .expect("a code block")
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .collect();
    assert_eq!(
        first_block,
        [
            "cargo run --release -- compare scenarios/paper.toml --plot figures",
            "./scripts/test.sh"
        ]
    );
    assert!(
        readme.find("```").unwrap() < readme.lines().take(10).map(|l| l.len() + 1).sum(),
        "the two commands are in the README's first lines"
    );
    let mut missing = Vec::new();
    let mut docs: Vec<PathBuf> = vec![root.join("README.md"), root.join("ARCHITECTURE.md")];
    walk_text(&root.join("docs"), &mut docs);
    for doc in docs
        .iter()
        .filter(|d| d.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(doc).unwrap();
        let dir = doc.parent().unwrap();
        for target in relative_links(&text) {
            if !dir.join(target).exists() {
                missing.push(format!("{}: {target}", doc.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "links to nothing: {}",
        missing.join(", ")
    );
}
