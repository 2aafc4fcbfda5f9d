//! Replays the seed corpora of ergo-fri's fuzz targets
//! (`fuzz/corpus/fri_*/`) under stable `cargo test`, so CI exercises every
//! seed even where cargo-fuzz (nightly) does not run.

#[path = "fuzz/checks.rs"]
mod checks;

fn replay(target: &str, check: fn(&[u8])) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let data = std::fs::read(entry.expect("entry").path()).expect("input");
        check(&data);
        n += 1;
    }
    assert!(n >= 4, "{n} inputs in {}", dir.display());
}

#[test]
fn fri_monitoring_corpus() {
    replay("fri_monitoring", checks::monitoring);
}

#[test]
fn fri_command_corpus() {
    replay("fri_command", checks::command);
}

#[test]
fn fri_krc_corpus() {
    replay("fri_krc", checks::krc);
}

#[test]
fn fri_session_corpus() {
    replay("fri_session", checks::session);
}
