//! The hand's mechanics at 1 kHz: one synergy closure `q` (ticks, 0 = open)
//! driven by an outer position loop around an inner current regulator, as
//! the SoftHand is (kim2019, "Experimental Setup"), with the current limit
//! of 0x6073, the elastic return of the fingers, and contact with an object.
//!
//! Model (torques expressed as the motor current that balances them, mA):
//! - position loop: `i_ref = k_el q + kp (q* − q) + kd (v* − v)`, with the
//!   set-point velocity `v*` from successive targets (CSP interpolation) and
//!   the elastic load fed forward; clamped to ±`i_max`;
//! - current regulator: first order, time constant `tau_i`, output clamped
//!   to ±`i_max` (the current limiter);
//! - mechanics: `m q̈ = i − k_el q − b q̇ − k_obj max(0, q − q_c)` with end
//!   stops at 0 and `q_stop`; an unpowered motor lets the fingers spring
//!   open.
//!
//! Integrated with semi-implicit Euler in 100 µs sub-steps.

/// Parameters of the mechanics; defaults give a hand that closes fully in
/// about a second behind the master's ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mechanics {
    /// Inertia, mA·s²/tick.
    pub m: f64,
    /// Elastic return of the fingers, mA/tick.
    pub k_el: f64,
    /// Viscous friction, mA·s/tick.
    pub b: f64,
    /// Position gain, mA/tick.
    pub kp: f64,
    /// Velocity gain, mA·s/tick.
    pub kd: f64,
    /// Current regulator time constant, s.
    pub tau_i: f64,
    /// Mechanical end stop of the closure, ticks.
    pub q_stop: f64,
}

impl Default for Mechanics {
    fn default() -> Self {
        Self {
            m: 6.25e-4,
            k_el: 0.015,
            b: 1e-3,
            kp: 1.0,
            kd: 0.035,
            tau_i: 5e-4,
            q_stop: 19_500.0,
        }
    }
}

/// An object between the fingers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Object {
    /// The closure at which the fingers touch it, ticks.
    pub contact: f64,
    /// Its stiffness, mA/tick.
    pub stiffness: f64,
}

/// The state of the mechanics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hand {
    /// Closure, ticks.
    pub q: f64,
    /// Closure velocity, ticks/s.
    pub v: f64,
    /// Motor current, mA.
    pub i: f64,
    /// Whether the current is at the limit.
    pub limited: bool,
    last_target: Option<f64>,
    v_ref: f64,
}

/// The sub-step of the integration, s.
const SUB_STEP: f64 = 1e-4;
/// Time constant of the set-point velocity filter, s.
const V_REF_TAU: f64 = 5e-3;

impl Hand {
    /// Advances by `dt` seconds (split into sub-steps). `target` is the
    /// position set-point, or `None` for an unpowered motor; `i_max` the
    /// current limit, mA.
    pub fn step(
        &mut self,
        p: &Mechanics,
        object: Option<Object>,
        target: Option<f64>,
        i_max: f64,
        dt: f64,
    ) {
        let v_step = match (target, self.last_target) {
            (Some(t), Some(last)) if dt > 0.0 => (t - last) / dt,
            _ => 0.0,
        };
        // The set-point velocity, low-passed (as a CSP drive interpolates):
        // a late set-point must not kick the velocity loop.
        let blend = 1.0 - (-dt / V_REF_TAU).exp();
        self.v_ref += blend * (v_step - self.v_ref);
        let v_ref = self.v_ref;
        self.last_target = target;
        let n = (dt / SUB_STEP).ceil().clamp(1.0, 1000.0) as usize;
        let h = dt / n as f64;
        let alpha = 1.0 - (-h / p.tau_i).exp();
        for _ in 0..n {
            let i_ref = target.map_or(0.0, |t| {
                p.k_el * self.q + p.kp * (t - self.q) + p.kd * (v_ref - self.v)
            });
            let raw = self.i + alpha * (i_ref.clamp(-i_max, i_max) - self.i);
            self.limited = target.is_some() && i_ref.abs() >= i_max;
            self.i = if target.is_some() {
                raw.clamp(-i_max, i_max)
            } else {
                0.0
            };
            let contact = object.map_or(0.0, |o| o.stiffness * (self.q - o.contact).max(0.0));
            let a = (self.i - p.k_el * self.q - p.b * self.v - contact) / p.m;
            self.v += a * h;
            self.q += self.v * h;
            if self.q <= 0.0 || self.q >= p.q_stop {
                self.q = self.q.clamp(0.0, p.q_stop);
                self.v = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod test {
    use super::*;

    fn settle(h: &mut Hand, object: Option<Object>, target: f64, i_max: f64, ms: usize) {
        let p = Mechanics::default();
        for _ in 0..ms {
            h.step(&p, object, Some(target), i_max, 1e-3);
        }
    }

    #[test]
    fn follows_a_target_in_free_space() {
        let mut h = Hand::default();
        settle(&mut h, None, 10_000.0, 1500.0, 1000);
        assert!((h.q - 10_000.0).abs() < 20.0, "q = {}", h.q);
        // Holding against the elastic return costs k_el q.
        assert!((h.i - 150.0).abs() < 5.0, "i = {}", h.i);
        assert!(!h.limited);
    }

    #[test]
    fn contact_raises_the_current_to_the_limit() {
        let mut h = Hand::default();
        let o = Object {
            contact: 8000.0,
            stiffness: 0.5,
        };
        settle(&mut h, Some(o), 15_000.0, 1500.0, 1000);
        assert!(h.q > 8000.0 && h.q < 12_000.0, "q = {}", h.q);
        assert!((h.i - 1500.0).abs() < 1e-6, "i = {}", h.i);
        assert!(h.limited);
    }

    #[test]
    fn an_unpowered_hand_springs_open() {
        let mut h = Hand::default();
        settle(&mut h, None, 10_000.0, 1500.0, 500);
        let p = Mechanics::default();
        for _ in 0..3000 {
            h.step(&p, None, None, 1500.0, 1e-3);
        }
        assert!(h.q < 10_000.0 * 0.5, "q = {}", h.q);
        assert_eq!(h.i.to_bits(), 0.0_f64.to_bits());
    }
}
