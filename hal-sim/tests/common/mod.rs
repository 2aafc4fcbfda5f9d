//! What the FRI tests share: the client application (a joint-space sine
//! overlay) and a check of the session's state sequence.

use ergo_fri::{Monitoring, SessionState, Setpoint};

/// Amplitude (rad) and frequency (Hz) of the overlay on joint 4.
pub(crate) const AMPLITUDE: f64 = 0.1;
pub(crate) const FREQUENCY: f64 = 0.5;

/// The application for a send period of `period_s`: the interpolator
/// position plus a sine on joint 4 over the set-points asked so far, a
/// torque of 0.5 N·m on every joint and a 1 N force along x.
pub(crate) fn sine(period_s: f64) -> impl FnMut(&Monitoring) -> Setpoint {
    let mut asked = 0u64;
    move |m| {
        let mut q = m.ipo_joint_position().unwrap_or_default();
        asked += 1;
        q[3] +=
            AMPLITUDE * (2.0 * std::f64::consts::PI * FREQUENCY * asked as f64 * period_s).sin();
        Setpoint {
            joint_position: q,
            torque: [0.5; 7],
            wrench: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        }
    }
}

/// Whether `sub` occurs in `seq` in order (not necessarily adjacent).
pub(crate) fn in_order(seq: &[SessionState], sub: &[SessionState]) -> bool {
    let mut it = seq.iter();
    sub.iter().all(|s| it.any(|x| x == s))
}
