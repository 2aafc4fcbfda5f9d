//! Capacity: how well the worker's posture suits the task.
//!
//! | what | paper | module |
//! |---|---|---|
//! | manipulability and its velocity and force ellipsoids | peternel2021 eq. 10-12 | [`manipulability`] |
//! | the ten-muscle Hill arm and muscular manipulability | kim2021 eq. 16-18 | [`muscle`] |
//! | the workspace scan of the capacity ratio and its lookup map | kim2021 eq. 19 | [`workspace`] |
//! | arm joint fatigue and endurance time | peternel2021 eq. 7-9 | [`fatigue`] |

pub mod fatigue;
pub mod manipulability;
pub mod muscle;
pub mod workspace;
