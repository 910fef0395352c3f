//! Writing an output: a temporary file created exclusively beside the target, renamed onto it
//! when complete, removed on every error path and on the signals of
//! [`crate::signals::CLEANUP_SIGNALS`].

use std::ffi::OsString;
use std::fs::File;
use std::path::{Path, PathBuf};

use tempfile::{NamedTempFile, TempPath};

use crate::{signals, Error};

/// The OS's words for an I/O error, without the temporary path some errors carry.
fn os_message(e: &std::io::Error) -> String {
    if let Some(code) = e.raw_os_error() {
        return std::io::Error::from_raw_os_error(code).to_string();
    }
    // tempfile wraps the OS error together with the path
    let inner = e
        .get_ref()
        .and_then(|i| i.source())
        .and_then(|s| s.downcast_ref::<std::io::Error>());
    match (inner, e.kind()) {
        (Some(i), _) => os_message(i),
        (None, std::io::ErrorKind::NotFound) => "No such file or directory".into(),
        (None, std::io::ErrorKind::PermissionDenied) => "Permission denied".into(),
        (None, kind) => kind.to_string(),
    }
}

/// An output being written: a temporary file beside the target until [`Output::commit`].
pub struct Output {
    temp: Option<TempPath>,
    target: PathBuf,
}

impl Output {
    /// Creates the temporary file for `target` (exclusively, with a unique name in the
    /// target's directory) and returns it with the open file.
    pub fn create(target: &Path) -> Result<(Self, File), Error> {
        Self::create_with_suffix(target, ".partial".into())
    }

    fn create_with_suffix(target: &Path, suffix: OsString) -> Result<(Self, File), Error> {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        // "." + name + "." + 6 random + suffix must stay within 255 bytes: shorten the name
        let name = target.file_name().unwrap_or_default().to_string_lossy();
        let mut end = name.len().min(200);
        while !name.is_char_boundary(end) {
            end -= 1;
        }
        let mut prefix = OsString::from(".");
        prefix.push(name.get(..end).unwrap_or(""));
        prefix.push(".");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(&suffix);
        // the permissions a plain create gives (0666 less the umask), not tempfile's 0600
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        // created and registered under the lock: the signal handler removes it, or exits first
        let mut list = signals::live();
        let tmp = builder.tempfile_in(&dir).map_err(|e| {
            Error::Io(format!(
                "cannot create {}: {}",
                target.display(),
                os_message(&e)
            ))
        })?;
        let (file, temp) = NamedTempFile::into_parts(tmp);
        list.push(temp.to_path_buf());
        drop(list);
        Ok((
            Self {
                temp: Some(temp),
                target: target.to_path_buf(),
            },
            file,
        ))
    }

    /// The temporary file's path (for writers that open by path, such as plotters).
    pub fn temp_path(&self) -> &Path {
        self.temp.as_deref().unwrap_or(Path::new(""))
    }

    /// The target.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Renames the complete temporary file onto the target (replacing a regular file there).
    pub fn commit(mut self) -> Result<PathBuf, Error> {
        let temp = self
            .temp
            .take()
            .ok_or_else(|| Error::Io("output already committed".into()))?;
        let tp = temp.to_path_buf();
        let result = temp.persist(&self.target);
        signals::forget(&tp);
        result.map_err(|e| {
            Error::Io(format!(
                "cannot write {}: {}",
                self.target.display(),
                e.error
            ))
        })?;
        Ok(self.target.clone())
    }
}

impl Drop for Output {
    /// Not committed: the temporary file is removed (by `TempPath`).
    fn drop(&mut self) {
        if let Some(t) = self.temp.take() {
            signals::forget(&t);
            drop(t);
        }
    }
}

/// Writes `bytes` to `target` through a temporary file.
pub fn write_file(target: &Path, bytes: &[u8]) -> Result<PathBuf, Error> {
    use std::io::Write;
    let (out, mut file) = Output::create(target)?;
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(|e| Error::Io(format!("cannot write {}: {e}", target.display())))?;
    drop(file);
    out.commit()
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
    fn nothing_is_left_unless_committed() {
        let d = scratch("commit");
        let target = d.join("out.json");
        {
            let (o, _f) = Output::create(&target).unwrap();
            assert!(o.temp_path().exists());
        }
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            0,
            "dropped: removed"
        );
        // a symlink planted at a guessable name is not followed: the name is unique
        write_file(&target, b"one").unwrap();
        write_file(&target, b"two").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        assert!(crate::signals::live().is_empty());
    }
}
