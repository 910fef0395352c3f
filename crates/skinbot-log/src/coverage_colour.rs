//! The colour scale of an inspection's coverage, part of the log's format: the colours the
//! log's coverage mesh (`/scene/coverage`) and grid (`/inspection/coverage`) are written in,
//! and the figures drawn from them. Cells are shown in blocks of about [`DISPLAY_CELL`].

use skinbot_sim::inspection::CellKind;

/// The display cell's size, at least, m (a block of whole grid cells).
pub const DISPLAY_CELL: f64 = 0.04;

/// What a display cell shows, from the colour scale [`colour`] gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shade {
    /// All its cells are kept out.
    KeepOut,
    /// Not seen, and most of its cells are unreachable (m_s below `margin_min`, or cut off).
    Unreachable,
    /// Not seen, and most of its cells are owed to a person (no foothold sees them).
    Owed,
    /// Not seen yet.
    Unseen,
    /// Seen on average this many passes (1, 2, 3 meaning 3 or more).
    Passes(u8),
}

/// The RGBA (0..1) of a shade: keep-outs dark, the unreachable red, the owed amber, the
/// unseen pale, and passes in greens darkening with their number.
pub fn colour(s: Shade) -> (f64, f64, f64, f64) {
    match s {
        Shade::KeepOut => (0.25, 0.25, 0.28, 0.9),
        Shade::Unreachable => (0.85, 0.25, 0.2, 0.8),
        Shade::Owed => (0.95, 0.65, 0.15, 0.8),
        Shade::Unseen => (0.82, 0.84, 0.88, 0.6),
        Shade::Passes(1) => (0.55, 0.85, 0.5, 0.85),
        Shade::Passes(2) => (0.15, 0.6, 0.3, 0.85),
        Shade::Passes(_) => (0.05, 0.35, 0.2, 0.85),
    }
}

/// The shade of cells of the given kinds and passes: the dominant kind unless any is seen,
/// then the mean passes of the cells not kept out, rounded (at least 1), capped at 3.
pub fn shade(cells: impl Iterator<Item = (CellKind, u16)>) -> Shade {
    let (mut n, mut sum, mut seen) = (0u32, 0u32, false);
    let mut kinds = [0u32; 4];
    for (k, p) in cells {
        kinds[k as usize] += 1;
        if k != CellKind::KeepOut {
            n += 1;
            sum += u32::from(p);
            seen |= p > 0;
        }
    }
    if n == 0 {
        return Shade::KeepOut;
    }
    if seen {
        let mean = (f64::from(sum) / f64::from(n)).round().clamp(1.0, 3.0);
        return Shade::Passes(mean as u8);
    }
    let [_, unreachable, owed, reachable] = kinds;
    if unreachable > owed.max(reachable) {
        Shade::Unreachable
    } else if owed > reachable {
        Shade::Owed
    } else {
        Shade::Unseen
    }
}
