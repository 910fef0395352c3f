//! The MCAP file's side of the logger: batches of encoded messages, the writer thread that
//! writes them, and the records besides messages (metadata, attachments).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Writer};

use crate::error::{Context, Error, Io, Result};
use crate::spec::{About, LogSpec, Subject};
use crate::URDF;

/// Messages bound for the writer thread, in order.
pub(crate) struct Batch {
    pub(crate) headers: Vec<(MessageHeader, usize)>,
    pub(crate) data: Vec<u8>,
}

/// A batch is sent to the writer when it holds this many bytes of messages.
pub(crate) const BATCH_BYTES: usize = 256 * 1024;
/// Batches in flight to the writer thread at most.
pub(crate) const BATCHES: usize = 4;

impl Batch {
    /// An empty batch with room for [`BATCH_BYTES`] and the largest message after it.
    pub(crate) fn new() -> Self {
        Batch {
            headers: Vec::with_capacity(BATCH_BYTES / 64),
            data: Vec::with_capacity(BATCH_BYTES + (64 << 10)),
        }
    }

    /// Records the header of the message just serialised onto the end of `data`.
    pub(crate) fn push(&mut self, channel_id: u16, sequence: u32, ns: u64) {
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.headers.push((header, self.data.len()));
    }
}

/// The writer thread: writes every batch in order, then finishes and flushes the file.
pub(crate) fn write_batches(
    mut w: Writer<BufWriter<File>>,
    rx: std::sync::mpsc::Receiver<Batch>,
    back: std::sync::mpsc::SyncSender<Batch>,
) -> Result<()> {
    for mut batch in rx {
        let mut start = 0;
        for (header, end) in &batch.headers {
            let bytes = batch.data.get(start..*end).unwrap_or_default();
            w.write_to_known_channel(header, bytes).io()?;
            start = *end;
        }
        batch.headers.clear();
        batch.data.clear();
        // back to the logger to be filled again (dropped if it has enough spares)
        let _ = back.try_send(batch);
    }
    w.finish().io().context("cannot finish the MCAP file")?;
    w.into_inner()
        .into_inner()
        .map_err(|e| Error::Io(format!("cannot flush the MCAP file: {}", e.error())))?;
    Ok(())
}

/// The records of a file besides messages: the metadata and the attachments (the scenario,
/// the URDF).
pub(crate) fn write_records(
    w: &mut Writer<BufWriter<File>>,
    about: &About<'_>,
    subject: Subject<'_>,
    controller: &'static str,
    spec: LogSpec<'_>,
) -> Result<()> {
    let (every, encoding) = (spec.every.max(1), spec.encoding);
    let mut meta = BTreeMap::new();
    meta.insert(
        "skinbot_version".to_string(),
        env!("CARGO_PKG_VERSION").to_string(),
    );
    meta.insert("scenario".to_string(), about.name.to_string());
    meta.insert("scenario_toml".to_string(), about.source.to_string());
    // `compare` runs the scenario with both controllers: say which one this log holds
    let description = if about.own_controller == controller {
        about.description.to_string()
    } else {
        format!(
            "{} (run with the {controller} controller by skinbot compare; the scenario's own is {})",
            about.description, about.own_controller
        )
    };
    meta.insert("description".to_string(), description);
    meta.insert("controller".to_string(), controller.to_string());
    meta.insert(
        "encoding".to_string(),
        encoding.message_encoding().to_string(),
    );
    let (duration_s, rate_hz, substeps) = match subject {
        Subject::Plane { plane, .. } => {
            let t = plane.timing;
            (t.duration_s(), t.control_rate_hz(), t.substeps())
        }
        Subject::Walk(m) => {
            meta.insert("mission".to_string(), "true".to_string());
            meta.insert("phases".to_string(), m.phases.len().to_string());
            meta.insert(
                "fuselage_radius_m".to_string(),
                m.walk.fuselage.radius().to_string(),
            );
            let phase_s = m.walk.durations.iter().sum::<f64>() + m.walk.settle_s;
            (phase_s * m.phases.len() as f64, m.walk.rate_hz, 1)
        }
    };
    meta.insert("duration_s".to_string(), duration_s.to_string());
    meta.insert("control_rate_hz".to_string(), rate_hz.to_string());
    meta.insert(
        "log_rate_hz".to_string(),
        (u64::from(rate_hz) / every).to_string(),
    );
    meta.insert("substeps".to_string(), substeps.to_string());
    w.write_metadata(&Metadata {
        name: "skinbot".to_string(),
        metadata: meta,
    })
    .io()?;
    w.attach(&Attachment {
        log_time: 0,
        create_time: 0,
        name: format!("{}.toml", about.name),
        media_type: "application/toml".to_string(),
        data: std::borrow::Cow::Borrowed(about.source.as_bytes()),
    })
    .io()?;
    w.attach(&Attachment {
        log_time: 0,
        create_time: 0,
        name: "skinbot.urdf".to_string(),
        media_type: "application/xml".to_string(),
        data: std::borrow::Cow::Borrowed(URDF.as_bytes()),
    })
    .io()?;
    Ok(())
}
