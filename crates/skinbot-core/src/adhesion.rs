//! Will the suction cups hold? The wrench the moving frame exerts on the holding frame, and
//! the margins of the holder's cups (MODEL.md section 9). A pure function of (q, q̇, q̈, f_dis)
//! and the parameters: no heap, no panics, for firmware (from measured q̈ or the model's) as
//! for the simulator.
//!
//! Everything is in the holder's plane frame (x up the slope, z the outward normal), origin O
//! at the joint axis on the skin. The monitor inherits the paper's inconsistency (MODEL.md
//! section 9): eq. (1)'s inertia and eq. (4)'s centre of mass are not one rigid body; it uses
//! both, as the plant does.

use nalgebra::Vector3;

use crate::fault::Fault;
use crate::kinematics::JointTrig;
pub use crate::limit::AdhesionLimit;
use crate::params::Model;
use crate::validate::{check, Limit, ParamError};
use crate::{c, Real};

/// The holding frame's suction cups (MODEL.md section 9), validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuctionCups<T> {
    count: u32,
    cup_area: T,
    vacuum: T,
    friction: T,
    ring_radius: T,
    holder_mass: T,
    /// cos(π/n): the inradius of the cup polygon over R_c, kept (MODEL.md's tip margin).
    cos_edge: T,
}

impl<T: Real> SuctionCups<T> {
    /// MODEL.md section 9's defaults (assumed; the paper gives only the 15 kg load): 4 cups
    /// of 60 mm diameter on a ring of radius 0.15 m, 40 kPa of vacuum, μ = 0.5, a 9 kg holder.
    pub fn paper() -> Self {
        Self {
            count: 4,
            cup_area: T::pi() * c(0.03 * 0.03),
            vacuum: c(40_000.0),
            friction: c(0.5),
            ring_radius: c(0.15),
            holder_mass: c(9.0),
            cos_edge: (T::pi() / c(4.0)).cos(),
        }
    }

    /// Validated construction: `count` ≥ 3 cups (at most 64) of diameter `cup_diameter` in
    /// (1 mm, 10 m], `vacuum` Δp in (0, 1 MPa], friction μ in (0, 10], `ring_radius` R_c in
    /// [1 mm, 100 m], `holder_mass` in [0, 10 t] (ranges wide enough for any real robot and
    /// narrow enough that no margin overflows).
    pub fn try_new(
        count: u32,
        cup_diameter: T,
        vacuum: T,
        friction: T,
        ring_radius: T,
        holder_mass: T,
    ) -> Result<Self, ParamError> {
        check(
            "cups",
            c::<T>(f64::from(count)),
            Limit::Integer { lo: 3, hi: 64 },
        )?;
        let within = |lo: f64, hi: f64, lo_open: bool| Limit::Within {
            lo,
            hi,
            lo_open,
            hi_open: false,
        };
        let d = check("cup_diameter", cup_diameter, within(1e-3, 10.0, true))?;
        Ok(Self {
            count,
            cup_area: T::pi() * d * d / c(4.0),
            vacuum: check("vacuum", vacuum, within(0.0, 1e6, true))?,
            friction: check("friction", friction, within(0.0, 10.0, true))?,
            ring_radius: check("ring_radius", ring_radius, within(1e-3, 100.0, false))?,
            holder_mass: check("holder_mass", holder_mass, within(0.0, 1e4, false))?,
            cos_edge: (T::pi() / c(f64::from(count))).cos(),
        })
    }

    /// The same cups under a holder of mass `holder_mass` ≥ 0 kg (in a gait, the other
    /// frame's).
    pub fn with_holder_mass(mut self, holder_mass: T) -> Result<Self, ParamError> {
        self.holder_mass = check(
            "holder_mass",
            holder_mass,
            Limit::Within {
                lo: 0.0,
                hi: 1e4,
                lo_open: false,
                hi_open: false,
            },
        )?;
        Ok(self)
    }

    /// Number of cups n.
    pub fn count(&self) -> u32 {
        self.count
    }
    /// Area of one cup A_c, m².
    pub fn cup_area(&self) -> T {
        self.cup_area
    }
    /// Vacuum Δp, Pa.
    pub fn vacuum(&self) -> T {
        self.vacuum
    }
    /// Cup-skin friction coefficient μ.
    pub fn friction(&self) -> T {
        self.friction
    }
    /// Radius R_c of the ring of cups about O, m.
    pub fn ring_radius(&self) -> T {
        self.ring_radius
    }
    /// Mass of the holding frame m_h, kg (its centre of mass at O).
    pub fn holder_mass(&self) -> T {
        self.holder_mass
    }
    /// Preload P = n Δp A_c, N: what presses the holder onto the skin.
    pub fn preload(&self) -> T {
        c::<T>(f64::from(self.count)) * self.vacuum * self.cup_area
    }
}

/// The wrench on the holder at O and its suction cups' margins at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adhesion<T> {
    /// F: force on the holder at O (the moving frame's and the holder's weight, inertia and
    /// the disturbance), N.
    pub force: Vector3<T>,
    /// M: moment on the holder about O, N·m.
    pub moment: Vector3<T>,
    /// N = P − F·ẑ: the contact normal force, N (≤ 0: the holder lifts off).
    pub normal_force: T,
    /// N / P.
    pub detach: T,
    /// 1 − |F_t| / (μ N): sliding alone.
    pub slip: T,
    /// 1 − |M·ẑ| / (μ N R_c): spinning alone.
    pub twist: T,
    /// 1 − √((|F_t|/(μN))² + (|M·ẑ|/(μ N R_c))²): sliding and spinning together.
    pub shear: T,
    /// 1 − |M_t| / (N R_c cos(π/n)).
    pub tip: T,
    /// min(detach, shear, tip); every margin equals `detach` when N ≤ 0.
    pub margin: T,
    /// The limit that set `margin` (for shear: slip or twist, whichever is the larger share).
    pub limit: AdhesionLimit,
}

impl<T: Real> Adhesion<T> {
    /// `Err(Fault::AdhesionLost)` when the margin is at or below 0.
    pub fn check(&self) -> Result<(), Fault> {
        if self.margin > T::zero() {
            Ok(())
        } else {
            Err(Fault::AdhesionLost {
                limit: self.limit,
                margin: crate::to_f32(self.margin),
            })
        }
    }
}

/// The wrench the moving frame (the model's inner frame) exerts on the holder at O, and the
/// margins of the holder's `cups`, at joint state (q, q̇), joint acceleration q̈ and the
/// disturbance `f_dis` (as the plant applies it: M q̈ = ... − Jᵀ f_dis, so the physical force
/// at A is −f_dis). The gravity vector is the plane frame's, g⃗ = −g (sinα, 0, cosα),
/// whichever potential the model's joint dynamics use. MODEL.md section 9:
///
/// F = m (g⃗ − p̈) − f_dis + m_h g⃗,   M = m p × g⃗ − x × f_dis − Ḣ,
/// Ḣ = İ (û × u̇) + I (û × ü),
///
/// with p = (r − r1) û the centre of mass and x = r û point A. A fault, never a non-finite
/// number: the guards on q, and non-finite inputs or results.
///
/// A loop that has the sines and cosines of q already calls [`adhesion_at`].
pub fn adhesion<T: Real>(
    model: &Model<T>,
    cups: &SuctionCups<T>,
    q: &Vector3<T>,
    qd: &Vector3<T>,
    qdd: &Vector3<T>,
    f_dis: &Vector3<T>,
) -> Result<Adhesion<T>, Fault> {
    adhesion_at(model, cups, &JointTrig::of(q), qd, qdd, f_dis)
}

/// [`adhesion`] at the q of `j`, with its sines and cosines.
pub fn adhesion_at<T: Real>(
    model: &Model<T>,
    cups: &SuctionCups<T>,
    j: &JointTrig<T>,
    qd: &Vector3<T>,
    qdd: &Vector3<T>,
    f_dis: &Vector3<T>,
) -> Result<Adhesion<T>, Fault> {
    let q = j.q();
    model.check_q(q)?;
    let finite = |v: &Vector3<T>| crate::all_finite(v.as_slice());
    for (v, input) in [(qd, "qd"), (qdd, "qdd"), (f_dis, "f_dis")] {
        if !finite(v) {
            return Err(Fault::NonFinite { input });
        }
    }
    let p = model.params();
    let ((sr, cr), (sp, cp)) = (j.rotation(), j.pitch());
    let (wr, wp) = (qd.x, qd.z);
    let (r, rd, rdd) = (p.k() * q.y, p.k() * qd.y, p.k() * qdd.y);
    // û and its derivatives along θr and θp
    let u = Vector3::new(cp * cr, cp * sr, sp);
    let du_r = Vector3::new(-cp * sr, cp * cr, T::zero());
    let du_p = Vector3::new(-sp * cr, -sp * sr, cp);
    let d2u_rr = Vector3::new(-cp * cr, -cp * sr, T::zero());
    let d2u_rp = Vector3::new(sp * sr, -sp * cr, T::zero());
    let ud = du_r * wr + du_p * wp;
    let udd = d2u_rr * (wr * wr) + d2u_rp * (c::<T>(2.0) * wr * wp) - u * (wp * wp)
        + du_r * qdd.x
        + du_p * qdd.z;
    let arm = r - p.r1();
    let pos = u * arm;
    let acc = u * rdd + ud * (c::<T>(2.0) * rd) + udd * arm;
    let inertia = model.inertia(q.y);
    let inertia_dot = model.inertia_prime(q.y) * qd.y;
    let h_dot = u.cross(&ud) * inertia_dot + u.cross(&udd) * inertia;
    let (sa, ca) = (p.sin_alpha, p.cos_alpha);
    let g_vec = Vector3::new(sa, T::zero(), ca) * -p.g();
    let m = p.m1();
    let x = u * r;
    let force = (g_vec - acc) * m - f_dis + g_vec * cups.holder_mass();
    let moment = pos.cross(&g_vec) * m - x.cross(f_dis) - h_dot;
    margins(cups, force, moment)
}

/// The margins of the cups under the wrench (F, M) at O.
fn margins<T: Real>(
    cups: &SuctionCups<T>,
    force: Vector3<T>,
    moment: Vector3<T>,
) -> Result<Adhesion<T>, Fault> {
    let preload = cups.preload();
    let normal = preload - force.z;
    let detach = normal / preload;
    let (mu, rc) = (cups.friction(), cups.ring_radius());
    let (slip, twist, shear, tip) = if normal > T::zero() {
        let sliding = (force.x * force.x + force.y * force.y).sqrt() / (mu * normal);
        let spinning = moment.z.abs() / (mu * normal * rc);
        let tipping =
            (moment.x * moment.x + moment.y * moment.y).sqrt() / (normal * rc * cups.cos_edge);
        (
            T::one() - sliding,
            T::one() - spinning,
            T::one() - (sliding * sliding + spinning * spinning).sqrt(),
            T::one() - tipping,
        )
    } else {
        (detach, detach, detach, detach)
    };
    let (mut margin, mut limit) = (detach, AdhesionLimit::Detach);
    if normal > T::zero() {
        if shear < margin {
            margin = shear;
            limit = if slip <= twist {
                AdhesionLimit::Slip
            } else {
                AdhesionLimit::Twist
            };
        }
        if tip < margin {
            margin = tip;
            limit = AdhesionLimit::Tip;
        }
    }
    let a = Adhesion {
        force,
        moment,
        normal_force: normal,
        detach,
        slip,
        twist,
        shear,
        tip,
        margin,
        limit,
    };
    let all = [normal, detach, slip, twist, shear, tip, margin];
    if crate::all_finite(&all)
        & crate::all_finite(force.as_slice())
        & crate::all_finite(moment.as_slice())
    {
        Ok(a)
    } else {
        Err(Fault::NonFinite {
            input: "the adhesion wrench",
        })
    }
}

#[cfg(test)]
mod tests;
