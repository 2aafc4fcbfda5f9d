//! The digest of the `f32` replay of `data/inputs.bin` on the host,
//! written by `cargo run --release -p ergo-examples --bin firmware-inputs`:
//! the board (`cargo run --release` here) and the host test
//! `tests/tests/firmware_cycle.rs` must compute exactly this.

use crate::cycle::{Change, Digest, Finished, Tally};
use ergo_core::body::Side;
use ergo_core::decide::optimal_posture::Status;
use ergo_core::robot::task::{Phase, State, Step};

/// The host's digest.
pub(crate) const DIGEST: Digest<'static> = Digest {
    steps: 1700,
    changes: &[
        Change {
            step: 226,
            to: State {
                phase: Phase::Homing,
                step: Step::Waiting,
            },
        },
        Change {
            step: 227,
            to: State {
                phase: Phase::PartPicking,
                step: Step::Moving,
            },
        },
        Change {
            step: 981,
            to: State {
                phase: Phase::PartPicking,
                step: Step::Grasping,
            },
        },
        Change {
            step: 1099,
            to: State {
                phase: Phase::CoManipulation,
                step: Step::Moving,
            },
        },
        Change {
            step: 1630,
            to: State {
                phase: Phase::CoManipulation,
                step: Step::Waiting,
            },
        },
        Change {
            step: 1655,
            to: State {
                phase: Phase::CoManipulation,
                step: Step::Approaching,
            },
        },
    ],
    plans: &[Finished {
        step: 1655,
        hand: Side::Right,
        status: Status::Converged,
        target: true,
        iterations: 49,
        steps: 25,
        objective: 0x4123c7ec,
    }],
    torques: Tally {
        count: 1675,
        hash: 0x86615021a41ded6c,
    },
    holds: 25,
    overloading: Tally {
        count: 1499,
        hash: 0x0f71006eb34e6f1e,
    },
};
