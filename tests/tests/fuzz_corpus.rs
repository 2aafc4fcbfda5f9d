//! Replays the fuzz targets' corpora (`fuzz/corpus/<target>/`) on stable,
//! so CI exercises every seed even where cargo-fuzz (nightly) does not run.

#[test]
fn qp_corpus() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/qp");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus") {
        let data = std::fs::read(entry.expect("entry").path()).expect("input");
        ergo_tests::fuzz::qp(&data);
        n += 1;
    }
    assert!(n >= 5, "{n} inputs in {}", dir.display());
}

#[test]
fn control_corpus() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/control");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus") {
        let data = std::fs::read(entry.expect("entry").path()).expect("input");
        ergo_tests::fuzz::control(&data);
        n += 1;
    }
    assert!(n >= 5, "{n} inputs in {}", dir.display());
}
