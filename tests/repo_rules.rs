//! Rules of the source tree that review alone does not keep: no source file in `crates/`
//! longer than 500 lines; the modules of every crate form a DAG (no module imports one that
//! imports it back, directly or through others); the crates depend on each other only
//! downwards (from `cargo metadata`), with argument parsing and progress bars in the command
//! line alone; no library prints; the README's gallery is there.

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

/// The module graph of one crate: each top-level module (a file or a directory of
/// `src/`, all its files together) and the top-level modules it names. `crate::m` paths
/// count, and so do `super::m` paths in a top-level file (whose parent is the crate root); a
/// name the crate root re-exports (`pub use plant::Plant;`) stands for its module, so that
/// a cycle through `use crate::Plant;` is seen too.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let root_file = ["lib.rs", "main.rs"]
        .iter()
        .map(|f| src.join(f))
        .find(|p| p.is_file())
        .expect("a crate root");
    for e in std::fs::read_dir(src).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if name == "lib" || name == "main" {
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
            // code only: a doc link to another module ([`crate::dynamics`]) is no import
            let text: String = std::fs::read_to_string(&f)
                .unwrap()
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n");
            deps.extend(crate_refs(&text));
            let top_level = f.parent() == Some(src)
                || f.file_name().is_some_and(|n| n == "mod.rs")
                    && f.parent().and_then(Path::parent) == Some(src);
            if top_level {
                deps.extend(crate_refs(&text.replace("super::", "crate::")));
            }
        }
        deps.remove(&name);
    }
    let modules: BTreeSet<String> = graph.keys().cloned().collect();
    let root = std::fs::read_to_string(root_file).unwrap();
    let mut reexport: BTreeMap<String, String> = BTreeMap::new();
    for line in root
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub use "))
    {
        let Some((module, items)) = line.trim_end_matches(';').split_once("::") else {
            continue;
        };
        for item in items.trim_matches(|c| c == '{' || c == '}').split(',') {
            let item = item.trim();
            let item = item.rsplit("::").next().unwrap_or(item);
            reexport.insert(item.to_string(), module.to_string());
        }
    }
    for (name, deps) in graph.iter_mut() {
        let mapped: BTreeSet<String> = deps
            .iter()
            .map(|d| reexport.get(d).cloned().unwrap_or_else(|| d.clone()))
            .filter(|d| modules.contains(d) && d != name) // root items (NS_PER_S) are not modules
            .collect();
        *deps = mapped;
    }
    graph
}

/// A cycle of `graph` (`a -> b -> a`), or none: a depth-first search for a back edge.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match state.get(m) {
            Some(2) => return None,
            Some(1) => {
                let from = stack.iter().position(|s| s == m).unwrap_or(0);
                let mut cycle = stack[from..].to_vec();
                cycle.push(m.to_string());
                return Some(cycle);
            }
            _ => {}
        }
        state.insert(m.to_string(), 1);
        stack.push(m.to_string());
        for d in graph.get(m).into_iter().flatten() {
            if let Some(c) = visit(d, graph, state, stack) {
                return Some(c);
            }
        }
        stack.pop();
        state.insert(m.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    graph
        .keys()
        .find_map(|m| visit(m, graph, &mut state, &mut Vec::new()))
}

/// Every crate of `crates/`.
fn crate_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(workspace_root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.sort();
    dirs
}

#[test]
fn the_modules_of_every_crate_form_a_dag() {
    let dirs = crate_dirs();
    assert!(dirs.len() >= 9, "{dirs:?}");
    for dir in &dirs {
        let graph = module_graph(&dir.join("src"));
        if let Some(c) = find_cycle(&graph) {
            panic!("{}: import cycle {}", dir.display(), c.join(" -> "));
        }
    }
    // the graphs are not trivially empty: in the simulator the runner and the metrics use the
    // sample; a walk runs phases, not the other way round; in the log the writer uses the
    // scenes, which write through `out`; the core's faults name the limit
    let sim = module_graph(&workspace_root().join("crates/skinbot-sim/src"));
    assert!(
        sim["run"].contains("sample") && sim["metrics"].contains("sample"),
        "{sim:?}"
    );
    let run = module_graph(&workspace_root().join("crates/skinbot-run/src"));
    assert!(
        run["walk"].contains("phase") && !run["phase"].contains("walk"),
        "{run:?}"
    );
    let log = module_graph(&workspace_root().join("crates/skinbot-log/src"));
    assert!(
        log["writer"].contains("scene")
            && log["scene"].contains("out")
            && !log["scene"].contains("writer"),
        "{log:?}"
    );
    let core = module_graph(&workspace_root().join("crates/skinbot-core/src"));
    assert!(
        core["fault"].contains("limit") && core["adhesion"].contains("fault"),
        "{core:?}"
    );
}

#[test]
fn a_planted_cycle_is_found() {
    let g = |edges: &[(&str, &str)]| {
        let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (a, b) in edges {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    assert_eq!(find_cycle(&g(&[("a", "b"), ("b", "c"), ("a", "c")])), None);
    let c = find_cycle(&g(&[("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")])).unwrap();
    assert_eq!(c.first(), c.last());
    assert_eq!(c.len(), 4, "{c:?}");
    // and the graph of real files: a module naming the crate root's re-export of another
    // module, which names it back, is a cycle
    let dir = std::env::temp_dir().join(format!("skinbot-rules-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("d")).unwrap();
    std::fs::write(
        src.join("lib.rs"),
        "mod a;\nmod b;\nmod d;\npub use b::Thing;\n",
    )
    .unwrap();
    std::fs::write(src.join("a.rs"), "use crate::Thing;\n").unwrap();
    std::fs::write(
        src.join("b.rs"),
        "pub struct Thing;\nfn f() { super::d::g() }\n",
    )
    .unwrap();
    std::fs::write(src.join("d/mod.rs"), "mod e;\n").unwrap();
    std::fs::write(src.join("d/e.rs"), "use crate::a;\nuse super::e;\n").unwrap();
    let graph = module_graph(&src);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(graph["a"], ["b".to_string()].into(), "{graph:?}");
    assert_eq!(graph["b"], ["d".to_string()].into(), "{graph:?}");
    assert_eq!(graph["d"], ["a".to_string()].into(), "{graph:?}");
    let c = find_cycle(&graph).expect("a -> b -> d -> a");
    assert_eq!(c.len(), 4, "{c:?}");
}

/// The skinbot crates each crate may depend on (normal dependencies): the layers point down,
/// and the command line is the only crate on top.
const ALLOWED: &[(&str, &[&str])] = &[
    ("skinbot-core", &[]),
    ("skinbot-files", &[]),
    ("skinbot-sim", &["skinbot-core"]),
    (
        "skinbot-scenario",
        &["skinbot-core", "skinbot-sim", "skinbot-files"],
    ),
    // running: the loop, walks and inspections, what a run reports
    (
        "skinbot-run",
        &[
            "skinbot-core",
            "skinbot-sim",
            "skinbot-scenario",
            "skinbot-log",
        ],
    ),
    (
        "skinbot-sweep",
        &[
            "skinbot-scenario",
            "skinbot-run",
            "skinbot-table",
            "skinbot-files",
        ],
    ),
    // the log is a format: the simulator's types in, messages out; no scenario file
    (
        "skinbot-log",
        &["skinbot-core", "skinbot-sim", "skinbot-files"],
    ),
    // a typed table, as Parquet and CSV: a sweep's rows, what its figures draw
    ("skinbot-table", &["skinbot-files"]),
    ("skinbot-live", &["skinbot-log"]),
    // the PIL protocol, no_std (the firmware builds it), and the host's side of it
    ("skinbot-pil", &["skinbot-core"]),
    (
        "skinbot-pil-host",
        &[
            "skinbot-pil",
            "skinbot-sim",
            "skinbot-scenario",
            "skinbot-run",
            "skinbot-log",
            "skinbot-files",
        ],
    ),
    // figures from a log (or the samples a log is made of) and from a table alone
    (
        "skinbot-plot",
        &[
            "skinbot-core",
            "skinbot-sim",
            "skinbot-log",
            "skinbot-table",
            "skinbot-files",
        ],
    ),
    (
        "skinbot-cli",
        &[
            "skinbot-core",
            "skinbot-files",
            "skinbot-sim",
            "skinbot-scenario",
            "skinbot-run",
            "skinbot-sweep",
            "skinbot-log",
            "skinbot-live",
            "skinbot-plot",
            "skinbot-pil-host",
        ],
    ),
    // the Python package's native module, beside the command line: another shell over the
    // same libraries
    (
        "skinbot-py",
        &[
            "skinbot-core",
            "skinbot-sim",
            "skinbot-scenario",
            "skinbot-run",
            "skinbot-sweep",
            "skinbot-log",
        ],
    ),
];

/// Crates only the command line may use: argument parsing and terminal progress.
const CLI_ONLY: &[&str] = &["clap", "indicatif"];

/// The normal dependencies of each workspace member, from `cargo metadata`'s JSON.
fn normal_deps(metadata: &serde_json::Value) -> BTreeMap<String, BTreeSet<String>> {
    let mut out = BTreeMap::new();
    for p in metadata["packages"].as_array().unwrap() {
        let deps = p["dependencies"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| d["kind"].is_null())
            .map(|d| d["name"].as_str().unwrap().to_string())
            .collect();
        out.insert(p["name"].as_str().unwrap().to_string(), deps);
    }
    out
}

/// Every dependency that breaks the layering: a skinbot crate a crate may not use, a crate
/// that is not in [`ALLOWED`], or a command-line crate below the command line.
fn forbidden_edges(deps: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let mut bad = Vec::new();
    for (krate, uses) in deps {
        if !krate.starts_with("skinbot-")
            || krate == "skinbot-bench"
            || krate == "skinbot-workspace"
        {
            continue;
        }
        let Some((_, allowed)) = ALLOWED.iter().find(|(k, _)| k == krate) else {
            bad.push(format!("{krate} is not in the layering"));
            continue;
        };
        for d in uses {
            if d.starts_with("skinbot-") && !allowed.contains(&d.as_str()) {
                bad.push(format!("{krate} -> {d}"));
            }
            if krate != "skinbot-cli" && CLI_ONLY.contains(&d.as_str()) {
                bad.push(format!(
                    "{krate} -> {d} (only the command line parses arguments and draws progress)"
                ));
            }
        }
    }
    bad
}

/// The workspace's metadata (`cargo metadata --no-deps`).
fn metadata() -> serde_json::Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(workspace_root())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The skinbot crates `krate` depends on at any depth, through dependencies of every kind
/// (normal, dev, build): what `cargo tree -p KRATE` shows of the workspace.
fn below(metadata: &serde_json::Value, krate: &str) -> BTreeSet<String> {
    let mut edges: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for p in metadata["packages"].as_array().unwrap() {
        let deps = p["dependencies"].as_array().unwrap().iter();
        edges.insert(
            p["name"].as_str().unwrap().to_string(),
            deps.map(|d| d["name"].as_str().unwrap().to_string())
                .filter(|d| d.starts_with("skinbot-"))
                .collect(),
        );
    }
    let mut seen = BTreeSet::new();
    let mut todo = vec![krate.to_string()];
    while let Some(k) = todo.pop() {
        for d in edges.get(&k).into_iter().flatten() {
            if seen.insert(d.clone()) {
                todo.push(d.clone());
            }
        }
    }
    seen
}

#[test]
fn the_log_and_the_figures_have_no_scenario_or_sweep_below_them() {
    let meta = metadata();
    for krate in ["skinbot-log", "skinbot-plot"] {
        let tree = below(&meta, krate);
        for banned in ["skinbot-scenario", "skinbot-sweep", "skinbot-run"] {
            assert!(
                !tree.contains(banned),
                "{krate} depends on {banned}: {tree:?}"
            );
        }
    }
    // the walk sees through a crate: plot -> log -> sim -> core
    let plot = below(&meta, "skinbot-plot");
    assert!(
        plot.contains("skinbot-core") && plot.contains("skinbot-sim"),
        "{plot:?}"
    );
    // and the command line has everything below it
    assert!(below(&meta, "skinbot-cli").contains("skinbot-scenario"));
}

#[test]
fn crate_dependencies_point_down() {
    let meta = metadata();
    let deps = normal_deps(&meta);
    for (krate, _) in ALLOWED {
        assert!(
            deps.contains_key(*krate),
            "{krate} is not a workspace member"
        );
    }
    assert_eq!(forbidden_edges(&deps), Vec::<String>::new());
    // the table itself is a layering: no crate may use one that may use it
    for (k, allowed) in ALLOWED {
        for a in *allowed {
            let (_, below) = ALLOWED.iter().find(|(x, _)| x == a).unwrap();
            assert!(!below.contains(k), "{k} and {a} may use each other");
        }
    }
    // a planted upward edge, and clap below the command line, are refused
    let mut planted = deps.clone();
    planted
        .get_mut("skinbot-sim")
        .unwrap()
        .insert("skinbot-log".into());
    planted
        .get_mut("skinbot-log")
        .unwrap()
        .insert("clap".into());
    let bad = forbidden_edges(&planted);
    assert!(
        bad.contains(&"skinbot-sim -> skinbot-log".to_string()),
        "{bad:?}"
    );
    assert!(
        bad.iter().any(|b| b.starts_with("skinbot-log -> clap")),
        "{bad:?}"
    );
}

/// What writes to the terminal (libraries return values and take callbacks instead).
const PRINTS: &[&str] = &[
    "println!",
    "print!(",
    "eprintln!",
    "eprint!(",
    "dbg!",
    "stdout()",
    "stderr()",
];

#[test]
fn no_library_writes_to_stdout_or_stderr() {
    let mut found = Vec::new();
    for dir in crate_dirs() {
        if dir.ends_with("skinbot-cli") {
            continue;
        }
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        for f in files {
            for (i, line) in std::fs::read_to_string(&f).unwrap().lines().enumerate() {
                let code = line.trim_start();
                if code.starts_with("//") {
                    continue; // documentation (an example's println! is the caller's)
                }
                if PRINTS.iter().any(|p| code.contains(p)) {
                    found.push(format!("{}:{}: {code}", f.display(), i + 1));
                }
            }
        }
    }
    assert!(found.is_empty(), "{found:#?}");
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
