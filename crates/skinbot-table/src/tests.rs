//! A table as CSV (written out by hand here) and as Parquet: read back equal to itself, a
//! value that is not finite as NULL, and a file that is not one of skinbot's tables refused.

use super::*;
use parquet::data_type::Int32Type;

/// A file of `bytes` in a fresh temporary directory for test `name`, open for reading.
fn file_of(name: &str, bytes: &[u8]) -> std::fs::File {
    let dir =
        std::env::temp_dir().join(format!("skinbot-table-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("t.parquet");
    std::fs::write(&p, bytes).unwrap();
    let f = std::fs::File::open(&p).unwrap();
    // the open file stays readable once its name is gone
    std::fs::remove_dir_all(&dir).unwrap();
    f
}

/// A table of every column type, with text that CSV must quote.
fn every_type(x: Vec<f64>) -> Table {
    let mut t = Table::default();
    t.push("x", Column::F64(x));
    t.push("n", Column::I64(vec![3, -4, i64::MAX]));
    t.push("ok", Column::Bool(vec![true, false, true]));
    t.push(
        "a,b",
        Column::Str(vec![
            "plain".into(),
            "with, comma".into(),
            "say \"hi\"".into(),
        ]),
    );
    t
}

/// `t` through Parquet and back, with its metadata.
fn round_trip(name: &str, t: &Table, meta: &[(&str, String)]) -> (Table, Vec<(String, String)>) {
    let bytes = t.to_parquet(meta).unwrap();
    Table::from_parquet(file_of(name, &bytes), "t.parquet").unwrap()
}

/// The refusal of `bytes` as a Parquet table.
fn refused(name: &str, bytes: &[u8]) -> String {
    match Table::from_parquet(file_of(name, bytes), "t.parquet") {
        Ok(_) => panic!("{name}: read"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn csv_is_a_header_and_a_line_a_row() {
    let t = every_type(vec![1.0, 0.1, f64::NAN]);
    assert_eq!(t.rows(), 3);
    assert_eq!(
        t.to_csv(),
        "x,n,ok,\"a,b\"\n\
         1.0,3,true,plain\n\
         0.1,-4,false,\"with, comma\"\n\
         ,9223372036854775807,true,\"say \"\"hi\"\"\"\n"
    );
    assert_eq!(Table::default().to_csv(), "\n");
}

#[test]
fn a_table_read_back_from_parquet_is_itself() {
    let t = every_type(vec![1.0, -0.1, 1e300]);
    let meta = [
        ("sweep_json", "{\"seed\": 3}".to_string()),
        ("shard", String::new()),
    ];
    let (back, kv) = round_trip("same", &t, &meta);
    assert_eq!(back, t);
    assert_eq!(
        kv,
        [
            ("sweep_json".to_string(), "{\"seed\": 3}".to_string()),
            ("shard".to_string(), String::new())
        ]
    );
    // no rows is a table too
    let mut empty = Table::default();
    empty.push("case", Column::I64(Vec::new()));
    assert_eq!(round_trip("empty", &empty, &[]).0, empty);
}

#[test]
fn a_value_that_is_not_finite_is_null() {
    let mut t = Table::default();
    t.push("x", Column::F64(vec![1.5, f64::NAN, f64::INFINITY, -2.0]));
    let bytes = t.to_parquet(&[]).unwrap();
    // as the parquet crate reads the file: NULL where the value was not finite
    let reader = SerializedFileReader::new(file_of("null-raw", &bytes)).unwrap();
    let fields: Vec<Field> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| r.unwrap().get_column_iter().next().unwrap().1.clone())
        .collect();
    assert_eq!(
        fields,
        [
            Field::Double(1.5),
            Field::Null,
            Field::Null,
            Field::Double(-2.0)
        ]
    );
    // and as the table reads it: NaN
    let (back, _) = round_trip("null", &t, &[]);
    let x = back.f64s("x");
    assert_eq!((x.len(), x[0], x[3]), (4, 1.5, -2.0));
    assert!(x[1].is_nan() && x[2].is_nan());
}

/// A Parquet file of one INT32 column, which skinbot does not write.
fn int32_file() -> Vec<u8> {
    let field = Type::primitive_type_builder("n", Physical::INT32)
        .with_repetition(Repetition::REQUIRED)
        .build()
        .unwrap();
    let schema = Type::group_type_builder("other")
        .with_fields(vec![Arc::new(field)])
        .build()
        .unwrap();
    let mut buf = Vec::new();
    let props = Arc::new(WriterProperties::builder().build());
    let mut w = SerializedFileWriter::new(&mut buf, Arc::new(schema), props).unwrap();
    let mut rg = w.next_row_group().unwrap();
    let mut c = rg.next_column().unwrap().unwrap();
    c.typed::<Int32Type>()
        .write_batch(&[1, 2], None, None)
        .unwrap();
    c.close().unwrap();
    rg.close().unwrap();
    w.close().unwrap();
    buf
}

#[test]
fn a_file_that_is_not_a_skinbot_table_is_refused() {
    let e = refused("text", b"case,controller\n0,smc\n");
    assert!(e.starts_with("t.parquet: not a Parquet file: "), "{e}");
    assert!(refused("no-bytes", b"").starts_with("t.parquet: not a Parquet file: "));
    // a real table cut short: its footer is gone
    let whole = every_type(vec![1.0, 2.0, 3.0]).to_parquet(&[]).unwrap();
    let e = refused("cut", &whole[..whole.len() - 20]);
    assert!(e.starts_with("t.parquet: "), "{e}");
    assert_eq!(
        refused("int32", &int32_file()),
        "t.parquet: column n of type INT32: not a skinbot sweep table"
    );
}

/// A table of `case` and `row`, the row's position in its part.
fn part(cases: &[i64], first_row: i64) -> Table {
    let mut t = Table::default();
    t.push("case", Column::I64(cases.to_vec()));
    let rows = (first_row..first_row + cases.len() as i64).collect();
    t.push("row", Column::I64(rows));
    t
}

#[test]
fn parts_concatenate_in_case_order() {
    let t = Table::concat_sorted(&[part(&[0, 0, 2], 0), part(&[1, 3, 1], 10)]).unwrap();
    assert_eq!(t.column("case"), Some(&Column::I64(vec![0, 0, 1, 1, 2, 3])));
    // rows of one case keep their order
    assert_eq!(
        t.column("row"),
        Some(&Column::I64(vec![0, 1, 10, 12, 2, 11]))
    );
    let mut other = part(&[1], 0);
    other.names[1] = "line".into();
    let e = Table::concat_sorted(&[part(&[0], 0), other]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the parts have different columns (not the same sweep)"
    );
    let mut no_case = part(&[0], 0);
    no_case.names[0] = "index".into();
    assert_eq!(
        Table::concat_sorted(&[no_case]).unwrap_err().to_string(),
        "no case column"
    );
    assert_eq!(
        Table::concat_sorted(&[]).unwrap_err().to_string(),
        "no parts"
    );
}
