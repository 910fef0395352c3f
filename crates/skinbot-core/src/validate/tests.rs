//! Messages and limits of the rule book.

use super::*;
use std::string::ToString;

#[test]
fn messages() {
    let e = ParamError::new("b", 0.0, Limit::POSITIVE).at(1);
    assert_eq!(e.to_string(), "b[1] = 0: must be finite and > 0");
    let e = ParamError::new(
        "alpha",
        2.0943951023931953,
        Limit::Within {
            lo: -core::f64::consts::FRAC_PI_2,
            hi: core::f64::consts::FRAC_PI_2,
            lo_open: false,
            hi_open: false,
        },
    )
    .in_radians();
    assert_eq!(
        e.to_string(),
        "alpha = 120°: must be finite, in [-90°, 90°]"
    );
    let mut s = std::string::String::new();
    e.write_value_and_limit(&mut s, "").unwrap();
    assert_eq!(s, "120: must be finite, in [-90, 90] degrees");
    let e = ParamError::new("k2", 0.4, Limit::Above(0.5))
        .at(0)
        .because("K2 − I/2 > 0");
    assert_eq!(
        e.to_string(),
        "k2[0] = 0.4: must be finite and > 0.5 (K2 − I/2 > 0)"
    );
    let e = ParamError::new("r_min", 1.5e-10, Limit::AtLeast(1e-300));
    assert_eq!(
        e.to_string(),
        "r_min = 1.5e-10: must be finite and >= 1e-300"
    );
    let e = ParamError::new("points", 1.0 / 0.0, Limit::Finite).at2(3, 2);
    assert_eq!(e.to_string(), "points[3][2] = inf: must be finite");
    assert_eq!(
        check_count("points", 0, 1, 64).unwrap_err().to_string(),
        "points = 0 values: must be between 1 and 64 values"
    );
}

#[test]
fn limits_admit_what_they_say() {
    let open = Limit::Within {
        lo: 0.0,
        hi: 1.0,
        lo_open: true,
        hi_open: true,
    };
    let closed = Limit::Within {
        lo: 0.0,
        hi: 1.0,
        lo_open: false,
        hi_open: false,
    };
    for (v, o, c) in [
        (0.0, false, true),
        (1.0, false, true),
        (0.5, true, true),
        (1.5, false, false),
    ] {
        assert_eq!(open.admits(v), o, "{v}");
        assert_eq!(closed.admits(v), c, "{v}");
    }
    assert!(!Limit::POSITIVE.admits(0.0) && Limit::NON_NEGATIVE.admits(0.0));
    assert!(!Limit::NON_NEGATIVE.admits(f64::NAN) && !Limit::Finite.admits(f64::INFINITY));
    let rate = Limit::WholeNanosecondRate { max_hz: 1_000_000 };
    assert!(rate.admits(1000.0) && rate.admits(1.0) && rate.admits(1_000_000.0));
    assert!(!rate.admits(3.0) && !rate.admits(2_000_000.0) && !rate.admits(0.0));
    let whole = Limit::WholePeriods { period_s: 1e-3 };
    assert!(whole.admits(20.0) && whole.admits(1e-3) && !whole.admits(5e-4) && !whole.admits(0.0));
    let ns = Limit::WholeNanoseconds { max_s: 1e6 };
    assert!(
        ns.admits(6.0)
            && ns.admits(0.1)
            && ns.admits(1e-9)
            && !ns.admits(1.5e-9)
            && !ns.admits(0.0)
    );
    let int = Limit::Integer { lo: 1, hi: 1000 };
    assert!(int.admits(1.0) && int.admits(1000.0) && !int.admits(0.0) && !int.admits(2.5));
}
