//! Which limit of the suction cups binds (MODEL.md section 9): the name an adhesion margin,
//! an adhesion fault and a margin map all report. Below both `adhesion` and `fault`.

use core::fmt;

/// Which limit the adhesion margin comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdhesionLimit {
    /// The holder is pulled off the skin (N → 0).
    Detach,
    /// The holder slides along the skin (the shear margin, sliding the larger share).
    Slip,
    /// The centre of pressure leaves the cup polygon: the holder tips over an edge.
    Tip,
    /// The holder spins about the normal (the shear margin, spinning the larger share).
    Twist,
}

impl AdhesionLimit {
    /// `detach`, `slip`, `tip` or `twist`.
    pub fn name(self) -> &'static str {
        match self {
            AdhesionLimit::Detach => "detach",
            AdhesionLimit::Slip => "slip",
            AdhesionLimit::Tip => "tip",
            AdhesionLimit::Twist => "twist",
        }
    }
}

impl fmt::Display for AdhesionLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
