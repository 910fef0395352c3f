//! A log file streamed once through the `mcap` crate's sans-io reader, never read whole: the
//! reader asks for bytes, the file gives them, and each message is handed on as it comes.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use mcap::sans_io::{LinearReaderOptions, MessageReadEvent, MessageReader};

use crate::error::{Error, Result};

/// Largest MCAP record read, bytes: skinbot's largest is the scenario attachment (at most
/// 1 MiB) and its chunks are 512 KiB.
pub const MAX_RECORD: usize = 32 << 20;

/// An MCAP file being read, message by message.
pub(crate) struct Stream {
    file: BufReader<File>,
    reader: MessageReader,
    /// The file as errors name it.
    pub(crate) shown: String,
}

impl Stream {
    /// Opens the log at `path` (a regular file).
    pub(crate) fn open(path: &Path) -> Result<Stream> {
        let shown = path.display().to_string();
        let file = skinbot_files::open_regular(path)
            .map_err(|e| Error::Io(format!("cannot read {shown}: {e}")))?;
        // no record, and no chunk buffer, larger than MAX_RECORD: a corrupt or crafted size
        // field is an error, not an allocation of exabytes
        let options = LinearReaderOptions::default().with_record_length_limit(MAX_RECORD);
        Ok(Stream {
            file: BufReader::with_capacity(1 << 16, file),
            reader: MessageReader::new_with_options(options),
            shown,
        })
    }

    /// An error of the file's content.
    pub(crate) fn bad(&self, what: String) -> Error {
        Error::Input(format!("{}: {what}", self.shown))
    }

    /// Hands each next message to `f` until `f` returns something, which this returns;
    /// `None` at the end of the file.
    pub(crate) fn until<T>(
        &mut self,
        mut f: impl FnMut(&mcap::Message<'_>) -> Result<Option<T>>,
    ) -> Result<Option<T>> {
        while let Some(event) = self.reader.next_event() {
            let event = event.map_err(|e| {
                Error::Input(format!("{}: not a valid MCAP file ({e})", self.shown))
            })?;
            match event {
                MessageReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n.min(1 << 24));
                    let got = self
                        .file
                        .read(buf)
                        .map_err(|e| Error::Io(format!("cannot read {}: {e}", self.shown)))?;
                    self.reader.notify_read(got);
                    if got == 0 {
                        return Err(
                            self.bad("truncated MCAP file (it ends before its footer)".into())
                        );
                    }
                }
                MessageReadEvent::Message(m) => {
                    if let Some(t) = f(&m)? {
                        return Ok(Some(t));
                    }
                }
            }
        }
        Ok(None)
    }
}
