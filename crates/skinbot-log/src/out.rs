//! The logger's output: its channels, the encoding of each message into the current batch,
//! the hand-over of batches to the writer thread (`file`), the live view's copy of every
//! message, and the end of the file. The scene modules write through it, and the
//! [`crate::Logger`] owns it.

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::JoinHandle;

use skinbot_files::Output;

use crate::encoding::{Encoding, LogMessage};
use crate::error::{Error, Result};
use crate::file::{Batch, BATCH_BYTES};
use crate::sink::Sink;

/// The channel ids of a log.
pub(crate) struct Channels {
    pub(crate) joint: u16,
    pub(crate) cartesian: u16,
    pub(crate) controller: u16,
    pub(crate) adhesion: u16,
    pub(crate) tf: u16,
    pub(crate) scene_static: u16,
    pub(crate) scene: u16,
    pub(crate) scene_path: u16,
    pub(crate) joint_states: u16,
    pub(crate) robot_description: u16,
    pub(crate) events: u16,
    pub(crate) log: u16,
    /// `/pil`, for `skinbot pil`.
    pub(crate) pil: Option<u16>,
    /// `/gait` and `/gait/phase`, for a walk.
    pub(crate) gait: Option<(u16, u16)>,
    /// `/scene/coverage` and `/inspection/coverage`, for an inspection.
    pub(crate) coverage: Option<(u16, u16)>,
    /// `/gait/margin`, for a walk.
    pub(crate) margin: Option<u16>,
}

/// Where the encoded messages go.
pub(crate) struct Out {
    /// The MCAP writer runs on its own thread (compression is most of a logged run's time,
    /// profiled); messages reach it in order, in batches.
    pub(crate) sink: Option<SyncSender<Batch>>,
    /// Emptied batches coming back from the writer thread, to be filled again (no
    /// reallocation, no fresh pages in the loop).
    pub(crate) spare: Receiver<Batch>,
    pub(crate) thread: Option<JoinHandle<Result<()>>>,
    pub(crate) batch: Batch,
    pub(crate) ch: Channels,
    /// The file being written (a temporary file until `finish` commits it).
    pub(crate) out: Option<Output>,
    pub(crate) seq: u32,
    pub(crate) encoding: Encoding,
    /// The live view the same messages go to (`run --live`).
    pub(crate) live: Option<Box<dyn Sink>>,
}

impl Out {
    /// Encodes `msg` on `channel` at `ns` into the batch (and sends it to the live view).
    pub(crate) fn write<M: LogMessage>(&mut self, channel: u16, ns: u64, msg: &M) -> Result<()> {
        let start = self.batch.data.len();
        msg.encode_to(self.encoding, &mut self.batch.data)?;
        if let Some(live) = self.live.as_mut() {
            live.publish(
                channel,
                ns,
                self.batch.data.get(start..).unwrap_or_default(),
            );
        }
        self.seq += 1;
        self.batch.push(channel, self.seq, ns);
        if self.batch.data.len() >= BATCH_BYTES {
            self.send()?;
        }
        Ok(())
    }

    /// Hands the batch to the writer thread.
    pub(crate) fn send(&mut self) -> Result<()> {
        if self.out.is_none() {
            // a live view alone: the messages went out as they were encoded
            self.batch.headers.clear();
            self.batch.data.clear();
            return Ok(());
        }
        let next = self.spare.try_recv().unwrap_or_else(|_| Batch::new());
        let batch = std::mem::replace(&mut self.batch, next);
        match &self.sink {
            Some(tx) if tx.send(batch).is_ok() => Ok(()),
            // the writer thread stopped: its error comes out of `finish`
            _ => Err(Error::Io("the log writer stopped".into())),
        }
    }

    /// Finishes the file (summary, indexes) and renames it to its final name (none for a
    /// live view alone). `error`, a sample's error met earlier, is returned instead; the
    /// partial file is then removed.
    pub(crate) fn finish(mut self, error: Option<Error>) -> Result<Option<PathBuf>> {
        let sent = match error {
            Some(e) => Err(e),
            None => self.send(),
        };
        if let Some(live) = self.live.take() {
            live.close();
        }
        if self.out.is_none() && self.thread.is_none() {
            return sent.map(|()| None);
        }
        drop(self.sink.take()); // closes the channel: the writer thread finishes the file
        let written = match self.thread.take().map(JoinHandle::join) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(Error::Io("the log writer thread panicked".into())),
            None => Err(Error::Io("the log writer was not running".into())),
        };
        // the writer's own error explains a failed send better than the send does
        let out = self.out.take();
        match (written.and(sent), out) {
            (Ok(()), Some(out)) => Ok(Some(out.commit()?)),
            (Ok(()), None) => Err(Error::Io("the log was already finished".into())),
            // dropping the Output removes the temporary file
            (Err(e), _) => Err(e),
        }
    }
}

impl Drop for Out {
    /// An output dropped without [`Out::finish`] (an error on the way) stops its writer,
    /// then its [`Output`] removes the temporary file: no half-written log is left behind.
    fn drop(&mut self) {
        if let Some(t) = self.thread.take() {
            drop(self.sink.take());
            let _ = t.join();
        }
        drop(self.out.take());
        if let Some(live) = self.live.take() {
            live.close();
        }
    }
}
