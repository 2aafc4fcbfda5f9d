//! Grasp logic: close until contact or the target closure, hold with the
//! current limit, open; and the grasp state it reports.
//!
//! The hand is position-controlled in cyclic synchronous position mode, so
//! the master ramps the target closure at `ramp_ticks_per_s`. Contact is the
//! current reaching `contact_current_ma` (the position loop pushes against
//! the object, the inner current regulator saturates at the limit, kim2019
//! "Experimental Setup"); the hold target is then the contact position plus
//! `squeeze_ticks`, so the current limit of 0x6073 sets the grip force. A
//! held object has slipped when the current falls below
//! `release_current_ma`: the fingers met no resistance any more.

use crate::config::HandConfig;

/// What the application asks of the hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// Open fully (closure 0).
    Open,
    /// Close towards this closure (ticks, clamped to `0..=closure_max`) until
    /// contact.
    Close(i32),
    /// Switch the drive off (CiA 402 Ready to switch on: no torque).
    Disable,
}

/// The grasp state the master reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GraspState {
    /// At the open position.
    Open,
    /// Moving towards the open position.
    Opening,
    /// Moving towards the target closure, no contact yet.
    Closing,
    /// In contact, holding with the current limit.
    Holding,
    /// The target closure was reached without contact.
    Closed,
    /// A held object slipped (current fell below the release threshold).
    Slipped,
    /// The master is in its safe state; see the master's fault.
    Fault,
}

/// The grasp state machine and the target it commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grasp {
    state: GraspState,
    target: i32,
    contact: i32,
    /// Consecutive cycles the current has been past the threshold that
    /// ends the present state.
    past: u8,
}

impl Grasp {
    /// A grasp at rest at `position`, reporting `Open` there.
    #[must_use]
    pub const fn at(position: i32) -> Self {
        Self {
            state: GraspState::Open,
            target: position,
            contact: 0,
            past: 0,
        }
    }

    /// The current state.
    #[must_use]
    pub const fn state(&self) -> GraspState {
        self.state
    }

    /// The target closure last computed, ticks.
    #[must_use]
    pub const fn target(&self) -> i32 {
        self.target
    }

    /// Resumes from `position` (after enabling or a fault): the target is
    /// the measured position, so enabling never moves the hand.
    pub fn resume(&mut self, position: i32, cfg: &HandConfig) {
        self.target = position.clamp(0, cfg.closure_max);
        self.state = if position <= cfg.tolerance_ticks {
            GraspState::Open
        } else {
            GraspState::Closed
        };
    }

    /// Marks the grasp as faulted; the target is left for the caller to hold.
    pub fn fault(&mut self) {
        self.state = GraspState::Fault;
    }

    /// One control cycle: the new target closure for `command`, from the
    /// measured `position` (ticks) and `current_ma`.
    pub fn update(
        &mut self,
        command: Command,
        position: i32,
        current_ma: i32,
        cfg: &HandConfig,
    ) -> i32 {
        let step = cfg.ramp_step();
        match command {
            Command::Disable => {
                self.target = position.clamp(0, cfg.closure_max);
            }
            Command::Open => {
                // A squeezing target lies beyond the fingers: open from
                // where they are.
                self.target = self.target.min(position).saturating_sub(step).max(0);
                self.state = if self.target == 0 && position <= cfg.tolerance_ticks {
                    GraspState::Open
                } else {
                    GraspState::Opening
                };
            }
            Command::Close(goal) => {
                self.close(goal.clamp(0, cfg.closure_max), position, current_ma, cfg)
            }
        }
        self.target
    }

    /// Counts the cycles `past` holds; true once they reach the debounce.
    fn debounced(&mut self, past: bool, cfg: &HandConfig) -> bool {
        self.past = if past { self.past.saturating_add(1) } else { 0 };
        self.past >= cfg.debounce_cycles
    }

    fn close(&mut self, goal: i32, position: i32, current_ma: i32, cfg: &HandConfig) {
        let past = match self.state {
            GraspState::Closing => current_ma >= i32::from(cfg.contact_current_ma),
            GraspState::Holding => current_ma < i32::from(cfg.release_current_ma),
            _ => false,
        };
        let fire = self.debounced(past, cfg);
        match self.state {
            GraspState::Open | GraspState::Opening | GraspState::Fault => {
                self.state = GraspState::Closing;
                self.past = 0;
                self.close(goal, position, current_ma, cfg);
            }
            GraspState::Closed if goal != self.target => {
                self.state = GraspState::Closing;
                self.past = 0;
                self.close(goal, position, current_ma, cfg);
            }
            GraspState::Closing if fire => {
                self.contact = position;
                self.target = position
                    .saturating_add(cfg.squeeze_ticks)
                    .clamp(0, cfg.closure_max);
                self.state = GraspState::Holding;
                self.past = 0;
            }
            GraspState::Closing => {
                let step = cfg.ramp_step();
                self.target = if self.target < goal {
                    (self.target + step).min(goal)
                } else {
                    (self.target - step).max(goal)
                };
                if self.target == goal
                    && position.abs_diff(goal) <= cfg.tolerance_ticks.unsigned_abs()
                {
                    self.state = GraspState::Closed;
                }
            }
            GraspState::Holding if fire => {
                self.state = GraspState::Slipped;
            }
            GraspState::Holding | GraspState::Closed | GraspState::Slipped => {}
        }
    }

    /// The closure at which contact was detected (meaningful in `Holding`
    /// and `Slipped`).
    #[must_use]
    pub const fn contact(&self) -> i32 {
        self.contact
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn close_contact_hold_slip_open() {
        let cfg = HandConfig::default();
        let mut g = Grasp::at(0);
        // Ramps by 20 ticks a cycle.
        assert_eq!(g.update(Command::Close(19000), 0, 50, &cfg), 20);
        assert_eq!(g.state(), GraspState::Closing);
        for _ in 0..99 {
            let _ = g.update(Command::Close(19000), 1000, 100, &cfg);
        }
        assert_eq!(g.target(), 2000);
        // A new goal from Closed closes again; see below.
        // A one-cycle current spike is not contact.
        let _ = g.update(Command::Close(19000), 2000, 900, &cfg);
        let _ = g.update(Command::Close(19000), 2000, 100, &cfg);
        assert_eq!(g.state(), GraspState::Closing);
        // Contact at 8000 ticks (three cycles past 800 mA): hold 3000 further in.
        let _ = g.update(Command::Close(19000), 7990, 850, &cfg);
        let _ = g.update(Command::Close(19000), 7995, 880, &cfg);
        assert_eq!(g.update(Command::Close(19000), 8000, 900, &cfg), 11000);
        assert_eq!(g.state(), GraspState::Holding);
        assert_eq!(g.contact(), 8000);
        assert_eq!(g.update(Command::Close(19000), 8400, 1400, &cfg), 11000);
        for _ in 0..3 {
            assert_eq!(g.state(), GraspState::Holding);
            let _ = g.update(Command::Close(19000), 11000, 200, &cfg);
        }
        assert_eq!(g.state(), GraspState::Slipped);
        assert_eq!(g.update(Command::Open, 10500, 200, &cfg), 10480);
        assert_eq!(g.state(), GraspState::Opening);
    }

    #[test]
    fn closed_without_contact_and_clamped() {
        let cfg = HandConfig::default();
        let mut g = Grasp::at(0);
        for _ in 0..2000 {
            let _ = g.update(Command::Close(25_000), 18_900, 300, &cfg);
        }
        assert_eq!(g.target(), 19000, "clamped to closure_max");
        assert_eq!(g.state(), GraspState::Closed);
        let mut g = Grasp::at(0);
        assert_eq!(g.update(Command::Close(-50), 0, 0, &cfg), 0);
        assert_eq!(g.state(), GraspState::Closed);
    }

    #[test]
    fn any_measured_position_is_safe() {
        // Found by the fuzzer: wire positions at the ends of i32 overflowed.
        let cfg = HandConfig::default();
        for p in [i32::MIN, -1, 19_001, i32::MAX] {
            let mut g = Grasp::at(0);
            for command in [Command::Close(19_000), Command::Open, Command::Disable] {
                for current in [0, 1000, i32::MAX, i32::MIN] {
                    let t = g.update(command, p, current, &cfg);
                    assert!((0..=cfg.closure_max).contains(&t), "{p} {command:?} {t}");
                }
            }
        }
    }

    #[test]
    fn open_reaches_open() {
        let cfg = HandConfig::default();
        let mut g = Grasp::at(0);
        g.resume(100, &cfg);
        assert_eq!(g.state(), GraspState::Open);
        g.resume(5000, &cfg);
        assert_eq!(g.state(), GraspState::Closed);
        for _ in 0..300 {
            let _ = g.update(Command::Open, 100, 0, &cfg);
        }
        assert_eq!(g.target(), 0);
        assert_eq!(g.state(), GraspState::Open);
        assert_eq!(g.update(Command::Disable, 4321, 0, &cfg), 4321);
    }
}
