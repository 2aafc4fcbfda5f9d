//! Replays the fuzz targets' corpora (`fuzz/corpus/<target>/`) on stable,
//! so CI exercises every seed even where cargo-fuzz (nightly) does not run.

/// Runs `target` on every input in `fuzz/corpus/<name>/`.
fn replay(name: &str, target: fn(&[u8])) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(name);
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus") {
        let data = std::fs::read(entry.expect("entry").path()).expect("input");
        target(&data);
        n += 1;
    }
    assert!(n >= 5, "{n} inputs in {}", dir.display());
}

#[test]
fn qp_corpus() {
    replay("qp", ergo_tests::fuzz::qp);
}

#[test]
fn control_corpus() {
    replay("control", ergo_tests::fuzz::control);
}

#[test]
fn robot_corpus() {
    replay("robot", ergo_tests::fuzz::robot);
}
