//! Helpers shared by the workspace tests.

pub mod figure;
pub mod gdb;

/// The JSON document in the file at `p` (a summary a test had written).
pub fn json(p: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Copies the MCAP log `src` to `dst` without its attachments (the scenario's TOML and the
/// URDF): every message on its channel and every metadata record, rewritten by the `mcap`
/// crate. Returns the names of the attachments left out.
pub fn without_attachments(src: &std::path::Path, dst: &std::path::Path) -> Vec<String> {
    use mcap::records::Record;
    let bytes = std::fs::read(src).unwrap();
    let file = std::io::BufWriter::new(std::fs::File::create(dst).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let mut removed = Vec::new();
    for record in mcap::read::LinearReader::new(&bytes).unwrap() {
        match record.unwrap() {
            Record::Attachment { header, .. } => removed.push(header.name),
            Record::Metadata(m) => w.write_metadata(&m).unwrap(),
            _ => {}
        }
    }
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        w.write(&m.unwrap()).unwrap();
    }
    w.finish().unwrap();
    removed
}
