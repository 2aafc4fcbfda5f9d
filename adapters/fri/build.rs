//! Generates the protobuf codec from `proto/fri.proto` (the single source of
//! truth for the Sunrise FRI schema) with protox (pure-Rust .proto compiler)
//! and micropb (fixed-capacity, allocation-free code).

use micropb_gen::{Config, Generator};

fn main() {
    println!("cargo::rerun-if-changed=proto/fri.proto");
    println!("cargo::rustc-check-cfg=cfg(fuzzing)");
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let mut compiler = protox::Compiler::new(["proto"]).expect("proto include path");
    compiler
        .open_file("fri.proto")
        .expect("proto/fri.proto parses");
    let fds = out.join("fri.fds");
    std::fs::write(&fds, compiler.encode_file_descriptor_set()).expect("write descriptor set");

    let mut generator = Generator::new();
    generator
        .use_container_heapless()
        // Names: nanopb max_size 64 counts the terminating NUL.
        .configure(".", Config::new().max_bytes(63))
        .configure(".JointValues.value", Config::new().max_len(7))
        .configure(".RobotInfo.driveState", Config::new().max_len(7))
        .configure(".CartesianVector.element", Config::new().max_len(6))
        .configure(".Transformation.element", Config::new().max_len(12))
        .configure(
            ".MessageMonitorData.readIORequest",
            Config::new().max_len(10),
        )
        .configure(
            ".MessageCommandData.writeIORequest",
            Config::new().max_len(10),
        )
        .configure(
            ".FRIMonitoringMessage.requestedTransformations",
            Config::new().max_len(5),
        )
        .configure(
            ".MessageCommandData.commandedTransformations",
            Config::new().max_len(5),
        );
    generator
        .compile_fdset_file(&fds, out.join("fri.rs"))
        .expect("micropb generates the codec");
}
