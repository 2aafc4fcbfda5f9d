//! The hand driver's settings, with their defaults and their checks.
//!
//! Defaults follow the qbrobotics firmware (fact sheet section 1.3): closure
//! 0..19000 ticks, current limit 1500 mA; the heartbeat times stand in for
//! the qb watchdog (section 2.7).

use core::fmt;

/// Settings of one hand on the bus. Every field has a documented default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HandConfig {
    /// The hand's node-ID, 1..=127. Default 5.
    pub node: u8,
    /// The node-ID the master's own heartbeat uses, 1..=127, not `node`.
    /// Default 1.
    pub master_node: u8,
    /// Full closure in ticks; the software position limit is
    /// `0..=closure_max` (0x607D). Default 19000.
    pub closure_max: i32,
    /// Current limit written to 0x6073, mA. Default 1500.
    pub current_limit_ma: u16,
    /// Contact is detected when the current reaches this, mA. Default 800.
    pub contact_current_ma: u16,
    /// A held object has slipped when the current falls below this, mA.
    /// Default 400.
    pub release_current_ma: u16,
    /// How far past the contact position the hold target squeezes, ticks;
    /// far enough that the position loop saturates at the current limit.
    /// Default 3000.
    pub squeeze_ticks: i32,
    /// Contact and slip are detected only when the current stays past its
    /// threshold for this many consecutive cycles. Default 3.
    pub debounce_cycles: u8,
    /// Speed of the closing and opening set-point ramps, ticks per second.
    /// Default 20000.
    pub ramp_ticks_per_s: i32,
    /// A position within this of the ramp's goal has reached it, ticks.
    /// Default 300.
    pub tolerance_ticks: i32,
    /// Control cycle, µs. Default 1000 (1 kHz).
    pub cycle_us: u32,
    /// Heartbeat producer time written to the hand (0x1017), ms. Default 10.
    pub hand_heartbeat_ms: u16,
    /// The hand is lost when no heartbeat came for this long, ms. Default 50.
    pub heartbeat_timeout_ms: u16,
    /// Period of the master's own heartbeat, ms. Default 10.
    pub master_heartbeat_ms: u16,
    /// The hand's consumer time for the master's heartbeat (0x1016:1), ms:
    /// when it expires the hand switches its motor off (0x6007 = 2). Default
    /// 50.
    pub hand_watchdog_ms: u16,
    /// Wait for an SDO response this long before one retry, ms. Default 50.
    pub sdo_timeout_ms: u16,
    /// Wait for the boot-up message (after each NMT reset) and for the
    /// Operational heartbeat this long, ms. Default 500.
    pub boot_timeout_ms: u16,
    /// After this many consecutive cycles without feedback the master stops
    /// the hand. Default 5.
    pub max_missed_feedback: u8,
}

impl Default for HandConfig {
    fn default() -> Self {
        Self {
            node: 5,
            master_node: 1,
            closure_max: 19000,
            current_limit_ma: 1500,
            contact_current_ma: 800,
            release_current_ma: 400,
            squeeze_ticks: 3000,
            debounce_cycles: 3,
            ramp_ticks_per_s: 20000,
            tolerance_ticks: 300,
            cycle_us: 1000,
            hand_heartbeat_ms: 10,
            heartbeat_timeout_ms: 50,
            master_heartbeat_ms: 10,
            hand_watchdog_ms: 50,
            sdo_timeout_ms: 50,
            boot_timeout_ms: 500,
            max_missed_feedback: 5,
        }
    }
}

/// A setting that is out of range, by field name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConfigError {
    /// The offending field of [`HandConfig`].
    pub field: &'static str,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "hand setting `{}` out of range", self.field)
    }
}

impl core::error::Error for ConfigError {}

impl HandConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field out of range: node-IDs outside 1..=127 or equal,
    /// a non-positive closure, current thresholds not ordered
    /// `release < contact < limit`, zero times or speeds, or a heartbeat
    /// timeout not longer than the hand's heartbeat period.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let checks: [(&'static str, bool); 14] = [
            ("node", (1..=127).contains(&self.node)),
            (
                "master_node",
                (1..=127).contains(&self.master_node) && self.master_node != self.node,
            ),
            ("closure_max", self.closure_max > 0),
            ("current_limit_ma", self.current_limit_ma > 0),
            (
                "contact_current_ma",
                self.contact_current_ma > 0 && self.contact_current_ma < self.current_limit_ma,
            ),
            (
                "release_current_ma",
                self.release_current_ma < self.contact_current_ma,
            ),
            (
                "squeeze_ticks",
                (0..=self.closure_max).contains(&self.squeeze_ticks),
            ),
            ("ramp_ticks_per_s", self.ramp_ticks_per_s > 0),
            ("debounce_cycles", self.debounce_cycles > 0),
            ("tolerance_ticks", self.tolerance_ticks > 0),
            ("cycle_us", (100..=100_000).contains(&self.cycle_us)),
            (
                "heartbeat_timeout_ms",
                self.hand_heartbeat_ms > 0 && self.heartbeat_timeout_ms > self.hand_heartbeat_ms,
            ),
            (
                "hand_watchdog_ms",
                self.master_heartbeat_ms > 0 && self.hand_watchdog_ms > self.master_heartbeat_ms,
            ),
            (
                "sdo_timeout_ms",
                self.sdo_timeout_ms > 0 && self.boot_timeout_ms > 0 && self.max_missed_feedback > 0,
            ),
        ];
        match checks.iter().find(|(_, ok)| !ok) {
            Some(&(field, _)) => Err(ConfigError { field }),
            None => Ok(()),
        }
    }

    /// How far the set-point ramp moves in one cycle, ticks (at least 1).
    #[must_use]
    pub fn ramp_step(&self) -> i32 {
        let step = i64::from(self.ramp_ticks_per_s) * i64::from(self.cycle_us) / 1_000_000;
        step.clamp(1, i64::from(self.closure_max)) as i32
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert_eq!(HandConfig::default().validate(), Ok(()));
        assert_eq!(HandConfig::default().ramp_step(), 20);
    }

    #[test]
    fn bad_fields_are_named() {
        let bad = |f: fn(&mut HandConfig)| {
            let mut c = HandConfig::default();
            f(&mut c);
            c.validate().map_err(|e| e.field)
        };
        assert_eq!(bad(|c| c.node = 0), Err("node"));
        assert_eq!(bad(|c| c.node = 128), Err("node"));
        assert_eq!(bad(|c| c.master_node = 5), Err("master_node"));
        assert_eq!(bad(|c| c.closure_max = -1), Err("closure_max"));
        assert_eq!(
            bad(|c| c.contact_current_ma = 1600),
            Err("contact_current_ma")
        );
        assert_eq!(
            bad(|c| c.release_current_ma = 900),
            Err("release_current_ma")
        );
        assert_eq!(bad(|c| c.cycle_us = 0), Err("cycle_us"));
        assert_eq!(
            bad(|c| c.heartbeat_timeout_ms = 10),
            Err("heartbeat_timeout_ms")
        );
        assert_eq!(bad(|c| c.hand_watchdog_ms = 5), Err("hand_watchdog_ms"));
        assert_eq!(bad(|c| c.sdo_timeout_ms = 0), Err("sdo_timeout_ms"));
    }
}
