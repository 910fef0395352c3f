//! Helpers shared by the workspace tests.

pub mod figure;
pub mod gdb;

/// The JSON document in the file at `p` (a summary a test had written).
pub fn json(p: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}
