//! Runs ergo's control cycle and kernels on a Cortex-M4F with no std and no
//! allocator, in f32.
//!
//! - The cycle: a fresh `ergo_cell::Cell<f32>`, in a `static`, steps
//!   through the input sequence recorded from the workstation's closed loop
//!   (`data/inputs.bin`, written with the host's digest `src/expected.rs`
//!   by `cargo run --release -p ergo-examples --bin firmware-inputs`):
//!   observe (ΔΓ), the posture optimisation spread over cycles until it
//!   becomes a target, the trajectories (IK) and the impedance torques. Its
//!   digest ([`cycle::Digest`]) must equal the host's bit for bit.
//! - The kernels on their own ([`kernels`]): observation, capacity and the
//!   hand-load QP.
//!
//! `cargo build --release` proves the link; `cargo run --release` runs it
//! in QEMU (mps2-an386), prints the digest and the instructions per step,
//! and exits with status 0 when the digest is the host's and the kernels'
//! results are right.

#![no_std]
#![no_main]

mod cycle;
mod expected;
mod instructions;
mod kernels;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use ergo_cell::Cell;

use crate::cycle::{Digest, Recording, Replay};
use crate::instructions::Instructions;

/// The recorded input sequence.
static RECORDING: &[u8] = include_bytes!("../data/inputs.bin");

#[entry]
fn main() -> ! {
    let kernels = kernels::run();
    let cycle = cycle_matches();
    debug::exit(if kernels && cycle {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// Replays the recording through a fresh cell, prints the digest and the
/// cost, and returns whether the digest is the host's.
fn cycle_matches() -> bool {
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        return false;
    };
    let mut meter = Instructions::start(peripherals.SYST);
    let Some(r) = replay(&mut meter) else {
        return false;
    };
    print(&r.digest());
    if meter.calibrated() {
        print_cost(&r);
    }
    let same = r.digest() == expected::DIGEST;
    hprintln!("cycle: digest equal to the host's f32 run: {}", same);
    same
}

/// The replay of [`RECORDING`] through a fresh cell in a `static`; `None`,
/// with the reason printed, if it did not run to the end.
fn replay(meter: &mut Instructions) -> Option<Replay> {
    let recording = reported("recording", Recording::parse(RECORDING))?;
    let cell = reported("cell", cycle::cell(&recording))?;
    let cell = cortex_m::singleton!(: Cell<f32> = cell)?;
    reported("replay", cycle::replay(cell, &recording, meter))
}

/// The value, or `None` with the error printed.
fn reported<T, E: core::fmt::Display>(what: &str, r: Result<T, E>) -> Option<T> {
    r.map_err(|e| hprintln!("{} failed: {}", what, e)).ok()
}

fn print(d: &Digest<'_>) {
    hprintln!(
        "cycle: {} steps of a Cell<f32> ({} bytes, in a static)",
        d.steps,
        core::mem::size_of::<Cell<f32>>()
    );
    for c in d.changes {
        hprintln!("  step {:>4}: -> {:?}/{:?}", c.step, c.to.phase, c.to.step);
    }
    for p in d.plans {
        hprintln!(
            "  step {:>4}: plan for the {:?} hand: {:?}, {} iterations in {} steps, objective {} ({:#010x}), target: {}",
            p.step,
            p.hand,
            p.status,
            p.iterations,
            p.steps,
            f32::from_bits(p.objective),
            p.objective,
            p.target
        );
    }
    hprintln!(
        "  torques in {} steps (hash {:#018x}), {} holds, ΔΓ in {} steps (hash {:#018x})",
        d.torques.count,
        d.torques.hash,
        d.holds,
        d.overloading.count,
        d.overloading.hash
    );
}

fn print_cost(r: &Replay) {
    let c = &r.cost;
    let mean = |total: u64| total / u64::from(r.digest().steps.max(1));
    hprintln!(
        "  instructions per step (QEMU -icount, ±{}): mean {} (observe {}, decide {}, act {}), worst {} at step {}",
        instructions::PER_TICK,
        mean(c.total),
        mean(c.stages.observe),
        mean(c.stages.decide),
        mean(c.stages.act),
        c.worst.1,
        c.worst.0
    );
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
