//! `lunacam stress`: the built-in table of extreme cases runs, passes, and writes its files.

mod common;
use common::{expect_exit, lunacam, read_csv};

#[test]
fn stress_passes_and_writes_the_csv_with_the_contracted_columns() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stress");
    let (stdout, _) = expect_exit(
        lunacam().args(["stress", "--out", out.to_str().unwrap()]),
        0,
    );
    assert!(stdout.contains("all rows pass"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("stress.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "case,parameters,method,value,reference,rel_error,status"
    );
    let (_, records) = read_csv(&out.join("stress.csv"));
    let mut rows = 0;
    for rec in &records {
        assert_eq!(rec.len(), 7);
        let value: f64 = rec[3].parse().unwrap();
        let rel: f64 = rec[5].parse().unwrap();
        assert!(value.is_finite() && value >= 0.0, "{rec:?}");
        assert!(rel <= 1e-10, "{rec:?}");
        assert_eq!(&rec[6], "pass");
        rows += 1;
    }
    // every group, each weighting, several methods
    assert!(rows > 600, "{rows} rows");
    for needle in [
        "distance:",
        "pixel:",
        "boundary:",
        "phase:",
        "radiance:",
        "irradiance",
        "film-area",
        "solid-angle",
        ",exact,",
        ",adaptive,",
    ] {
        assert!(csv.contains(needle), "no row with {needle:?}");
    }
    let md = std::fs::read_to_string(out.join("stress.md")).unwrap();
    assert!(md.contains("| group | method | rows | failed | worst rel_error |"));

    // a second run into the same folder is refused without --force (exit 2), allowed with it
    expect_exit(
        lunacam().args(["stress", "--out", out.to_str().unwrap()]),
        2,
    );
    expect_exit(
        lunacam().args(["stress", "--out", out.to_str().unwrap(), "--force"]),
        0,
    );
}
