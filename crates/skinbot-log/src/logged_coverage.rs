//! An inspection's `/inspection/coverage` read back: the `foxglove.Grid` of every target
//! cell, decoded from its own field table (any offsets, either encoding) and checked, so a
//! crafted grid is an error and never an out-of-bounds read.

use foxglove::messages::{packed_element_field::NumericType, Grid};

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
pub(crate) fn decode(encoding: &str, data: &[u8], time_ns: u64) -> Result<LoggedCoverage> {
    let g: Grid = match encoding {
        "protobuf" => {
            prost::Message::decode(data).map_err(|e| bad(format!("bad protobuf: {e}")))?
        }
        "json" => {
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
        other => return Err(bad(format!("message encoding {other:?}"))),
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
