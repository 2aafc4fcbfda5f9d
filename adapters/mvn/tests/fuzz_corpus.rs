//! Replays the corpora of the cargo-fuzz targets `mvn_parse` and
//! `mvn_reassembly` (`fuzz/corpus/<target>/`) on stable, so CI runs every
//! seed even where cargo-fuzz (nightly) does not.
//!
//! The named seeds are datagrams of the simulated suit (every type it emits,
//! split parts, faults) and the fact sheet's vectors, written by the ignored
//! test `write_seeds` (`cargo test -p ergo-mvn --test fuzz_corpus --
//! --ignored`); the files named by hash are the inputs of two-minute fuzz
//! runs kept by `cargo +nightly fuzz run <target> <new> <runs> -- -merge=1`
//! (for `mvn_reassembly`, those under 1.5 kB).

mod fuzz_checks;

use std::path::{Path, PathBuf};

fn corpus(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target)
}

fn replay(target: &str, check: fn(&[u8])) {
    let dir = corpus(target);
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus") {
        check(&std::fs::read(entry.expect("entry").path()).expect("input"));
        n += 1;
    }
    assert!(n >= 10, "{n} inputs in {}", dir.display());
}

#[test]
fn mvn_parse_corpus() {
    replay("mvn_parse", fuzz_checks::parse);
}

#[test]
fn mvn_reassembly_corpus() {
    replay("mvn_reassembly", fuzz_checks::reassembly);
}

#[test]
#[ignore = "writes the seed corpora"]
fn write_seeds() {
    use ergo_core::body::anthropometry::{Anthropometry, Sex};
    use ergo_core::time::Instant;
    use ergo_hal_sim::faults::Faults;
    use ergo_hal_sim::link::Link;
    use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};

    let a = Anthropometry::de_leva(Sex::Female, 62.0, 1.65).expect("anthropometry");
    let mut suit = Suit::new(SuitConfig {
        rate_hz: 60.0,
        characters: vec![Character {
            id: 0,
            name: "seed".into(),
            anthropometry: a,
            script: scripts::lifting(&a, 2.0),
            props: 2,
            fingers: true,
        }],
        split_items: Some(25),
        meta_every: 1,
        start_of_day_ms: 0,
    })
    .expect("suit");
    let mut link: Link = Link::new(Faults {
        truncate: 0.3,
        duplicate: 0.2,
        reorder: 0.2,
        seed: 1,
        ..Faults::default()
    });
    let mut datagrams = suit.sample(0.0).expect("sample");
    let at = Instant::from_millis(100);
    for d in suit.sample(0.1).expect("sample") {
        link.send(at, d);
    }
    link.flush();
    datagrams.extend(std::iter::from_fn(|| link.recv(at)));
    let write = |target: &str, name: String, bytes: &[u8]| {
        let dir = corpus(target);
        std::fs::create_dir_all(&dir).expect("dir");
        std::fs::write(dir.join(name), bytes).expect("write");
    };
    for (i, d) in datagrams.iter().enumerate() {
        write("mvn_parse", format!("sim-{i:02}"), d);
    }
    // Reassembly, records mode: the first sample's datagrams as records.
    let mut records = vec![0u8];
    for d in &datagrams {
        records.extend_from_slice(&(d.len() as u16).to_be_bytes());
        records.extend_from_slice(d);
    }
    write("mvn_reassembly", "records-all".into(), &records);
    for (i, chunk) in datagrams.chunks(3).enumerate() {
        let mut r = vec![2u8];
        for d in chunk {
            r.extend_from_slice(&(d.len() as u16).to_be_bytes());
            r.extend_from_slice(d);
        }
        write("mvn_reassembly", format!("records-{i:02}"), &r);
    }
    // Split-and-join mode.
    let seeds: [&[u8]; 4] = [
        &[1, 62, 20, 0, 3, 1, 2],
        &[3, 22, 5, 1, 0],
        &[5, 0, 1, 2],
        &[7, 40, 7, 9, 9, 9, 1, 4],
    ];
    for (i, seed) in seeds.iter().enumerate() {
        write("mvn_reassembly", format!("split-{i}"), seed);
    }
}
