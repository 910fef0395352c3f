//! Opening an input file without being stalled or fooled by what it is.

use std::fs::File;
use std::path::Path;

/// Opens `path` for reading if it is a regular file. The type is checked before the open
/// (`stat` does not block on a FIFO, `open` does) and again on the open file, and on Linux
/// the open is non-blocking, so a FIFO swapped in between cannot stall the caller either.
/// The error is the OS's words or "not a regular file ...", without the path.
pub fn open_regular(path: &Path) -> Result<File, String> {
    let not_regular = || "not a regular file (a directory, device or FIFO)".to_string();
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err(not_regular());
    }
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(0o4000); // O_NONBLOCK
    }
    let f = opts.open(path).map_err(|e| e.to_string())?;
    match f.metadata() {
        Ok(m) if m.is_file() => Ok(f),
        _ => Err(not_regular()),
    }
}
