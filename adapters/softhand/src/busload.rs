//! Bus load of the master's cyclic traffic (fact sheet section 1.5, timing).
//!
//! A classic data frame with an 11-bit identifier and `n` data bytes is
//! `47 + 8n` bits on the wire including the 3-bit interframe space (SOF 1,
//! identifier 11, RTR 1, IDE 1, r0 1, DLC 4, data, CRC 15, CRC delimiter 1,
//! ACK 2, EOF 7, IFS 3); with a 29-bit identifier, `67 + 8n`. Bit stuffing
//! covers SOF through CRC (`34 + 8n` or `54 + 8n` bits) and in the worst case
//! inserts one bit after every four of them after the first, so
//! `⌊(34 + 8n − 1) / 4⌋` stuff bits: 111 bits nominal and 135 worst case for
//! 8 bytes, as the fact sheet states.

use crate::config::HandConfig;
use crate::wire::pdo::{Feedback, Setpoint};

/// Bits one frame takes on the wire, interframe space included.
#[must_use]
pub const fn frame_bits(data_len: u32, extended: bool, worst_case_stuffing: bool) -> u32 {
    let (fixed, stuffable) = if extended { (67, 54) } else { (47, 34) };
    let stuff = if worst_case_stuffing {
        (stuffable + 8 * data_len - 1) / 4
    } else {
        0
    };
    fixed + 8 * data_len + stuff
}

/// The load of the cyclic traffic of one hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Load {
    /// Bits per second without stuffing.
    pub nominal_bits_per_s: f64,
    /// Bits per second with worst-case stuffing.
    pub worst_bits_per_s: f64,
}

impl Load {
    /// The worst-case share of a bus of `bit_rate` bit/s.
    #[must_use]
    pub fn worst_share(&self, bit_rate: f64) -> f64 {
        self.worst_bits_per_s / bit_rate
    }

    /// The nominal share of a bus of `bit_rate` bit/s.
    #[must_use]
    pub fn nominal_share(&self, bit_rate: f64) -> f64 {
        self.nominal_bits_per_s / bit_rate
    }
}

/// The cyclic traffic of the master and one hand running with `cfg`: every
/// cycle RPDO1 (6 bytes), SYNC (0 bytes) and TPDO1 (8 bytes); the master's
/// heartbeat and the hand's (1 byte) at their periods.
#[must_use]
pub fn cyclic_load(cfg: &HandConfig) -> Load {
    let per_cycle = |worst| {
        f64::from(
            frame_bits(Setpoint::LEN as u32, false, worst)
                + frame_bits(0, false, worst)
                + frame_bits(Feedback::LEN as u32, false, worst),
        )
    };
    let heartbeats = |worst| {
        let hb = f64::from(frame_bits(1, false, worst));
        hb * 1000.0 / f64::from(cfg.master_heartbeat_ms)
            + hb * 1000.0 / f64::from(cfg.hand_heartbeat_ms)
    };
    let cycles_per_s = 1e6 / f64::from(cfg.cycle_us);
    Load {
        nominal_bits_per_s: per_cycle(false) * cycles_per_s + heartbeats(false),
        worst_bits_per_s: per_cycle(true) * cycles_per_s + heartbeats(true),
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn the_fact_sheets_figures() {
        // Section 1.5: an 8-byte standard frame is 111 bits, ≤ 135 stuffed.
        assert_eq!(frame_bits(8, false, false), 111);
        assert_eq!(frame_bits(8, false, true), 135);
        assert_eq!(frame_bits(0, false, false), 47);
        assert_eq!(frame_bits(8, true, false), 131);
        assert_eq!(frame_bits(8, true, true), 131 + 29);
    }

    #[test]
    fn one_hand_at_1_khz() {
        let load = cyclic_load(&HandConfig::default());
        // (95 + 47 + 111) bits each ms plus two 55-bit heartbeats each 10 ms.
        assert!((load.nominal_bits_per_s - 264_000.0).abs() < 1e-6);
        // (115 + 55 + 135) + 2 × 65 / 10.
        assert!((load.worst_bits_per_s - 318_000.0).abs() < 1e-6);
        assert!((load.worst_share(1e6) * 1000.0 - 318.0).abs() < 1e-6);
    }
}
