//! The fuselage the robot walks on (MODEL.md section 10): a cylinder of radius R, axis along
//! the world X axis, crown up (world Z up). A skin point is (s, φ): axial station s and
//! circumferential angle φ from the crown, |φ| < 180°.
//!
//! - φ = 0 is the crown, level: the tangent plane's up-slope direction is undefined there,
//!   and the plane frame takes x = +X (along the fuselage).
//! - 0 < |φ| < 90°: the upper side, inclined by α = |φ|; x points up the slope (towards the
//!   crown), so the world's gravity is −g (sinα, 0, cosα) in the plane frame (section 8).
//! - |φ| = 90°: a vertical side. |φ| > 90°: the lower side and the belly (MODEL.md section
//!   12): x still points towards the crown, (0, 1, 0) at φ = 180°, and gravity gains a normal
//!   component that pulls the holder off the skin; only the exact gravity potential holds
//!   there (the joint model refuses |α| > 90° with the paper's).
//!
//! No heap, no panics; generic over f32/f64.

use nalgebra::{Matrix3, Vector3};

use crate::validate::{check, Limit, ParamError};
use crate::{c, Real};

/// A point of the skin: axial station `s` (m) and angle `phi` from the crown (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinPoint<T> {
    /// Axial station, m.
    pub s: T,
    /// Circumferential angle from the crown, rad, |φ| < π.
    pub phi: T,
}

/// A tangent plane's frame at a foothold: origin O on the skin, axes as columns of `axes`
/// (x up-slope, y = z × x, z the outward normal), and its inclination α = |φ|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneFrame<T> {
    /// O, world coordinates, m.
    pub origin: Vector3<T>,
    /// The plane frame's x, y, z axes in world coordinates (a rotation matrix).
    pub axes: Matrix3<T>,
    /// Inclination of the plane, α = |φ|, rad.
    pub alpha: T,
}

impl<T: Real> PlaneFrame<T> {
    /// A point given in the plane frame, in world coordinates.
    pub fn to_world(&self, local: &Vector3<T>) -> Vector3<T> {
        self.origin + self.axes * local
    }

    /// A world point in the plane frame.
    pub fn to_local(&self, world: &Vector3<T>) -> Vector3<T> {
        self.axes.tr_mul(&(world - self.origin))
    }
}

/// The fuselage: a cylinder of radius R about the world X axis, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fuselage<T> {
    radius: T,
}

impl<T: Real> Fuselage<T> {
    /// A narrow-body fuselage, R = 1.98 m (MODEL.md section 10's default).
    pub fn paper() -> Self {
        Self { radius: c(1.98) }
    }

    /// Validated construction: 0 < R ≤ 1000 m (beyond, the skin under a 0.3 m robot is
    /// flat to a micrometre, and a plane scenario says that better).
    pub fn try_new(radius: T) -> Result<Self, ParamError> {
        let limit = Limit::Within {
            lo: 0.0,
            hi: 1e3,
            lo_open: true,
            hi_open: false,
        };
        Ok(Self {
            radius: check("radius", radius, limit)?,
        })
    }

    /// R, m.
    pub fn radius(&self) -> T {
        self.radius
    }

    /// The skin point P = (s, R sinφ, R cosφ), world coordinates.
    pub fn point(&self, p: &SkinPoint<T>) -> Vector3<T> {
        let (sp, cp) = crate::fastmath::sin_cos(p.phi);
        Vector3::new(p.s, self.radius * sp, self.radius * cp)
    }

    /// The outward unit normal n = (0, sinφ, cosφ) at `p`.
    pub fn normal(&self, p: &SkinPoint<T>) -> Vector3<T> {
        let (sp, cp) = crate::fastmath::sin_cos(p.phi);
        Vector3::new(T::zero(), sp, cp)
    }

    /// The skin point under a world point (its station and angle; the radius is ignored).
    pub fn skin_point_of(&self, world: &Vector3<T>) -> SkinPoint<T> {
        SkinPoint {
            s: world.x,
            phi: world.y.atan2(world.z),
        }
    }

    /// The tangent plane's frame at `p` (MODEL.md section 10): z = n; x = (0, −cosφ, sinφ)
    /// for φ > 0, (0, cosφ, −sinφ) for φ < 0, +X at φ = 0; y = z × x; α = |φ|.
    pub fn frame(&self, p: &SkinPoint<T>) -> PlaneFrame<T> {
        let (sp, cp) = crate::fastmath::sin_cos(p.phi);
        let z = Vector3::new(T::zero(), sp, cp);
        let x = if p.phi > T::zero() {
            Vector3::new(T::zero(), -cp, sp)
        } else if p.phi < T::zero() {
            Vector3::new(T::zero(), cp, -sp)
        } else {
            Vector3::new(T::one(), T::zero(), T::zero())
        };
        let y = z.cross(&x);
        PlaneFrame {
            origin: self.point(p),
            axes: Matrix3::from_columns(&[x, y, z]),
            alpha: p.phi.abs(),
        }
    }

    /// Clearance of a world point: its distance from the skin, positive outside, m.
    pub fn clearance(&self, world: &Vector3<T>) -> T {
        (world.y * world.y + world.z * world.z).sqrt() - self.radius
    }

    /// How far the skin lies below the tangent plane of `frame` at the plane point `local`
    /// (x, y in the plane frame; z ignored), along −z, m: R − √(R² − u²) for the
    /// circumferential offset u (0 for an axial offset). `None` beyond the cylinder's
    /// silhouette (|u| ≥ R).
    pub fn depth_below(&self, frame: &PlaneFrame<T>, local: &Vector3<T>) -> Option<T> {
        let n = frame.axes.column(2).into_owned();
        // the circumferential unit tangent at O: perpendicular to n in the Y-Z plane
        let around = Vector3::new(T::zero(), n.z, -n.y);
        let offset = frame.axes * Vector3::new(local.x, local.y, T::zero());
        let u = offset.dot(&around);
        let r = self.radius;
        let under = r * r - u * u;
        if under > T::zero() {
            Some(r - under.sqrt())
        } else {
            None
        }
    }

    /// The point of the skin below the plane point `local` of `frame` (see
    /// [`Fuselage::depth_below`]), in the plane frame: (x, y, −depth).
    pub fn skin_below(&self, frame: &PlaneFrame<T>, local: &Vector3<T>) -> Option<Vector3<T>> {
        self.depth_below(frame, local)
            .map(|d| Vector3::new(local.x, local.y, -d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points() -> impl Iterator<Item = SkinPoint<f64>> {
        [
            -2.9,
            -1.6,
            -0.8,
            -0.1,
            0.0,
            0.2,
            0.785,
            std::f64::consts::FRAC_PI_2,
            2.4,
            3.0,
        ]
        .into_iter()
        .zip([0.0, 1.0, -2.5, 4.0, 0.3, 7.0, -1.0, 2.0, 0.5, 9.0])
        .map(|(phi, s)| SkinPoint { s, phi })
    }

    #[test]
    fn skin_points_normals_and_frames() {
        let f = Fuselage::<f64>::paper();
        for p in points() {
            let w = f.point(&p);
            assert!(f.clearance(&w).abs() < 1e-12, "a skin point is on the skin");
            let back = f.skin_point_of(&w);
            assert!((back.s - p.s).abs() < 1e-15 && (back.phi - p.phi).abs() < 1e-12);
            let n = f.normal(&p);
            assert!((n.norm() - 1.0).abs() < 1e-15);
            // the normal is radial, outward: a step along it raises the clearance by as much
            assert!((f.clearance(&(w + n * 0.1)) - 0.1).abs() < 1e-12);
            let fr = f.frame(&p);
            let a = fr.axes;
            assert!(
                (a.transpose() * a - Matrix3::identity()).norm() < 1e-12,
                "orthonormal"
            );
            assert!((a.determinant() - 1.0).abs() < 1e-12, "right-handed");
            assert_eq!(a.column(2).into_owned(), n);
            assert_eq!(fr.alpha, p.phi.abs());
            // x is tangent, and up the slope (towards the crown): world gravity in the plane
            // frame is −g (sinα, 0, cosα), as MODEL.md section 8 has it
            let g = fr.axes.tr_mul(&Vector3::new(0.0, 0.0, -9.81));
            let want = Vector3::new(fr.alpha.sin(), 0.0, fr.alpha.cos()) * -9.81;
            assert!((g - want).norm() < 1e-12, "φ = {}: {g} vs {want}", p.phi);
            // and the local/world maps invert each other
            let l = Vector3::new(0.3, -0.2, 0.05);
            assert!((fr.to_local(&fr.to_world(&l)) - l).norm() < 1e-12);
        }
        let level = f.frame(&SkinPoint { s: 1.0, phi: 0.0 });
        assert_eq!(
            level.axes.column(0).into_owned(),
            Vector3::x(),
            "+X at the crown"
        );
    }

    /// MODEL.md section 12: the plane-frame gravity on the whole ring against the world's
    /// (0, 0, −g), pinned at the side, under the lower side and under the belly; and the plane
    /// frame's x at φ = 180° is +Y.
    #[test]
    fn gravity_in_the_plane_frame_round_the_ring() {
        let f = Fuselage::<f64>::paper();
        let g = 9.81;
        let h = g * 0.5f64.sqrt();
        for (deg, want) in [
            (90.0, [-g, 0.0, 0.0]),
            (-90.0, [-g, 0.0, 0.0]),
            (135.0, [-h, 0.0, h]),
            (-135.0, [-h, 0.0, h]),
            (180.0, [0.0, 0.0, g]),
        ] {
            let fr = f.frame(&SkinPoint {
                s: 0.4,
                phi: f64::to_radians(deg),
            });
            let got = fr.axes.tr_mul(&Vector3::new(0.0, 0.0, -g));
            let want = Vector3::new(want[0], want[1], want[2]);
            assert!((got - want).norm() < 1e-12, "φ = {deg}°: {got} vs {want}");
        }
        let belly = f.frame(&SkinPoint {
            s: 0.0,
            phi: core::f64::consts::PI,
        });
        assert!((belly.axes.column(0).into_owned() - Vector3::y()).norm() < 1e-12);
        assert!((belly.origin - Vector3::new(0.0, 0.0, -1.98)).norm() < 1e-12);
    }

    /// The skin below the tangent plane, against the cylinder itself: the point found is on
    /// the skin (clearance 0); MODEL.md's numbers: 1 cm at d = 0.2 m circumferentially, 0 for
    /// an axial offset.
    #[test]
    fn the_skin_falls_away_from_the_tangent_plane() {
        let f = Fuselage::<f64>::paper();
        for p in points() {
            let fr = f.frame(&p);
            for local in [
                Vector3::new(0.2, 0.0, 0.0),
                Vector3::new(-0.1, 0.15, 0.0),
                Vector3::new(0.0, 0.25, 0.0),
            ] {
                let below = f.skin_below(&fr, &local).unwrap();
                assert!(below.z <= 0.0);
                assert!(
                    f.clearance(&fr.to_world(&below)).abs() < 1e-12,
                    "on the skin"
                );
            }
        }
        let side = f.frame(&SkinPoint { s: 0.0, phi: 1.0 });
        let d = f.depth_below(&side, &Vector3::new(0.2, 0.0, 0.0)).unwrap();
        assert!((d - (1.98 - (1.98f64 * 1.98 - 0.04).sqrt())).abs() < 1e-15);
        assert!((d - 0.0101).abs() < 1e-4, "about 1 cm: {d}");
        assert!(
            f.depth_below(&side, &Vector3::new(0.0, 0.3, 0.0))
                .unwrap()
                .abs()
                < 1e-15,
            "axial"
        );
        let crown = f.frame(&SkinPoint { s: 0.0, phi: 0.0 });
        assert!(
            f.depth_below(&crown, &Vector3::new(0.4, 0.0, 0.0))
                .unwrap()
                .abs()
                < 1e-15
        );
        assert!(f.depth_below(&crown, &Vector3::new(0.0, 0.2, 0.0)).unwrap() > 0.01);
        assert_eq!(
            f.depth_below(&side, &Vector3::new(2.5, 0.0, 0.0)),
            None,
            "off the silhouette"
        );
        assert!(
            Fuselage::<f64>::try_new(0.0).is_err()
                && Fuselage::<f64>::try_new(f64::NAN).is_err()
                && Fuselage::<f64>::try_new(1e300).is_err()
                && Fuselage::<f64>::try_new(1e3).is_ok()
        );
    }
}
