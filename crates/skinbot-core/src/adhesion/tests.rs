//! The adhesion monitor against references it does not compute itself: the static wrench
//! worked by hand, Ḣ and p̈ against finite differences of H and p along a trajectory, the
//! margins' definitions, and the fault.

use nalgebra::Vector3;

use super::*;
use crate::{Gravity, Model};

fn cups() -> SuctionCups<f64> {
    SuctionCups::paper()
}

/// At rest with no disturbance the holder carries both weights: F = (m + m_h) g⃗ and
/// M = m p × g⃗, so N = P + (m + m_h) g cosα. Worked by hand at θr = 0.3, θs = 0.3, θp = 0.2.
#[test]
fn at_rest_the_wrench_is_the_two_weights() {
    let m = Model::<f64>::paper();
    let q = Vector3::new(0.3, 0.3, 0.2);
    let z = Vector3::zeros();
    let a = adhesion(&m, &cups(), &q, &z, &z, &z).unwrap();
    let (g, al) = (9.81, core::f64::consts::FRAC_PI_6);
    let gv = Vector3::new(-g * al.sin(), 0.0, -g * al.cos());
    assert!((a.force - gv * 15.0).norm() < 1e-12, "{}", a.force);
    // p = (r − r1) û = 0.25 (cos0.2 cos0.3, cos0.2 sin0.3, sin0.2)
    let p = Vector3::new(
        0.2f64.cos() * 0.3f64.cos(),
        0.2f64.cos() * 0.3f64.sin(),
        0.2f64.sin(),
    ) * 0.25;
    let want = p.cross(&gv) * 6.0;
    assert!((a.moment - want).norm() < 1e-12, "{} vs {want}", a.moment);
    let preload = 4.0 * 40_000.0 * core::f64::consts::PI * 0.03 * 0.03;
    assert!((a.normal_force - (preload + 15.0 * g * al.cos())).abs() < 1e-9);
    assert!((a.detach - a.normal_force / preload).abs() < 1e-15);
    // the definitions of the margins
    let ft = a.force.xy().norm() / (0.5 * a.normal_force);
    let tw = a.moment.z.abs() / (0.5 * a.normal_force * 0.15);
    assert!((a.slip - (1.0 - ft)).abs() < 1e-12);
    assert!((a.twist - (1.0 - tw)).abs() < 1e-12);
    assert!((a.shear - (1.0 - (ft * ft + tw * tw).sqrt())).abs() < 1e-12);
    let tip = a.moment.xy().norm() / (a.normal_force * 0.15 * (core::f64::consts::PI / 4.0).cos());
    assert!((a.tip - (1.0 - tip)).abs() < 1e-12);
    assert_eq!(a.margin, a.detach.min(a.shear).min(a.tip));
    assert!(a.check().is_ok(), "a 6 kg frame 0.25 m out is held: {a:?}");
}

/// Along q(t) = q0 + v t + ½ a t², the monitor's Ḣ (through M) and p̈ (through F) equal
/// central differences of H = I û × u̇ and of the momentum m ṗ, computed here from q(t).
#[test]
fn moment_and_force_are_the_rates_of_momentum() {
    let m = Model::<f64>::paper().with_alpha(0.7).unwrap();
    let cups = cups();
    let (q0, v, acc) = (
        Vector3::new(0.4, 1.3, -0.3),
        Vector3::new(0.7, -0.4, 0.5),
        Vector3::new(-1.1, 0.6, 2.0),
    );
    let state = |t: f64| (q0 + v * t + acc * (0.5 * t * t), v + acc * t);
    let k = m.params().k();
    let unit =
        |q: &Vector3<f64>| Vector3::new(q.z.cos() * q.x.cos(), q.z.cos() * q.x.sin(), q.z.sin());
    let momentum = |t: f64| {
        let (q, qd) = state(t);
        let h = 1e-6;
        let du = (unit(&(q + qd * h)) - unit(&(q - qd * h))) / (2.0 * h);
        let ang = unit(&q).cross(&du) * m.inertia(q.y);
        let pos = |q: &Vector3<f64>| unit(q) * (k * q.y - m.params().r1());
        let lin = (pos(&(q + qd * h)) - pos(&(q - qd * h))) / (2.0 * h) * m.params().m1();
        (ang, lin)
    };
    let t = 0.37;
    let h = 1e-4;
    let (a_p, l_p) = momentum(t + h);
    let (a_m, l_m) = momentum(t - h);
    let h_dot = (a_p - a_m) / (2.0 * h);
    let l_dot = (l_p - l_m) / (2.0 * h);
    let (q, qd) = state(t);
    let f_dis = Vector3::new(3.0, -2.0, 5.0);
    let got = adhesion(&m, &cups, &q, &qd, &acc, &f_dis).unwrap();
    // the same wrench from the differenced momenta
    let (g, al) = (m.params().g(), 0.7f64);
    let gv = Vector3::new(-g * al.sin(), 0.0, -g * al.cos());
    let p = unit(&q) * (k * q.y - m.params().r1());
    let x = unit(&q) * (k * q.y);
    let force = gv * (m.params().m1() + cups.holder_mass()) - l_dot - f_dis;
    let moment = p.cross(&gv) * m.params().m1() - x.cross(&f_dis) - h_dot;
    assert!(
        (got.force - force).norm() < 1e-5 * force.norm(),
        "{} vs {force}",
        got.force
    );
    assert!(
        (got.moment - moment).norm() < 1e-5 * moment.norm(),
        "{} vs {moment}",
        got.moment
    );
}

/// The wrench uses the plane's gravity vector whichever potential the joint model uses.
#[test]
fn the_wrench_does_not_depend_on_the_joint_models_gravity_option() {
    let paper = Model::<f64>::paper();
    let mut exact = paper;
    exact.params = paper.params.with_gravity(Gravity::Exact).unwrap();
    let q = Vector3::new(0.8, 1.1, 0.3);
    let (qd, qdd, f) = (
        Vector3::new(0.2, 0.1, -0.3),
        Vector3::new(1.0, -0.5, 0.2),
        Vector3::new(1.0, 2.0, 3.0),
    );
    let a = adhesion(&paper, &cups(), &q, &qd, &qdd, &f).unwrap();
    let b = adhesion(&exact, &cups(), &q, &qd, &qdd, &f).unwrap();
    assert_eq!(a, b);
}

/// A pull off the skin beyond the preload: N ≤ 0, every margin is detach's, and the fault
/// names the limit. A spin (a moment about the normal) makes twist the limit.
#[test]
fn the_limit_that_lets_go_is_named() {
    let cups = cups();
    let p = cups.preload();
    let lifted = margins(&cups, Vector3::new(0.0, 0.0, p * 1.5), Vector3::zeros()).unwrap();
    assert!(lifted.normal_force < 0.0);
    assert_eq!(lifted.limit, AdhesionLimit::Detach);
    for m in [
        lifted.slip,
        lifted.twist,
        lifted.shear,
        lifted.tip,
        lifted.margin,
    ] {
        assert_eq!(m, lifted.detach);
    }
    assert_eq!(
        lifted.check(),
        Err(Fault::AdhesionLost {
            limit: AdhesionLimit::Detach,
            margin: -0.5
        })
    );
    let spun = margins(
        &cups,
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, 0.5 * p * 0.15 * 1.2),
    )
    .unwrap();
    assert_eq!(spun.limit, AdhesionLimit::Twist);
    assert!((spun.margin - (1.0 - 1.2)).abs() < 1e-12);
    assert!(matches!(
        spun.check(),
        Err(Fault::AdhesionLost {
            limit: AdhesionLimit::Twist,
            ..
        })
    ));
    let slid = margins(
        &cups,
        Vector3::new(0.5 * p * 0.9, 0.0, 0.0),
        Vector3::zeros(),
    )
    .unwrap();
    assert_eq!(slid.limit, AdhesionLimit::Slip);
    assert!((slid.margin - 0.1).abs() < 1e-12 && slid.check().is_ok());
    let tipped = margins(&cups, Vector3::zeros(), Vector3::new(p * 0.15, 0.0, 0.0)).unwrap();
    assert_eq!(tipped.limit, AdhesionLimit::Tip);
    assert!((tipped.tip - (1.0 - 1.0 / (core::f64::consts::PI / 4.0).cos())).abs() < 1e-12);
}

#[test]
fn bad_inputs_and_parameters_are_refused() {
    let m = Model::<f64>::paper();
    let z = Vector3::zeros();
    let q = Vector3::new(0.3, 1.0, 0.2);
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert_eq!(
        adhesion(&m, &cups(), &q, &z, &nan, &z),
        Err(Fault::NonFinite { input: "qdd" })
    );
    assert!(matches!(
        adhesion(&m, &cups(), &Vector3::new(0.0, 1.0, 1.3), &z, &z, &z),
        Err(Fault::PitchOutOfRange { .. })
    ));
    let huge = Vector3::repeat(1e300);
    assert!(
        adhesion(&m, &cups(), &q, &huge, &huge, &huge).is_err(),
        "an overflow is a fault"
    );
    assert_eq!(
        SuctionCups::<f64>::try_new(2, 0.06, 4e4, 0.5, 0.15, 9.0)
            .unwrap_err()
            .param,
        "cups"
    );
    for (i, bad) in [0.0, f64::NAN, -1.0].into_iter().enumerate() {
        let e = match i % 3 {
            0 => SuctionCups::try_new(4, bad, 4e4, 0.5, 0.15, 9.0),
            1 => SuctionCups::try_new(4, 0.06, bad, 0.5, 0.15, 9.0),
            _ => SuctionCups::try_new(4, 0.06, 4e4, 0.5, 0.15, bad),
        };
        assert!(e.is_err(), "{i}: {bad}");
    }
    let ok = SuctionCups::try_new(4, 0.06, 4e4, 0.5, 0.15, 9.0).unwrap();
    assert!((ok.cup_area() - SuctionCups::<f64>::paper().cup_area()).abs() < 1e-18);
}

/// f32, as in firmware: the same margins as f64 to f32 precision.
#[test]
fn f32_agrees_with_f64() {
    let q = Vector3::new(0.3f64, 1.2, 0.2);
    let (qd, qdd, f) = (
        Vector3::new(0.2, 0.1, -0.3),
        Vector3::new(1.0, -0.5, 0.2),
        Vector3::new(1.0, 2.0, 3.0),
    );
    let a = adhesion(&Model::<f64>::paper(), &cups(), &q, &qd, &qdd, &f).unwrap();
    let b = adhesion(
        &Model::<f32>::paper(),
        &SuctionCups::<f32>::paper(),
        &q.cast(),
        &qd.cast(),
        &qdd.cast(),
        &f.cast(),
    )
    .unwrap();
    assert!(
        (f64::from(b.margin) - a.margin).abs() < 1e-4,
        "{} {}",
        b.margin,
        a.margin
    );
    assert!((f64::from(b.normal_force) - a.normal_force).abs() < 1e-4 * a.normal_force);
    assert_eq!(a.limit, b.limit);
}

/// MODEL.md's static cases: on a level surface with the arm folded (the centre of mass at O,
/// r = r1) N = P + (m + m_h) g and nothing else is loaded; on a vertical wall the tangential
/// force is the total weight and N is the preload; and a margin is exactly 0 at its limit.
#[test]
fn static_cases_with_known_answers() {
    let cups = cups();
    let z = Vector3::zeros();
    let p = cups.preload();
    let total = (6.0 + 9.0) * 9.81;
    let level = Model::<f64>::paper().with_alpha(0.0).unwrap();
    let folded = Vector3::new(0.4, 0.05, 0.3); // r = k θs = r1
    let a = adhesion(&level, &cups, &folded, &z, &z, &z).unwrap();
    assert!(
        (a.normal_force - (p + total)).abs() < 1e-9,
        "{}",
        a.normal_force
    );
    assert!(a.force.xy().norm() < 1e-12 && a.moment.norm() < 1e-12);
    assert!((a.slip - 1.0).abs() < 1e-12 && (a.tip - 1.0).abs() < 1e-12);
    let wall = Model::<f64>::paper()
        .with_alpha(core::f64::consts::FRAC_PI_2)
        .unwrap();
    let a = adhesion(&wall, &cups, &folded, &z, &z, &z).unwrap();
    assert!(
        (a.force.xy().norm() - total).abs() < 1e-9,
        "the weight, along the wall"
    );
    assert!((a.normal_force - p).abs() < 1e-9);
    assert!((a.slip - (1.0 - total / (0.5 * p))).abs() < 1e-12);
    // exactly at the limit: a sliding force of μN leaves slip (and shear) at 0
    let at = margins(&cups, Vector3::new(0.5 * p, 0.0, 0.0), Vector3::zeros()).unwrap();
    assert_eq!((at.slip, at.shear), (0.0, 0.0));
    assert!(at.check().is_err(), "0 is lost");
}
