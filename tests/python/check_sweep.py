"""Independent reader of a skinbot sweep's results: the Parquet table read by pyarrow and
queried by DuckDB, against the sweep.json beside it.

Usage: check_sweep.py DIR ROWS
  DIR   the sweep's output directory (results.parquet, sweep.json)
  ROWS  the number of rows expected
Checks: the columns are typed (case, seed, steps int64; controller, fault, adhesion_limit
string; completed, within_barrier, attached bool; every metric double), the row count, one
row per (case, controller), and the pass rates and extremes of sweep.json recomputed in SQL
by DuckDB from the file alone. Prints 'N passed, N failed'; exit code 0 when none failed.
"""
import json
import math
import os
import sys

import duckdb
import pyarrow as pa
import pyarrow.parquet as pq


def main() -> int:
    d, rows = sys.argv[1], int(sys.argv[2])
    path = os.path.join(d, "results.parquet")
    doc = json.load(open(os.path.join(d, "sweep.json"), encoding="utf-8"))
    passed = failed = 0

    def check(ok, what):
        nonlocal passed, failed
        if ok:
            passed += 1
        else:
            failed += 1
            print(f"FAILED: {what}")

    t = pq.read_table(path)
    s = t.schema
    for name in ("case", "seed", "periods"):
        check(s.field(name).type == pa.int64(), f"{name} is int64, not {s.field(name).type}")
    for name in ("controller", "fault", "adhesion_limit"):
        check(s.field(name).type == pa.string(), f"{name} is a string, not {s.field(name).type}")
    for name in ("completed", "within_barrier", "attached"):
        check(s.field(name).type == pa.bool_(), f"{name} is bool, not {s.field(name).type}")
    for name in ("error_max_abs", "error_rms_x", "torque_tv", "adhesion_margin_min", "barrier_usage_max"):
        check(s.field(name).type == pa.float64(), f"{name} is double, not {s.field(name).type}")
    check(t.num_rows == rows, f"{t.num_rows} rows, expected {rows}")
    check(t.num_rows == doc["rows"], f"sweep.json says {doc['rows']} rows")

    con = duckdb.connect()
    q = lambda sql: con.execute(sql.replace("FROM T", f"FROM read_parquet('{path}')")).fetchall()
    dup = q("SELECT count(*) FROM (SELECT \"case\", controller, count(*) AS n FROM T GROUP BY ALL HAVING n > 1)")
    check(dup[0][0] == 0, "one row per (case, controller)")
    got = q(
        "SELECT controller, count(*), avg(completed::INT), avg(within_barrier::INT), avg(attached::INT), "
        "avg((completed AND within_barrier AND attached)::INT), max(error_max_abs), min(adhesion_margin_min) "
        "FROM T GROUP BY controller ORDER BY controller"
    )
    totals = doc["totals"]
    check(sorted(totals) == [g[0] for g in got], f"controllers {sorted(totals)} vs {[g[0] for g in got]}")
    for c, n, done, within, attached, ok, emax, mmin in got:
        tt = totals.get(c, {})
        check(tt.get("cases") == n, f"{c}: {n} cases in the table, {tt.get('cases')} in sweep.json")
        for key, v in (("completed", done), ("within_barrier", within), ("attached", attached), ("pass", ok)):
            check(math.isclose(tt.get(key, -1), v, abs_tol=1e-12), f"{c}: {key} {v} vs sweep.json {tt.get(key)}")
        check(tt["error_max_abs_m"]["max"] == emax, f"{c}: max error {emax} vs {tt['error_max_abs_m']['max']}")
        check(tt["adhesion_margin_min"]["min"] == mmin, f"{c}: min margin {mmin} vs {tt['adhesion_margin_min']['min']}")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
