//! Replays the corpus of the fuzz target `softhand_frames`
//! (`fuzz/corpus/softhand_frames/`) on stable, so CI runs every seed even
//! where cargo-fuzz (nightly) does not.

use ergo_softhand::fuzzing::{record, run};
use ergo_softhand::{HandConfig, Master, Phase};

fn corpus() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/softhand_frames")
}

#[test]
fn softhand_frames_corpus() {
    let mut n = 0;
    for entry in std::fs::read_dir(corpus()).expect("corpus") {
        let path = entry.expect("entry").path();
        let data = std::fs::read(&path).expect("input");
        if let Err(e) = run(&data) {
            panic!("{}: {e:?}", path.display());
        }
        n += 1;
    }
    assert!(n >= 42, "{n} inputs in {}", corpus().display());
}

#[test]
fn the_session_seed_reaches_the_running_phase() {
    // The seed is only useful if it walks the master through boot and
    // configuration; replay it into a master and check.
    let data = std::fs::read(corpus().join("session")).expect("session seed");
    let mut master = Master::new(HandConfig::default()).expect("config");
    let (mut bytes, mut now_us, mut phases) = (&data[..], 0, Vec::new());
    while let Some((frame, command, rest)) = record(bytes) {
        master.on_frame(&frame, now_us);
        now_us += 1000;
        let _ = master.cycle(now_us, command);
        phases.push(master.status().phase);
        bytes = rest;
    }
    assert!(bytes.is_empty());
    assert!(phases.contains(&Phase::Configuring));
    assert!(phases.contains(&Phase::Running), "{:?}", phases.last());
}
