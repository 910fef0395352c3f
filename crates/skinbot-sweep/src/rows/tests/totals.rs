//! The totals of small tables built here, against numbers worked out by hand: pass rates,
//! invalid cases, and nearest-rank percentiles of the finite values.

use crate::rows::{percentile, totals};
use serde_json::json;
use skinbot_table::{Column, Table};

#[test]
fn percentiles_are_the_nearest_rank() {
    let v: Vec<f64> = (1..=20).map(f64::from).collect();
    assert_eq!(percentile(&v, 0.05), 1.0);
    assert_eq!(percentile(&v, 0.50), 10.0);
    assert_eq!(percentile(&v, 0.95), 19.0);
    assert_eq!(percentile(&v, 1.0), 20.0);
    assert_eq!(percentile(&[3.0], 0.05), 3.0);
    assert!(percentile(&[], 0.5).is_nan());
}

/// A table of text, flag and f64 columns, each `(name, values)`, in that order.
fn hand_table(
    text: &[(&str, &[&str])],
    flags: &[(&str, &[bool])],
    f64s: &[(&str, &[f64])],
) -> Table {
    let mut t = Table::default();
    for (name, v) in text {
        t.push(name, Column::Str(v.iter().map(|s| s.to_string()).collect()));
    }
    for (name, v) in flags {
        t.push(name, Column::Bool(v.to_vec()));
    }
    for (name, v) in f64s {
        t.push(name, Column::F64(v.to_vec()));
    }
    t
}

#[test]
fn totals_of_a_run_table_by_hand() {
    let nan = f64::NAN;
    let t = hand_table(
        &[
            (
                "controller",
                &[
                    "blf-fuzzy",
                    "smc",
                    "blf-fuzzy",
                    "blf-fuzzy",
                    "smc",
                    "blf-fuzzy",
                ],
            ),
            (
                "fault",
                &["", "", "", "invalid scenario: x", "invalid scenario: y", ""],
            ),
        ],
        &[
            ("completed", &[true, true, true, false, false, true]),
            ("within_barrier", &[true, false, true, false, false, true]),
            ("attached", &[true, true, false, false, false, true]),
        ],
        &[
            ("error_max_abs", &[0.004, 0.01, 0.002, nan, nan, 0.003]),
            ("adhesion_margin_min", &[0.5, 0.2, -0.1, nan, nan, 0.4]),
            ("torque_tv", &[10.0, 20.0, 30.0, nan, nan, 40.0]),
            ("barrier_usage_max", &[0.5, 0.9, 0.7, nan, nan, 0.6]),
        ],
    );
    // blf-fuzzy: rows 0, 2, 3, 5; row 3 did not run. Completed 0, 2, 5; within 0, 2, 5;
    // attached 0, 5; all three 0, 5. Of three finite values a, b, c sorted, the nearest
    // ranks of 5%, 50%, 95% are the 1st, 2nd and 3rd.
    // smc: rows 1, 4; row 4 did not run. One finite value: every percentile is it.
    let expected = json!({
        "blf-fuzzy": {
            "cases": 4, "invalid": 1,
            "completed": 0.75, "within_barrier": 0.75, "attached": 0.5, "pass": 0.5,
            "error_max_abs_m": { "p5": 0.002, "p50": 0.003, "p95": 0.004, "max": 0.004 },
            "adhesion_margin_min": { "p5": -0.1, "p50": 0.4, "p95": 0.5, "min": -0.1 },
            "torque_tv_nm": { "p5": 10.0, "p50": 30.0, "p95": 40.0, "max": 40.0 },
            "barrier_usage_max": { "p5": 0.5, "p50": 0.6, "p95": 0.7, "max": 0.7 },
        },
        "smc": {
            "cases": 2, "invalid": 1,
            "completed": 0.5, "within_barrier": 0.0, "attached": 0.5, "pass": 0.0,
            "error_max_abs_m": { "p5": 0.01, "p50": 0.01, "p95": 0.01, "max": 0.01 },
            "adhesion_margin_min": { "p5": 0.2, "p50": 0.2, "p95": 0.2, "min": 0.2 },
            "torque_tv_nm": { "p5": 20.0, "p50": 20.0, "p95": 20.0, "max": 20.0 },
            "barrier_usage_max": { "p5": 0.9, "p50": 0.9, "p95": 0.9, "max": 0.9 },
        },
    });
    assert_eq!(totals(&t), expected);
}

#[test]
fn totals_of_a_walk_table_by_hand() {
    let nan = f64::NAN;
    let t = hand_table(
        &[
            ("controller", &["smc", "smc", "smc"]),
            ("fault", &["", "", "phase 2: adhesion lost"]),
        ],
        &[
            ("completed", &[true, true, false]),
            ("attached", &[true, false, false]),
        ],
        &[
            ("error_max_abs", &[0.001, 0.002, 0.004]),
            ("adhesion_margin_min", &[0.5, -0.2, 0.1]),
            ("coverage", &[0.9, 0.8, nan]),
            ("reachable_coverage", &[1.0, 0.95, nan]),
            ("static_margin_min", &[nan, nan, nan]),
        ],
    );
    // no barrier column: a walk passes when it completed attached (row 0 only). Of two
    // values the nearest ranks of 5% and 50% are the 1st, of 95% the 2nd; of none, null.
    let expected = json!({
        "smc": {
            "cases": 3, "invalid": 0,
            "completed": 2.0 / 3.0, "attached": 1.0 / 3.0, "pass": 1.0 / 3.0,
            "error_max_abs_m": { "p5": 0.001, "p50": 0.002, "p95": 0.004, "max": 0.004 },
            "adhesion_margin_min": { "p5": -0.2, "p50": 0.1, "p95": 0.5, "min": -0.2 },
            "coverage": { "p5": 0.8, "p50": 0.8, "p95": 0.9, "min": 0.8 },
            "reachable_coverage": { "p5": 0.95, "p50": 0.95, "p95": 1.0, "min": 0.95 },
            "static_margin_min": { "p5": null, "p50": null, "p95": null, "min": null },
        },
    });
    assert_eq!(totals(&t), expected);
}
