//! Decisions: the optimisation problems the cell solves.
//!
//! | what | paper | module |
//! |---|---|---|
//! | the allocation-free dual active-set QP | DAQP (Arnström, Bemporad & Axehill 2022) | [`qp`] |
//! | the hand-load QP | vanderspaa2020 eq. 1, Table II | [`handload`] |
//! | ergonomic posture optimisation, SQP over the QP | kim2021 eq. 9-15, 19 | [`optimal_posture`] |
//! | the generic resumable SQP (posture, IKs) | Nocedal & Wright 2006, ch. 18 | [`sqp`] |

pub mod handload;
pub mod optimal_posture;
pub mod qp;
pub mod sqp;
