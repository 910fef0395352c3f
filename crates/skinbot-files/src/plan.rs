//! The files one command reads and writes, checked together before it runs.

use std::path::{Path, PathBuf};

use crate::Error;

/// The identity of an existing file (device and inode), to tell two names of one file apart.
#[cfg(unix)]
fn identity(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(path: &Path) -> Option<PathBuf> {
    std::fs::canonicalize(path).ok()
}

/// The absolute form of a path that may not exist yet: its directory canonicalised when it
/// exists, else the path made absolute and cleaned of `.` and `..` (so `a/../b.mcap` and
/// `b.mcap` are one target either way).
fn absolute(path: &Path) -> Option<PathBuf> {
    use std::path::Component;
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Ok(d) = std::fs::canonicalize(dir) {
        return Some(d.join(name));
    }
    let mut out = PathBuf::new();
    for c in std::env::current_dir().ok()?.join(path).components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    Some(out)
}

/// The files one command reads and writes, checked together before it runs.
#[derive(Default)]
pub struct Plan {
    inputs: Vec<PathBuf>,
    outputs: Vec<(String, PathBuf)>,
}

impl Plan {
    /// A plan for a command that reads `inputs`.
    pub fn reading(inputs: &[&Path]) -> Self {
        Self {
            inputs: inputs.iter().map(|p| p.to_path_buf()).collect(),
            outputs: Vec::new(),
        }
    }

    /// Checks a directory outputs go into (given by `flag`): it must be a directory or not
    /// exist yet.
    pub fn directory(&self, flag: &str, dir: &Path) -> Result<(), Error> {
        match std::fs::metadata(dir) {
            Ok(m) if !m.is_dir() => Err(Error::Input(format!(
                "{flag} {}: exists and is not a directory",
                dir.display()
            ))),
            _ => Ok(()),
        }
    }

    /// Adds the output `path`, named `what` in errors (`-o`, `--summary`, `figure`), after
    /// checking it against the inputs and the outputs added before.
    pub fn output(&mut self, what: &str, path: &Path) -> Result<(), Error> {
        let shown = path.display();
        let bad = |why: String| Error::Input(format!("{what} {shown}: {why}"));
        let text = path.as_os_str().to_string_lossy();
        let dotted = text == "." || text == ".." || text.ends_with("/.") || text.ends_with("/..");
        if text.is_empty() || text.ends_with('/') || dotted || path.file_name().is_none() {
            return Err(bad("must name a file, not a directory".into()));
        }
        if let Ok(m) = std::fs::metadata(path) {
            if !m.is_file() {
                let kind = if m.is_dir() {
                    "a directory"
                } else {
                    "not a regular file (a device, FIFO or socket)"
                };
                return Err(bad(format!(
                    "exists and is {kind}; skinbot replaces only regular files"
                )));
            }
            for input in &self.inputs {
                if identity(input).is_some() && identity(input) == identity(path) {
                    return Err(bad(format!(
                        "is the input {}; choose another output file",
                        input.display()
                    )));
                }
            }
        }
        let abs = absolute(path);
        for (other, p) in &self.outputs {
            let same = (abs.is_some() && abs == absolute(p))
                || (identity(p).is_some() && identity(p) == identity(path));
            if same {
                return Err(bad(format!(
                    "is also the {other} output; give each output its own file"
                )));
            }
        }
        self.outputs.push((what.to_string(), path.to_path_buf()));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("skinbot-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn plans_refuse_what_must_not_be_replaced() {
        let d = scratch("plan");
        let input = d.join("s.toml");
        std::fs::write(&input, "x").unwrap();
        let mut p = Plan::reading(&[&input]);
        assert!(p.output("-o", &d).is_err(), "a directory");
        assert!(p.output("-o", &d.join("x/")).is_err(), "a trailing slash");
        let e = p.output("-o", &input).unwrap_err().to_string();
        assert!(e.contains("is the input"), "{e}");
        // another name of the input (a hard link) is the input too
        std::fs::hard_link(&input, d.join("link.toml")).unwrap();
        assert!(p.output("-o", &d.join("link.toml")).is_err());
        p.output("-o", &d.join("a.mcap")).unwrap();
        let e = p
            .output("--summary", &d.join("sub/../a.mcap"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("also the -o output"), "{e}");
        p.output("--summary", &d.join("a.json")).unwrap();
        #[cfg(unix)]
        assert!(p.output("-o", Path::new("/dev/null")).is_err(), "a device");
    }
}
