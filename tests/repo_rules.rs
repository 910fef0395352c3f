//! Rules of the source tree that review alone does not keep: no source file in `crates/`
//! longer than 500 lines, and the modules of skinbot-sim form a DAG (no module imports one
//! that imports it back, directly or through others); the README's gallery is there.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use skinbot_workspace::workspace_root;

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

#[test]
fn no_source_file_is_longer_than_500_lines() {
    let mut files = Vec::new();
    rust_files(&workspace_root().join("crates"), &mut files);
    assert!(files.len() > 20, "found only {} files", files.len());
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (n > 500).then(|| format!("{} ({n} lines)", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "split these files: {long:?}");
}

/// The top-level modules each `crate::name` path in `text` names (`use crate::a::X`,
/// `use crate::{a, b::Y}`, `crate::a::f()`).
fn crate_refs(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(inner) = rest.strip_prefix('{') {
            // first-level names inside the braces
            let mut depth = 0;
            let mut name = String::new();
            let mut at_start = true;
            for ch in inner.chars() {
                match ch {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        if !name.is_empty() {
                            out.insert(std::mem::take(&mut name));
                        }
                        at_start = true;
                    }
                    c if depth == 0 && at_start && (c.is_alphanumeric() || c == '_') => {
                        name.push(c)
                    }
                    _ if depth == 0 && at_start && !name.is_empty() => {
                        out.insert(std::mem::take(&mut name));
                        at_start = false;
                    }
                    _ => {}
                }
            }
            if !name.is_empty() {
                out.insert(name);
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.insert(name);
        }
    }
    out
}

#[test]
fn crate_refs_reads_every_form() {
    let r = crate_refs("use crate::plant::X;\nuse crate::{run::{A, B}, sample, timing::T};\nlet x = crate::rk4::Rk4::new(h);");
    let want: BTreeSet<String> = ["plant", "run", "sample", "timing", "rk4"]
        .map(String::from)
        .into();
    assert_eq!(r, want);
}

#[test]
fn skinbot_sim_modules_form_a_dag() {
    let src = workspace_root().join("crates/skinbot-sim/src");
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if name == "lib" {
            continue;
        }
        let mut files = Vec::new();
        if p.is_dir() {
            rust_files(&p, &mut files);
        } else {
            files.push(p.clone());
        }
        let deps = graph.entry(name.clone()).or_default();
        for f in files {
            deps.extend(crate_refs(&std::fs::read_to_string(f).unwrap()));
        }
        deps.remove(&name);
    }
    assert!(graph.len() >= 8, "modules: {:?}", graph.keys());
    let modules: BTreeSet<String> = graph.keys().cloned().collect();
    // a name lib.rs re-exports (`pub use plant::Plant;`) stands for its module, so that a
    // cycle through `use crate::Plant;` is seen too
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let mut reexport: BTreeMap<String, String> = BTreeMap::new();
    for line in lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub use "))
    {
        let Some((module, items)) = line.trim_end_matches(';').split_once("::") else {
            continue;
        };
        for item in items.trim_matches(|c| c == '{' || c == '}').split(',') {
            reexport.insert(item.trim().to_string(), module.to_string());
        }
    }
    assert_eq!(
        reexport.get("Plant").map(String::as_str),
        Some("plant"),
        "{reexport:?}"
    );
    for (name, deps) in graph.iter_mut() {
        let mapped: BTreeSet<String> = deps
            .iter()
            .map(|d| reexport.get(d).cloned().unwrap_or_else(|| d.clone()))
            .filter(|d| modules.contains(d) && d != name) // lib.rs items (NS_PER_S) are not modules
            .collect();
        *deps = mapped;
    }
    // depth-first search for a back edge
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) {
        match state.get(m) {
            Some(2) => return,
            Some(1) => panic!("import cycle: {} -> {m}", stack.join(" -> ")),
            _ => {}
        }
        state.insert(m.to_string(), 1);
        stack.push(m.to_string());
        for d in &graph[m] {
            visit(d, graph, state, stack);
        }
        stack.pop();
        state.insert(m.to_string(), 2);
    }
    let mut state = BTreeMap::new();
    for m in graph.keys() {
        visit(m, &graph, &mut state, &mut Vec::new());
    }
    // and the graph is not trivially empty: a scenario builds the runner (and the gait's
    // phases), the runner does not know scenarios; the metrics use the sample
    assert!(
        graph["scenario"].contains("run")
            && graph["gait"].contains("run")
            && !graph["run"].contains("scenario")
            && graph["metrics"].contains("sample"),
        "{graph:?}"
    );
}

/// The README's gallery: every file it links or shows exists, and every committed figure is
/// a PNG at the size the figures are drawn at (2000 × 1800, 2× for print), so a figure drawn
/// before a change of style cannot stay in the gallery unnoticed.
#[test]
fn the_readme_gallery_exists_at_the_promised_size() {
    let root = workspace_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let mut linked = 0;
    for part in readme.split("](").skip(1) {
        let target = part.split(')').next().unwrap_or("");
        if target.starts_with("docs/figures/") {
            assert!(
                root.join(target).is_file(),
                "README links {target}, which is missing"
            );
            linked += 1;
        }
    }
    assert!(linked >= 10, "the README shows {linked} figures");
    let mut figures = Vec::new();
    for dir in std::fs::read_dir(root.join("docs/figures")).unwrap() {
        let dir = dir.unwrap().path();
        if dir.is_dir() {
            for f in std::fs::read_dir(&dir).unwrap() {
                figures.push(f.unwrap().path());
            }
        }
    }
    for f in &figures {
        assert_eq!(
            f.extension().and_then(|e| e.to_str()),
            Some("png"),
            "{}: the gallery keeps PNGs (scripts/figures.sh)",
            f.display()
        );
        let file = std::fs::File::open(f).unwrap();
        let dec = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", f.display()));
        let info = dec.info();
        assert_eq!(
            (info.width, info.height),
            (2000, 1800),
            "{}: not drawn at 2× (run scripts/figures.sh)",
            f.display()
        );
    }
    assert!(
        figures.len() >= 15,
        "{} figures in docs/figures",
        figures.len()
    );
}
