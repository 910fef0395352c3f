//! An inspection's `/inspection/coverage` read back: the `foxglove.Grid` of every target
//! cell, decoded from its own field table (any offsets, either encoding) and checked, so a
//! crafted grid is an error and never an out-of-bounds read.

use foxglove::messages::{packed_element_field::NumericType, Grid};

use crate::encoding::Encoding;
use crate::error::{Error, Result};

/// Most cells a grid read back may hold (the planner's own limit on a target).
pub const MAX_GRID_CELLS: usize = 10_000_000;

/// Every target cell of an inspection at its end, on the skin unrolled.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedCoverage {
    /// Log time, ns.
    pub time_ns: u64,
    /// The first cell's corner: station s (m) and arc length c = R φ (m).
    pub origin: (f64, f64),
    /// Cell size along s and c, m.
    pub cell: (f64, f64),
    /// Cells along s (the grid's columns) and round the ring (its rows).
    pub size: (usize, usize),
    /// Each cell's kind (0 kept out, 1 unreachable, 2 owed to a person, 3 reachable),
    /// passes and whether two stripes saw it; row-major, c outer: index j × size.0 + i.
    pub kind: Vec<u8>,
    /// See `kind`.
    pub passes: Vec<u16>,
    /// See `kind`.
    pub overlap: Vec<bool>,
}

fn bad(what: String) -> Error {
    Error::Input(format!("/inspection/coverage: {what}"))
}

/// Decodes the message `data` of `/inspection/coverage` in `encoding`.
pub(crate) fn decode(encoding: Encoding, data: &[u8], time_ns: u64) -> Result<LoggedCoverage> {
    let g: Grid = match encoding {
        Encoding::Protobuf => {
            prost::Message::decode(data).map_err(|e| bad(format!("bad protobuf: {e}")))?
        }
        Encoding::Json => {
            // Foxglove's JSON writes a field's type as its number; the crate reads the name
            let mut v: serde_json::Value =
                serde_json::from_slice(data).map_err(|e| bad(format!("bad JSON: {e}")))?;
            if let Some(fields) = v.get_mut("fields").and_then(|f| f.as_array_mut()) {
                for f in fields {
                    if let Some(n) = f.get("type").and_then(serde_json::Value::as_i64) {
                        let name = i32::try_from(n)
                            .ok()
                            .and_then(|n| NumericType::try_from(n).ok())
                            .map_or("?", |t| t.as_str_name());
                        f["type"] = name.into();
                    }
                }
            }
            serde_json::from_value(v).map_err(|e| bad(format!("bad JSON: {e}")))?
        }
    };
    from_grid(&g, time_ns)
}

fn from_grid(g: &Grid, time_ns: u64) -> Result<LoggedCoverage> {
    let field = |name: &str, t: NumericType, width: u32| -> Result<u32> {
        let f = g
            .fields
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| bad(format!("no field {name}")))?;
        if f.r#type != t as i32 {
            return Err(bad(format!("field {name} is not {}", t.as_str_name())));
        }
        if u64::from(f.offset) + u64::from(width) > u64::from(g.cell_stride) {
            return Err(bad(format!(
                "field {name} at offset {} does not fit a cell of {} bytes",
                f.offset, g.cell_stride
            )));
        }
        Ok(f.offset)
    };
    let kind_at = field("kind", NumericType::Uint8, 1)? as usize;
    let passes_at = field("passes", NumericType::Uint16, 2)? as usize;
    let overlap_at = field("overlap", NumericType::Uint8, 1)? as usize;
    let (columns, stride) = (g.column_count as usize, g.cell_stride as usize);
    if columns == 0 || stride == 0 || g.row_stride as usize != columns * stride {
        return Err(bad(format!(
            "{columns} columns of {stride} bytes in rows of {}",
            g.row_stride
        )));
    }
    let row = columns * stride;
    if !g.data.len().is_multiple_of(row) {
        return Err(bad(format!(
            "{} bytes are not whole rows of {row}",
            g.data.len()
        )));
    }
    let rows = g.data.len() / row;
    if rows * columns > MAX_GRID_CELLS {
        return Err(bad(format!(
            "{} cells, more than {MAX_GRID_CELLS}",
            rows * columns
        )));
    }
    let cell = g.cell_size.map_or((f64::NAN, f64::NAN), |c| (c.x, c.y));
    let origin = g
        .pose
        .and_then(|p| p.position)
        .map_or((f64::NAN, f64::NAN), |p| (p.x, p.y));
    let ok = |v: f64| v.is_finite();
    if !(ok(cell.0) && ok(cell.1) && cell.0 > 0.0 && cell.1 > 0.0 && ok(origin.0) && ok(origin.1)) {
        return Err(bad(format!(
            "cell size {cell:?} and origin {origin:?} must be finite (and the size > 0)"
        )));
    }
    let n = rows * columns;
    let (mut kind, mut passes, mut overlap) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for c in g.data.chunks_exact(stride) {
        let k = c[kind_at];
        if k > 3 {
            return Err(bad(format!("a cell of kind {k}: the kinds are 0 to 3")));
        }
        kind.push(k);
        passes.push(u16::from_le_bytes([c[passes_at], c[passes_at + 1]]));
        overlap.push(c[overlap_at] != 0);
    }
    Ok(LoggedCoverage {
        time_ns,
        origin,
        cell,
        size: (columns, rows),
        kind,
        passes,
        overlap,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::{PackedElementField, Pose, Vector2, Vector3};

    /// A grid of 2 × 3 cells as the logger lays them out (cell stride 8): kinds, passes.
    fn grid(kinds: [u8; 6], passes: [u16; 6]) -> Grid {
        let mut data = Vec::new();
        for (k, p) in kinds.iter().zip(passes) {
            data.extend([0, 0, 0, 255]);
            data.extend(p.to_le_bytes());
            data.extend([*k, 0]);
        }
        let field = |name: &str, offset: u32, t: NumericType| PackedElementField {
            name: name.into(),
            offset,
            r#type: t as i32,
        };
        Grid {
            timestamp: None,
            frame_id: "fuselage".into(),
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: 0.5,
                    y: -1.0,
                    z: -2.5,
                }),
                orientation: None,
            }),
            column_count: 2,
            cell_size: Some(Vector2 { x: 0.01, y: 0.02 }),
            row_stride: 16,
            cell_stride: 8,
            fields: vec![
                field("passes", 4, NumericType::Uint16),
                field("kind", 6, NumericType::Uint8),
                field("overlap", 7, NumericType::Uint8),
            ],
            data: data.into(),
        }
    }

    /// Cells are read by their fields' offsets, row by row; the JSON of the same grid (its
    /// field types as numbers, as the log writes them) reads the same.
    #[test]
    fn a_grid_reads_back_by_its_fields() {
        let g = grid([0, 1, 2, 3, 3, 3], [0, 0, 1, 2, 300, 0]);
        let c = from_grid(&g, 7).unwrap();
        assert_eq!(
            (c.size, c.origin, c.cell),
            ((2, 3), (0.5, -1.0), (0.01, 0.02))
        );
        assert_eq!(c.kind, vec![0, 1, 2, 3, 3, 3]);
        assert_eq!(c.passes, vec![0, 0, 1, 2, 300, 0]);
        let mut buf = Vec::new();
        crate::encoding::LogMessage::encode_to(&g, crate::Encoding::Json, &mut buf).unwrap();
        assert!(
            String::from_utf8_lossy(&buf).contains("\"type\":3"),
            "numbers"
        );
        assert_eq!(decode(Encoding::Json, &buf, 7).unwrap(), c);
        let mut buf = Vec::new();
        prost::Message::encode(&g, &mut buf).unwrap();
        assert_eq!(decode(Encoding::Protobuf, &buf, 7).unwrap(), c);
    }

    /// A crafted grid is an error naming what is wrong, never a read out of bounds.
    #[test]
    fn crafted_grids_are_refused() {
        let ok = || grid([3; 6], [1; 6]);
        let bad = |g: Grid| from_grid(&g, 0).unwrap_err().to_string();
        let mut g = ok();
        g.fields[0].offset = 7;
        assert!(bad(g).contains("does not fit a cell of 8 bytes"));
        let mut g = ok();
        g.fields.retain(|f| f.name != "kind");
        assert!(bad(g).contains("no field kind"));
        let mut g = ok();
        g.fields[1].r#type = NumericType::Float32 as i32;
        assert!(bad(g).contains("kind is not UINT8"));
        let mut g = ok();
        g.data = g.data.slice(..20);
        assert!(bad(g).contains("not whole rows of 16"));
        let mut g = ok();
        g.row_stride = 12;
        assert!(bad(g).contains("rows of 12"));
        let mut g = ok();
        g.cell_size = Some(Vector2 {
            x: f64::NAN,
            y: 0.02,
        });
        assert!(bad(g).contains("must be finite"));
        assert!(bad(grid([3, 3, 9, 3, 3, 3], [0; 6])).contains("kind 9"));
        // an encoding skinbot does not write is refused by name
        assert!(Encoding::of_message("cbor")
            .unwrap_err()
            .to_string()
            .contains("\"cbor\": skinbot writes protobuf or json"));
    }
}
