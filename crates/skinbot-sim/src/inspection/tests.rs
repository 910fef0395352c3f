//! The inspection's cells, route and coverage against what MODEL.md section 12 says of them,
//! worked by hand.

use super::*;
use crate::gait::{margin_map, Walk};
use skinbot_core::SuctionCups;

fn walk(vacuum: f64) -> Walk {
    let mut w = Walk::paper();
    for f in [&mut w.inner, &mut w.outer] {
        f.cups = SuctionCups::try_new(4, 0.06, vacuum, 0.5, 0.15, f.m).unwrap();
    }
    w
}

/// The parts of an inspection of `s` × `phi` with the sensor and planning the tests share.
fn parts(s: (f64, f64), phi: (f64, f64), keep_outs: Vec<KeepOut>) -> InspectionParts {
    InspectionParts {
        s,
        phi,
        keep_outs,
        sensor_width: 0.12,
        standoff: (-0.005, 0.045),
        overlap: 0.1,
        cell: 0.01,
        margin_min: 0.2,
        kappa: 4.0,
        clear: 0.18,
    }
}

fn ring(s1: f64, keep_outs: Vec<KeepOut>) -> Inspection {
    let pi = std::f64::consts::PI;
    Inspection::try_new(parts((0.0, s1), (-pi, pi), keep_outs)).unwrap()
}

#[test]
fn bad_inspections_name_the_field() {
    let pi = std::f64::consts::PI;
    let make = |s: (f64, f64), phi: (f64, f64), k: Vec<KeepOut>, w: f64, so: (f64, f64), o: f64| {
        Inspection::try_new(InspectionParts {
            sensor_width: w,
            standoff: so,
            overlap: o,
            ..parts(s, phi, k)
        })
    };
    let ok = (
        (0.0, 1.0),
        (-pi, pi),
        Vec::<KeepOut>::new(),
        0.12,
        (-0.005, 0.045),
        0.1,
    );
    let e = make((1.0, 0.5), ok.1, vec![], ok.3, ok.4, ok.5).unwrap_err();
    assert_eq!((e.param, e.index), ("s", Some(1)));
    let e = make(ok.0, (0.0, 7.0), vec![], ok.3, ok.4, ok.5).unwrap_err();
    assert_eq!((e.param, e.index, e.angle), ("phi_deg", Some(1), true));
    let e = make(ok.0, ok.1, vec![], 0.01, ok.4, ok.5).unwrap_err();
    assert_eq!(e.param, "sensor_width", "w ≤ cell");
    let e = make(ok.0, ok.1, vec![], ok.3, (0.05, 0.04), ok.5).unwrap_err();
    assert_eq!((e.param, e.index), ("standoff", Some(1)));
    for o in [-0.1, 0.9, f64::NAN] {
        assert_eq!(
            make(ok.0, ok.1, vec![], ok.3, ok.4, o).unwrap_err().param,
            "overlap"
        );
    }
    let k = KeepOut {
        s: (0.2, 0.3),
        phi: (1.0, 0.5),
    };
    let e = make(ok.0, ok.1, vec![k, k], ok.3, ok.4, ok.5).unwrap_err();
    assert_eq!(
        (e.param, e.index, e.component),
        ("keep_out", Some(0), Some(3))
    );
    // a keep-out over the whole target
    let all = KeepOut {
        s: (-1.0, 2.0),
        phi: (-pi, pi),
    };
    let insp = ring(1.0, vec![all]);
    let map = margin_map(&walk(60e3)).unwrap();
    let e = Grid::new(&insp, 1.98, &map, 0.18).unwrap_err();
    assert!(
        matches!(e, InspectionError::AllKeptOut { keep_outs: 1 }),
        "{e}"
    );
    // more than 10⁷ cells: 100 m of barrel in millimetre cells
    let mut big = ring(100.0, vec![]);
    big.cell = 0.001;
    let e = Grid::new(&big, 1.98, &map, 0.18).unwrap_err();
    let n = 100_000.0 * (std::f64::consts::TAU * 1.98 / 0.001).round();
    assert!(
        matches!(e, InspectionError::TooManyCells { cells, .. } if cells == n),
        "{e}"
    );
}

/// The cells' kinds: a keep-out's area is its rectangle's (to a cell's rounding); at 60 kPa
/// the whole ring is reachable but for the band a foothold cannot see beside a keep-out; at
/// 40 kPa the belt of m_s < 0.2 from |φ| ≈ 74.6° cuts everything beyond it off the crown.
#[test]
fn the_cells_kinds() {
    let window = KeepOut {
        s: (0.125, 0.375),
        phi: (65f64.to_radians(), 75f64.to_radians()),
    };
    let insp = ring(1.0, vec![window]);
    let g = Grid::new(&insp, 1.98, &margin_map(&walk(60e3)).unwrap(), 0.18).unwrap();
    assert_eq!((g.ns, g.nc), (100, 1244), "round(2πR / cell)");
    let [keep_out, unreachable, owed, reachable] = g.counts();
    let cell = g.ds * g.dc;
    let rect = 0.25 * 1.98 * 10f64.to_radians();
    assert!(
        (keep_out as f64 * cell - rect).abs() < 0.25 * 0.02 + 0.35 * 0.02,
        "{keep_out}"
    );
    assert_eq!(unreachable, 0, "m_s ≥ 0.38 everywhere at 60 kPa");
    // owed: the cells within 0.18 − 0.06 = 0.12 m of the window, about the window's
    // perimeter × 0.12 m plus the corners' quarter circles
    let perimeter = 2.0 * (0.25 + rect / 0.25);
    let band = perimeter * 0.12 + std::f64::consts::PI * 0.12 * 0.12;
    assert!(
        ((owed as f64) * cell - band).abs() < 0.1 * band,
        "{} vs {band}",
        owed as f64 * cell
    );
    assert_eq!(keep_out + owed + reachable, g.ns * g.nc);

    let g40 = Grid::new(
        &ring(1.0, vec![]),
        1.98,
        &margin_map(&walk(40e3)).unwrap(),
        0.18,
    )
    .unwrap();
    let [_, unreachable, owed, reachable] = g40.counts();
    assert_eq!(owed, 0);
    let share = unreachable as f64 / (g40.ns * g40.nc) as f64;
    let want = (180.0 - 74.6) / 180.0;
    assert!((share - want).abs() < 0.01, "{share} vs {want}");
    for j in 0..g40.nc {
        let phi = g40.phi(j).to_degrees().abs();
        let k = g40.kind(50, j);
        if phi < 74.0 {
            assert_eq!(k, CellKind::Reachable, "φ = {phi}");
        } else if phi > 75.2 {
            assert_eq!(
                k,
                CellKind::Unreachable,
                "φ = {phi}: beyond the belt, cut off"
            );
        }
    }
    assert!(reachable > 0);
}

/// The stripes on the whole ring: the smallest n with 2πR/n ≤ w(1 − o), here
/// ⌈2π·1.98/0.108⌉ = 116, spacing 2πR/116; each runs from s0 + e to s1 − e with
/// e = √((w/2)² − (d/2)²), direction alternating; neighbours are one spacing apart and the
/// transits between them are straight.
#[test]
fn the_route_on_the_whole_ring() {
    let insp = ring(1.0, vec![]);
    let g = Grid::new(&insp, 1.98, &margin_map(&walk(60e3)).unwrap(), 0.18).unwrap();
    let route = plan_route(&g, &insp, 0.18, 0.105).unwrap();
    assert_eq!(route.stripes_planned, 116);
    assert_eq!(route.stripes.len(), 116);
    let d = std::f64::consts::TAU * 1.98 / 116.0;
    assert!((route.spacing - d).abs() < 1e-12);
    let e = (0.06f64 * 0.06 - 0.25 * d * d).sqrt();
    for (k, st) in route.stripes.iter().enumerate() {
        let (a, b) = if k % 2 == 0 {
            (e, 1.0 - e)
        } else {
            (1.0 - e, e)
        };
        assert!(
            (st.s.0 - a).abs() < 1e-9 && (st.s.1 - b).abs() < 1e-9,
            "{k}: {st:?}"
        );
        if k > 0 {
            let dphi = crate::gait::wrap(st.phi - route.stripes[k - 1].phi);
            assert!((dphi * 1.98 - d).abs() < 1e-9, "{k}");
        }
    }
    assert!(
        route.stripes[0].phi.abs() < 0.5 * d / 1.98,
        "starts at the crown"
    );
    // 116 stripes and 115 transits of one spacing: no detour
    let want = 116.0 * (1.0 - 2.0 * e) + 115.0 * d;
    assert!(
        (route.length - want).abs() < 1e-6,
        "{} vs {want}",
        route.length
    );
    assert_eq!(route.path.len(), 2 * 116);
    assert_eq!(route.segments.iter().filter(|s| s.is_none()).count(), 115);
}

/// A transit round a keep-out: the straight way is barred, so A* goes round it on foothold
/// cells, and never through a cell too near the keep-out.
#[test]
fn transits_go_round_keep_outs() {
    let pi = std::f64::consts::PI;
    let block = KeepOut {
        s: (0.4, 0.6),
        phi: (-0.05, 0.05),
    };
    let insp = Inspection::try_new(parts((0.0, 1.0), (-0.3, 0.3), vec![block])).unwrap();
    assert!(!insp.full_ring() && insp.phi.1 < pi);
    let g = Grid::new(&insp, 1.98, &margin_map(&walk(60e3)).unwrap(), 0.18).unwrap();
    let route = plan_route(&g, &insp, 0.18, 0.105).unwrap();
    // every point of the path keeps the cups clear of the keep-out (to the diagonal of a
    // cell: the path joins cell centres)
    let dist = |s: f64, phi: f64| {
        let along = (block.s.0 - s).max(s - block.s.1).max(0.0);
        let round = (block.phi.0 - phi).max(phi - block.phi.1).max(0.0) * 1.98;
        along.hypot(round)
    };
    let mut detours = 0;
    for (k, w) in route.path.windows(2).enumerate() {
        let n = 50;
        for i in 0..=n {
            let f = f64::from(i) / f64::from(n);
            let s = w[0].s + f * (w[1].s - w[0].s);
            let phi = w[0].phi + f * (w[1].phi - w[0].phi);
            assert!(dist(s, phi) >= 0.18 - 0.015, "({s}, {phi}) is too near");
        }
        if route.segments[k].is_none() && (w[1].s - w[0].s).abs() > 0.05 {
            detours += 1;
        }
    }
    // the stripes over the keep-out are cut in two, and the transits between the halves go
    // round it, along the axis
    let numbers: Vec<usize> = route.stripes.iter().map(|s| s.number).collect();
    let cut = numbers.windows(2).filter(|w| w[0] == w[1]).count();
    assert!(cut >= 2, "{:?}", route.stripes);
    assert!(detours >= cut, "{detours} detours for {cut} cut stripes");
}

/// Passes: a foot that sweeps along the axis at φ = 0 (stopping half-way for 100 samples,
/// and wobbling ±3 mm sideways as a tracked foot does) and comes back along c = 6 cm makes,
/// at mid-stripe, one pass over a cell only one of the two lines sees and two over a cell
/// both see (a cell's centre within w/2 = 6 cm of a line: the footprint's disc swept along
/// it; cells within the wobble of that edge are not judged); standing still adds none, a
/// cell at the footprint's edge flickering in and out is one pass, and a mark is made every
/// 2 mm of travel, about w / 2 mm of them over a cell on a line.
#[test]
fn passes_count_the_footprint_s_visits() {
    let insp = ring(1.0, vec![]);
    let g = Grid::new(&insp, 1.98, &margin_map(&walk(60e3)).unwrap(), 0.18).unwrap();
    let f = skinbot_core::Fuselage::try_new(1.98).unwrap();
    let at = |s: f64, c: f64| f.point(&skinbot_core::SkinPoint { s, phi: c / 1.98 });
    let mut cov = Coverage::new(&g, &insp, vec![Some(0), Some(1)]);
    let wobble = |k: i32| 3e-3 * (0.8 * f64::from(k)).sin();
    for k in 0..=600 {
        let s = 0.2 + f64::from(k) * 1e-3;
        cov.sample(&g, &f, 0, at(s, wobble(k)));
        if k == 300 {
            for _ in 0..100 {
                cov.sample(&g, &f, 0, at(s, wobble(k)));
            }
        }
    }
    for k in (0..=600).rev() {
        cov.sample(&g, &f, 1, at(0.2 + f64::from(k) * 1e-3, 0.06 + wobble(k)));
    }
    cov.finish(&g, &f);
    let i = ((0.5 - g.s0) / g.ds) as usize;
    let (mut ones, mut twos, mut edge) = (0, 0, 0);
    for j in 0..g.nc {
        let c = g.c(j);
        let off = |line: f64| g.dc_between(c, line).abs();
        // within the wobble of a footprint's edge: seen by that line or not, but once
        let lines = |r: f64| u16::from(off(0.0) <= r) + u16::from(off(0.06) <= r);
        let x = i * g.nc + j;
        if lines(0.06 - 3.5e-3) != lines(0.06 + 3.5e-3) {
            let p = cov.passes[x];
            assert!(
                (lines(0.06 - 3.5e-3)..=lines(0.06 + 3.5e-3)).contains(&p),
                "c = {c}: {p} passes at a footprint's edge"
            );
            edge += 1;
            continue;
        }
        let near = |line: f64| off(line) <= 0.06;
        let want = u16::from(near(0.0)) + u16::from(near(0.06));
        assert_eq!(cov.passes[x], want, "c = {c}");
        ones += usize::from(want == 1);
        twos += usize::from(want == 2);
        if off(0.0) < 0.005 {
            assert!((55..=65).contains(&cov.seen[x]), "{}", cov.seen[x]);
        }
    }
    // 6 cm apart, 12 cm wide: 6 cells each side and 6 shared, less those at an edge
    assert_eq!(ones + twos + edge, 18, "{ones} + {twos} + {edge}");
    assert!(ones >= 8 && twos >= 4, "{ones} + {twos} + {edge}");
    // a cell seen is on a pass, from the first mark on
    for (x, (seen, passes)) in cov.seen.iter().zip(&cov.passes).enumerate() {
        assert_eq!(
            *seen > 0,
            *passes > 0,
            "cell {x}: seen {seen}, passes {passes}"
        );
    }
}

/// Stripes the frames can pass between: on a strip of the side 20° wide, MODEL.md's count
/// (⌈(0.691 − 0.12)/0.108⌉ + 1 = 7) puts the stripes 0.095 m apart, nearer than the gait's
/// frames pass each other at a stripe's end (the stroke's near end 0.10 m + 5 mm), and the
/// walk gets stuck at the first stripe's end; one stripe fewer, 0.114 m apart (still under
/// w = 0.12 m, so the footprints meet), is walked. Strips of 5.8° and 9° (no count of
/// stripes at least the gap and at most w apart spans them) get stripes exactly the gap
/// apart, centred; every one is walked and its planned coverage whole.
#[test]
fn stripes_are_as_far_apart_as_the_gait_needs() {
    let strip = |deg: f64| {
        let phi = (80f64.to_radians(), (80.0 + deg).to_radians());
        Inspection::try_new(parts((0.0, 0.4), phi, vec![])).unwrap()
    };
    let w = walk(60e3);
    let gap = crate::gait::passing_gap(&w) + 0.002;
    let insp = strip(20.0);
    let g = Grid::new(&insp, 1.98, &margin_map(&w).unwrap(), 0.18).unwrap();
    let spec = plan_route(&g, &insp, 0.18, 0.0).unwrap();
    let width = 1.98 * 20f64.to_radians() - 0.12;
    assert!(
        (spec.spacing - width / 6.0).abs() < 0.01 * g.dc,
        "{}",
        spec.spacing
    );
    let e = crate::gait::plan_segments(&w, &spec.path, 0.18).unwrap_err();
    assert!(e.to_string().contains("gets stuck"), "{e}");
    let fewer = plan_route(&g, &insp, 0.18, gap).unwrap();
    assert_eq!(fewer.stripes.len(), 6);
    assert!((gap..0.12).contains(&fewer.spacing), "{}", fewer.spacing);
    for (deg, stripes) in [(20.0, 6), (9.0, 3), (5.8, 2)] {
        let (plan, _) = InspectionPlan::new(&w, strip(deg), 0.18).expect("walked");
        let r = &plan.route;
        assert_eq!(r.stripes.len(), stripes, "{deg}°");
        assert!(
            r.spacing >= gap - 1e-12 && r.spacing <= 0.12,
            "{deg}°: {}",
            r.spacing
        );
        let planned = plan.planned();
        assert!(planned.reachable_coverage > 0.99, "{deg}°: {planned:?}");
    }
}
