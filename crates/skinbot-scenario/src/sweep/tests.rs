//! Sweeps: cases are functions of (seed, index) alone, the grid is enumerated as documented,
//! the draws follow their distributions and scale their base values, and a bad sweep file is
//! refused by the field's name.

use super::*;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture() -> Sweep {
    Sweep::load(&root().join("tests/fixtures/sweep-small.toml")).expect("the test sweep")
}

/// A sweep file with `body` after a base scenario line, in a fresh temporary directory.
fn sweep_file(name: &str, body: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("skinbot-sweep-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("s.toml");
    let scenario = root().join("scenarios/paper.toml");
    std::fs::write(
        &p,
        format!("scenario = {:?}\n{body}", scenario.display().to_string()),
    )
    .unwrap();
    p
}

fn number_at(case: &Case, key: &str) -> Value {
    case.overrides
        .iter()
        .rev()
        .find(|o| o.key == key)
        .map(|o| o.value.clone())
        .unwrap_or_else(|| panic!("no override of {key}"))
}

#[test]
fn cases_depend_on_the_seed_and_the_index_alone() {
    let s = fixture();
    assert_eq!(s.cases(), 12, "2 grid points × 6 samples");
    let five = s.case(5);
    // the same case whatever was drawn before, and from another load of the file
    let _ = (s.case(3), s.case(11));
    assert_eq!(s.case(5), five);
    assert_eq!(fixture().case(5), five);
    // cases differ from each other, and with the seed
    assert_ne!(s.case(4).values, five.values);
    let mut other = s.clone();
    other.seed += 1;
    assert_ne!(other.case(5).values, five.values);
    // the grid varies slowest, the samples fastest; every grid point has the same draws
    for i in 0..12 {
        let k1 = number_at(&s.case(i), "controller.blf.k1");
        let want = if i < 6 { 8.0 } else { 12.0 };
        assert_eq!(k1, Value::Array(vec![Value::Float(want); 3]), "case {i}");
        if i >= 6 {
            assert_eq!(s.case(i).values[1..], s.case(i - 6).values[1..], "case {i}");
        }
    }
    // the fixed overrides come first
    assert_eq!(five.overrides[0].key, "simulation.duration_s");
}

#[test]
fn draws_follow_their_distributions_and_scale_the_base() {
    let s = fixture();
    let mut factors = Vec::new();
    for i in 0..s.cases() {
        let c = s.case(i);
        let f = number(&c.values[1]).unwrap();
        assert!((0.7..1.3).contains(&f), "uniform [0.7, 1.3): {f}");
        // robot.m1 = the paper's 6 kg × the factor, exactly
        assert_eq!(number_at(&c, "robot.m1"), Value::Float(6.0 * f));
        factors.push(f);
        // the truncated normal, per component of friction.coulomb's three
        let Value::Array(fr) = &c.values[2] else {
            panic!("{:?}", c.values[2])
        };
        assert_eq!(fr.len(), 3);
        for x in fr {
            let x = number(x).unwrap();
            assert!((0.0..=1.0).contains(&x), "{x}");
        }
    }
    // integers stay integers: a range over the control rate
    let p = sweep_file(
        "integer",
        "[[parameter]]\nkey = \"simulation.control_rate_hz\"\nrange = { start = 500.0, stop = 1000.0, steps = 2 }\n",
    );
    let ints = Sweep::load(&p).expect("a range over an integer");
    assert_eq!(
        number_at(&ints.case(0), "simulation.control_rate_hz"),
        Value::Integer(500)
    );
    // a larger sweep: the mean of U(0.7, 1.3) is 1 within 4 standard errors
    let mut big = s.clone();
    big.samples = 4000;
    let n = big.samples;
    let mean = (0..n)
        .map(|i| number(&big.case(i).values[1]).unwrap())
        .sum::<f64>()
        / n as f64;
    let se = 0.6 / 12f64.sqrt() / (n as f64).sqrt();
    assert!((mean - 1.0).abs() < 4.0 * se, "{mean} ± {se}");
    assert!(factors.windows(2).any(|w| w[0] != w[1]));
}

/// A number for a vector sets every component; with `scale`, it scales every component.
#[test]
fn a_number_for_a_vector_fills_it() {
    let p = sweep_file(
        "broadcast",
        "[[parameter]]\nkey = \"controller.blf.k1\"\nvalues = [8.0, 12.5]\n\n[[parameter]]\nkey = \"controller.blf.k2\"\nvalues = [2.0]\nscale = true\n",
    );
    let s = Sweep::load(&p).unwrap();
    let c = s.case(1);
    assert_eq!(c.values[0], Value::Float(12.5), "one value in the results");
    assert_eq!(
        number_at(&c, "controller.blf.k1"),
        Value::Array(vec![Value::Float(12.5); 3])
    );
    // the paper's k2 = [100, 100, 100], doubled
    assert_eq!(
        number_at(&c, "controller.blf.k2"),
        Value::Array(vec![Value::Float(200.0); 3])
    );
    let sc = s.scenario(&c).unwrap();
    assert_eq!(sc.blf().gains().k1.x, 12.5);
}

#[test]
fn every_case_of_the_fixture_is_a_valid_scenario() {
    let s = fixture();
    for i in 0..s.cases() {
        let sc = s.scenario(&s.case(i)).unwrap();
        assert_eq!(sc.simulation().duration_s(), 2.0);
    }
}

#[test]
fn bad_sweep_files_are_refused_by_name() {
    let refused = |name: &str, body: &str, field: &str, says: &str| {
        let e = Sweep::load(&sweep_file(name, body)).unwrap_err();
        assert_eq!(e.field, field, "{name}: {e}");
        assert!(e.message.contains(says), "{name}: {e}");
        assert!(!e.to_string().contains('\n'), "one line: {e}");
    };
    refused("unknown", "sampels = 3\n", "sampels", "unknown field");
    refused(
        "empty_range",
        "[[parameter]]\nkey = \"robot.m1\"\nrange = { start = 1.0, stop = 2.0, steps = 0 }\n",
        "parameter[0].range.steps",
        "0: must be an integer in [1, 10000000]",
    );
    refused(
        "negative_std",
        "samples = 3\n[[parameter]]\nkey = \"robot.m1\"\nnormal = { mean = 6.0, std = -1.0 }\n",
        "parameter[0].normal.std",
        "-1: must be finite and > 0",
    );
    refused(
        "zero_samples",
        "samples = 0\n[[parameter]]\nkey = \"robot.m1\"\nuniform = { low = 5.0, high = 7.0 }\n",
        "samples",
        "0: must be an integer in [1, 10000000]",
    );
    refused(
        "no_values",
        "[[parameter]]\nkey = \"robot.m1\"\nvalues = []\n",
        "parameter[0].values",
        "0 values: must be at least 1 value",
    );
    refused(
        "low_high",
        "[[parameter]]\nkey = \"robot.m1\"\nuniform = { low = 7.0, high = 5.0 }\n",
        "parameter[0].uniform.high",
        "5: must be finite and > 7",
    );
    refused(
        "two_sources",
        "[[parameter]]\nkey = \"robot.m1\"\nvalues = [1.0]\nuniform = { low = 5.0, high = 7.0 }\n",
        "parameter[0]",
        "exactly one",
    );
    refused(
        "unknown_scenario_key",
        "[[parameter]]\nkey = \"robot.m2\"\nvalues = [1.0]\n",
        "parameter",
        "unknown field `m2`",
    );
    refused(
        "bad_value",
        "[[parameter]]\nkey = \"robot.m1\"\nvalues = [6.0, -1.0]\n",
        "parameter",
        "case 1",
    );
    refused(
        "scale_missing",
        "[[parameter]]\nkey = \"robot.nothing\"\nvalues = [2.0]\nscale = true\n",
        "parameter[0].keys[0]",
        "scale = true needs a number",
    );
    refused(
        "samples_without_draws",
        "samples = 5\n[[parameter]]\nkey = \"robot.m1\"\nvalues = [6.0]\n",
        "samples",
        "random parameter",
    );
    refused(
        "tail",
        "samples = 2\n[[parameter]]\nkey = \"robot.m1\"\nnormal = { mean = 0.0, std = 1.0, low = 4.0, high = 10.0 }\n",
        "parameter[0].normal",
        "the window holds 3.2e-5",
    );
    refused(
        "kind",
        "[[parameter]]\nkey = \"controller.kind\"\nvalues = [\"smc\"]\n",
        "parameter[0].keys[0]",
        "controllers",
    );
    refused(
        "twice",
        "[[parameter]]\nkey = \"robot.m1\"\nvalues = [6.0]\n[[parameter]]\nkey = \"robot\"\nvalues = [{ m1 = 7.0 }]\nname = \"r\"\n",
        "parameter[1].keys[0]",
        "set by parameter[0] too",
    );
    refused(
        "wrap",
        "[[parameter]]\nkey = \"robot.m1\"\nrange = { start = 5.0, stop = 7.0, steps = 5000 }\n[[parameter]]\nkey = \"robot.r1\"\nrange = { start = 0.04, stop = 0.06, steps = 5000 }\n",
        "parameter",
        "more than 10000000 points",
    );
    refused("syntax", "samples = [1,\n", "(file)", "(line 2, column 14)");
    refused(
        "controller",
        "controllers = [\"pid\"]\n",
        "controllers[0]",
        "blf-fuzzy or smc",
    );
    refused(
        "no_keys",
        "[[parameter]]\nkeys = []\nvalues = [1.0]\n",
        "parameter[0].keys",
        "0 values: must be at least 1 value",
    );
    refused(
        "range_start",
        "[[parameter]]\nkey = \"robot.m1\"\nrange = { start = nan, stop = 2.0, steps = 2 }\n",
        "parameter[0].range.start",
        "NaN: must be finite",
    );
    refused(
        "truncation",
        "samples = 2\n[[parameter]]\nkey = \"robot.m1\"\nnormal = { mean = 6.0, std = 1.0, low = 7.0, high = 5.0 }\n",
        "parameter[0].normal.high",
        "5: must be finite and > 7",
    );
    refused(
        "truncation_nan",
        "samples = 2\n[[parameter]]\nkey = \"robot.m1\"\nnormal = { mean = 6.0, std = 1.0, low = nan }\n",
        "parameter[0].normal.low",
        "NaN: must be finite",
    );
    refused(
        "sigma",
        "samples = 2\n[[parameter]]\nkey = \"robot.m1\"\nlognormal = { mu = 1.0, sigma = 0.0 }\n",
        "parameter[0].lognormal.sigma",
        "0: must be finite and > 0",
    );
}

/// An infinite bound on its own side of a truncated normal is no truncation there, as when
/// it is left out.
#[test]
fn an_infinite_bound_is_no_truncation() {
    let p = sweep_file(
        "unbounded",
        "samples = 2\n[[parameter]]\nkey = \"robot.m1\"\nnormal = { mean = 6.0, std = 0.1, low = -inf, high = inf }\n",
    );
    let s = Sweep::load(&p).expect("an untruncated normal");
    match &s.parameters[0].source {
        Source::Normal(_, lo, hi) => assert_eq!((*lo, *hi), (f64::NEG_INFINITY, f64::INFINITY)),
        other => panic!("{other:?}"),
    }
}
