//! An inspection's coverage in the log (MODEL.md section 12), in the colours of
//! [`crate::coverage_colour`]:
//!
//! - `/scene/coverage`: the target skin as a triangle mesh coloured by coverage, in display
//!   cells of about [`DISPLAY_CELL`] (a block of the grid's cells) grouped into tiles of
//!   [`TILE`] × [`TILE`] display cells, one entity a tile (`coverage/I_J`). Every tile at
//!   t = 0, then at each phase's end only the tiles whose colours changed;
//! - `/inspection/coverage`, once at the end: every target cell (a `foxglove.Grid` on the
//!   skin unrolled: s along x, c = R φ along y, laid flat below the fuselage) with its
//!   colour, its passes, its kind and whether two stripes saw it. `skinbot plot` draws the
//!   coverage figures from it.

use foxglove::messages::{
    packed_element_field::NumericType, Grid as FGrid, KeyValuePair, PackedElementField, Pose,
    SceneUpdate, TriangleListPrimitive, Vector2,
};
use nalgebra::{UnitQuaternion, Vector3};
use skinbot_core::{Fuselage, SkinPoint};
use skinbot_sim::inspection::{Coverage, Grid};

use crate::coverage_colour::{colour, shade, Shade, DISPLAY_CELL};
use crate::error::Result;
use crate::messages::time;
use crate::out::Out;
use crate::scene::{color, entity, origin, point, quaternion, vector};

/// Display cells a tile's side.
pub const TILE: usize = 5;
/// The mesh's height above the skin, m (so the fuselage's cylinder does not hide it).
const LIFT: f64 = 3e-3;
/// The unrolled map's depth below the fuselage's axis, beyond R, m.
const MAP_BELOW: f64 = 0.5;
/// Bytes per cell of `/inspection/coverage`: red, green, blue, alpha (u8), passes (u16),
/// kind (u8), seen by two stripes (u8).
pub const CELL_STRIDE: u32 = 8;

/// The mesh's layout and the shades it last sent.
pub(crate) struct CoverageScene {
    /// Grid cells per display cell along s and round the ring.
    block: (usize, usize),
    /// Display cells along s and round the ring.
    cells: (usize, usize),
    /// The shade each display cell was last sent with.
    sent: Vec<Option<Shade>>,
    /// Each grid cell's passes at the last update (empty before the first).
    prev: Vec<u16>,
    fuselage: Fuselage<f64>,
}

impl CoverageScene {
    pub(crate) fn new(grid: &Grid, fuselage: Fuselage<f64>) -> Self {
        let block = (
            ((DISPLAY_CELL / grid.ds).ceil() as usize).clamp(1, grid.ns.max(1)),
            ((DISPLAY_CELL / grid.dc).ceil() as usize).clamp(1, grid.nc.max(1)),
        );
        let cells = (grid.ns.div_ceil(block.0), grid.nc.div_ceil(block.1));
        CoverageScene {
            block,
            cells,
            sent: vec![None; cells.0 * cells.1],
            prev: Vec::new(),
            fuselage,
        }
    }

    /// The grid cells of display cell (a, b): rows and columns.
    fn span(
        &self,
        grid: &Grid,
        a: usize,
        b: usize,
    ) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let i = a * self.block.0..((a + 1) * self.block.0).min(grid.ns);
        let j = b * self.block.1..((b + 1) * self.block.1).min(grid.nc);
        (i, j)
    }

    fn shade_of(&self, grid: &Grid, cov: Option<&Coverage>, a: usize, b: usize) -> Shade {
        let (is, js) = self.span(grid, a, b);
        shade(is.flat_map(|i| {
            js.clone().map(move |j| {
                let p = cov.map_or(0, |c| c.passes[i * grid.nc + j]);
                (grid.kind(i, j), p)
            })
        }))
    }

    /// Sends the tiles whose shades changed since the last call (every tile the first time),
    /// at `ns`; `cov` is what the sensor has seen (none at the start). Only the display
    /// cells whose passes changed are shaded again (a row of cells compared whole first).
    pub(crate) fn update(
        &mut self,
        out: &mut Out,
        ch: u16,
        ns: u64,
        grid: &Grid,
        cov: Option<&Coverage>,
    ) -> Result<()> {
        let n = self.cells.0 * self.cells.1;
        let mut dirty = vec![self.prev.is_empty(); n];
        if self.prev.is_empty() {
            self.prev = vec![0; grid.ns * grid.nc];
        }
        if let Some(c) = cov {
            for i in 0..grid.ns {
                let row = i * grid.nc..(i + 1) * grid.nc;
                let (now, before) = (&c.passes[row.clone()], &mut self.prev[row]);
                if now == before {
                    continue;
                }
                for (j, (a, b)) in now.iter().zip(before.iter()).enumerate() {
                    if a != b {
                        dirty[(i / self.block.0) * self.cells.1 + j / self.block.1] = true;
                    }
                }
                before.copy_from_slice(now);
            }
        }
        let tiles = (self.cells.0.div_ceil(TILE), self.cells.1.div_ceil(TILE));
        let mut changed = vec![false; tiles.0 * tiles.1];
        for x in (0..n).filter(|x| dirty[*x]) {
            let (a, b) = (x / self.cells.1, x % self.cells.1);
            let s = self.shade_of(grid, cov, a, b);
            if self.sent[x] != Some(s) {
                self.sent[x] = Some(s);
                changed[(a / TILE) * tiles.1 + b / TILE] = true;
            }
        }
        let mut entities = Vec::new();
        for t in (0..changed.len()).filter(|t| changed[*t]) {
            let (ta, tb) = (t / tiles.1, t % tiles.1);
            let (a0, b0) = (ta * TILE, tb * TILE);
            let (a1, b1) = ((a0 + TILE).min(self.cells.0), (b0 + TILE).min(self.cells.1));
            entities.push(self.tile(grid, ns, (a0, a1), (b0, b1), (ta, tb)));
        }
        if entities.is_empty() {
            return Ok(());
        }
        let upd = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        out.write(ch, ns, &upd)
    }

    /// The entity of a tile: two triangles a display cell, each cell's four corners its own
    /// (flat colours).
    fn tile(
        &self,
        grid: &Grid,
        ns: u64,
        a: (usize, usize),
        b: (usize, usize),
        t: (usize, usize),
    ) -> foxglove::messages::SceneEntity {
        let mut tri = TriangleListPrimitive {
            pose: Some(origin()),
            // the schema asks for it; `colors` (a colour a vertex) overrides it
            color: Some(color(1.0, 1.0, 1.0, 1.0)),
            ..Default::default()
        };
        let corner = |i: usize, j: usize| {
            // the skin point at the corner before row i and column j (i, j may be one past)
            let s = grid.s0 + i as f64 * grid.ds;
            let c = grid.c0 + j as f64 * grid.dc;
            let p = SkinPoint {
                s,
                phi: c / grid.radius,
            };
            self.fuselage.point(&p) + self.fuselage.normal(&p) * LIFT
        };
        for da in a.0..a.1 {
            for db in b.0..b.1 {
                let (is, js) = self.span(grid, da, db);
                let shade = self.sent[da * self.cells.1 + db].unwrap_or(Shade::Unseen);
                let (r, g, bl, al) = colour(shade);
                let base = tri.points.len() as u32;
                for (i, j) in [
                    (is.start, js.start),
                    (is.end, js.start),
                    (is.end, js.end),
                    (is.start, js.end),
                ] {
                    tri.points.push(point(corner(i, j)));
                    tri.colors.push(color(r, g, bl, al));
                }
                tri.indices
                    .extend([0, 1, 2, 0, 2, 3].into_iter().map(|k| base + k));
            }
        }
        let mut e = entity(ns, "fuselage", &format!("coverage/{}_{}", t.0, t.1));
        e.triangles.push(tri);
        e.metadata.push(KeyValuePair {
            key: "what".to_string(),
            value: "the target's coverage: greens by passes, pale unseen, red unreachable, amber owed, dark kept out".to_string(),
        });
        e
    }
}

/// The end of an inspection: every target cell as a `foxglove.Grid` (see the module), in
/// frame `fuselage`, at `ns`.
pub(crate) fn coverage_grid(ns: u64, grid: &Grid, cov: &Coverage) -> FGrid {
    let mut data = Vec::with_capacity(grid.ns * grid.nc * CELL_STRIDE as usize);
    // rows are y (c, round the ring), columns x (s, along the axis)
    for j in 0..grid.nc {
        for i in 0..grid.ns {
            let x = i * grid.nc + j;
            let kind = grid.kind(i, j);
            let passes = cov.passes[x];
            let (r, g, b, a) = colour(shade(std::iter::once((kind, passes))));
            let byte = |v: f64| (v * 255.0).round() as u8;
            data.extend([byte(r), byte(g), byte(b), byte(a)]);
            data.extend(passes.to_le_bytes());
            data.push(kind as u8);
            data.push(u8::from(cov.multi(x)));
        }
    }
    let field = |name: &str, offset: u32, t: NumericType| PackedElementField {
        name: name.to_string(),
        offset,
        r#type: t as i32,
    };
    FGrid {
        timestamp: Some(time(ns)),
        frame_id: "fuselage".to_string(),
        pose: Some(Pose {
            position: Some(vector(Vector3::new(
                grid.s0,
                grid.c0,
                -(grid.radius + MAP_BELOW),
            ))),
            orientation: Some(quaternion(UnitQuaternion::identity())),
        }),
        column_count: grid.ns as u32,
        cell_size: Some(Vector2 {
            x: grid.ds,
            y: grid.dc,
        }),
        row_stride: CELL_STRIDE * grid.ns as u32,
        cell_stride: CELL_STRIDE,
        fields: vec![
            field("red", 0, NumericType::Uint8),
            field("green", 1, NumericType::Uint8),
            field("blue", 2, NumericType::Uint8),
            field("alpha", 3, NumericType::Uint8),
            field("passes", 4, NumericType::Uint16),
            field("kind", 6, NumericType::Uint8),
            field("overlap", 7, NumericType::Uint8),
        ],
        data: data.into(),
    }
}
