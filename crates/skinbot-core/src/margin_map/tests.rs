use super::*;
use crate::params::{Guards, RobotParams};

/// The shipped walk's frames (MODEL.md section 12's defaults): inner 6 kg, outer 9 kg, both
/// r1 = 0.05 m and L = 0.2 m, k = 1 m/rad, the stroke [0.10, 0.30] m, four 60 mm cups on a
/// 0.15 m ring, μ = 0.5, at `vacuum` Pa.
fn shipped<T: Real>(vacuum: f64) -> MarginMap<T> {
    let frame = |m: f64| {
        let p = RobotParams::try_new(c(m), c(0.05), c(0.2), c(1.0), c(9.81), T::zero()).unwrap();
        let g = Guards::try_new(c(1.4), c(1e-3), Some((c(0.10), c(0.30)))).unwrap();
        let cups = SuctionCups::try_new(4, c(0.06), c(vacuum), c(0.5), c(0.15), c(m)).unwrap();
        (Model::try_new(p, g).unwrap(), cups)
    };
    let (inner, inner_cups) = frame(6.0);
    let (outer, outer_cups) = frame(9.0);
    MarginMap::try_new(inner, inner_cups, outer, outer_cups, c(0.29)).unwrap()
}

/// MODEL.md section 12's worked values (an independent reference), with the limit named as
/// section 9 names it (shear is slip here: the arm's weight twists little).
#[test]
fn the_worked_values_of_model_md() {
    let map = shipped::<f64>(60e3);
    let want = [
        (0.0, 0.758061, AdhesionLimit::Tip),
        (45.0, 0.631407, AdhesionLimit::Slip),
        (90.0, 0.398801, AdhesionLimit::Slip),
        (120.0, 0.416030, AdhesionLimit::Slip),
        (150.0, 0.629896, AdhesionLimit::Slip),
        (180.0, 0.624079, AdhesionLimit::Tip),
    ];
    for (deg, margin, limit) in want {
        for phi in [deg, -deg] {
            let m = map.at(f64::to_radians(phi)).unwrap();
            assert!((m.margin - margin).abs() < 1e-6, "φ = {phi}: {m:?}");
            assert_eq!(m.limit, limit, "φ = {phi}");
        }
    }
    // the worst stance is the inner frame holding with the 9 kg outer frame out on its arm
    assert_eq!(map.at(f64::to_radians(90.0)).unwrap().holder, Holder::Inner);
    for (vacuum, row) in [
        (
            40e3,
            [0.666782, 0.481572, 0.098202, 0.067334, 0.372274, 0.345506],
        ),
        (
            20e3,
            [
                0.464898, 0.126486, -0.803597, -1.314951, -1.065451, -1.527400,
            ],
        ),
    ] {
        let map = shipped::<f64>(vacuum);
        for (deg, margin) in [0.0, 45.0, 90.0, 120.0, 150.0, 180.0].into_iter().zip(row) {
            let m = map.at(f64::to_radians(deg)).unwrap().margin;
            assert!((m - margin).abs() < 1e-6, "{vacuum} Pa, φ = {deg}: {m}");
        }
    }
    // and the minimum at 60 kPa: 0.384147 at 102.5°, on a 0.1° grid
    let (at, min) = (0..=1800)
        .map(|i| f64::from(i) / 10.0)
        .map(|d| (d, map_min(&map, d)))
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    assert!(
        (min - 0.384147).abs() < 1e-6 && (at - 102.5).abs() < 0.05,
        "{min} at {at}"
    );
}

fn map_min(map: &MarginMap<f64>, deg: f64) -> f64 {
    map.at(deg.to_radians()).unwrap().margin
}

/// The margins at rest written out from section 9's definitions alone (the wrench of a
/// point mass m at (r − r1) û and the holder's weight, no joint model), against the map at
/// other angles and vacuums.
#[test]
fn against_the_wrench_at_rest_written_out() {
    fn by_hand(phi_deg: f64, vacuum: f64) -> f64 {
        let (g, r, r1, n, d, mu, rc) = (9.81, 0.29, 0.05, 4.0, 0.06, 0.5, 0.15);
        let a = phi_deg.to_radians().abs();
        let (gx, gz) = (-g * a.sin(), -g * a.cos());
        let preload = n * vacuum * std::f64::consts::PI * d * d / 4.0;
        let mut worst = f64::INFINITY;
        for (m, mh) in [(9.0, 6.0), (6.0, 9.0)] {
            for k in 0..8 {
                let psi = f64::from(k) * std::f64::consts::FRAC_PI_4;
                let (px, py) = ((r - r1) * psi.cos(), (r - r1) * psi.sin());
                // F = (m + m_h) g⃗; M = m p × g⃗ with p = (px, py, 0), g⃗ = (gx, 0, gz)
                let (fx, fz) = ((m + mh) * gx, (m + mh) * gz);
                let (mx, my, mz) = (m * py * gz, -m * px * gz, -m * py * gx);
                let normal = preload - fz;
                let margin = if normal <= 0.0 {
                    normal / preload
                } else {
                    let slide = fx.abs() / (mu * normal);
                    let spin = mz.abs() / (mu * normal * rc);
                    let tip = mx.hypot(my) / (normal * rc * (std::f64::consts::PI / n).cos());
                    (normal / preload)
                        .min(1.0 - slide.hypot(spin))
                        .min(1.0 - tip)
                };
                worst = worst.min(margin);
            }
        }
        worst
    }
    for vacuum in [25e3, 35e3, 50e3, 80e3, 200e3] {
        let map = shipped::<f64>(vacuum);
        for deg in [-170.0, -95.0, -33.0, 10.0, 61.0, 99.0, 137.0, 163.0, 179.0] {
            let m = map_min(&map, deg);
            let h = by_hand(deg, vacuum);
            assert!((m - h).abs() < 1e-12, "{vacuum} Pa, φ = {deg}: {m} vs {h}");
        }
    }
}

#[test]
fn the_ring_wraps_and_f32_agrees() {
    let map = shipped::<f64>(60e3);
    let map32 = shipped::<f32>(60e3);
    for deg in [0.0, 30.0, 100.0, 179.0, 180.0] {
        let m = map_min(&map, deg);
        for turns in [-2.0, 1.0, 3.0] {
            let w = map.at((deg + 360.0 * turns).to_radians()).unwrap().margin;
            assert!((w - m).abs() < 1e-9, "φ = {deg} + {turns} turns");
        }
        let m32 = map32.at((deg as f32).to_radians()).unwrap().margin;
        assert!(
            (f64::from(m32) - m).abs() < 1e-5,
            "f32 at {deg}: {m32} vs {m}"
        );
    }
    assert_eq!(
        map.at(f64::NAN).unwrap_err(),
        Fault::NonFinite { input: "phi" }
    );
    assert!(map.at(f64::INFINITY).is_err());
}

#[test]
fn a_reach_the_stroke_does_not_allow_is_refused() {
    let p = RobotParams::<f64>::paper();
    let g = Guards::try_new(1.4, 1e-3, Some((0.10, 0.30))).unwrap();
    let m = Model::try_new(p, g).unwrap();
    let cups = SuctionCups::paper();
    let e = MarginMap::try_new(m, cups, m, cups, 0.35).unwrap_err();
    assert_eq!(e.param, "reach");
    assert!(MarginMap::try_new(m, cups, m, cups, -0.1).is_err());
    assert!(MarginMap::try_new(m, cups, m, cups, f64::NAN).is_err());
    assert!(MarginMap::try_new(m, cups, m, cups, 0.29).is_ok());
}
