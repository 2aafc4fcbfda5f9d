//! The task state machine (kim2019 Fig. 4): the whole cycle, and the
//! documented reaction to each fault.

use ergo_core::body::Side;
use ergo_core::robot::task::{
    Fault, Grip, GripState, Inputs, Motion, Phase, Poses, RobotLink, State, Step, Target, Task,
    TaskSettings,
};
use ergo_core::{Error, Input};
use nalgebra::Isometry3;

fn poses() -> Poses<f64> {
    Poses {
        home: Isometry3::translation(0.5, 0.0, 0.4),
        part: Isometry3::translation(0.4, 0.4, 0.0),
        presentation: [
            Isometry3::translation(0.6, -0.2, 0.3),
            Isometry3::translation(0.6, 0.2, 0.3),
        ],
    }
}

fn quiet(time: f64) -> Inputs<f64> {
    Inputs {
        time,
        tool: None,
        body_fresh: true,
        link: RobotLink::Commanding,
        grip: GripState::Open,
        motion_done: false,
        target: None,
        worker_moved: false,
        push: false,
    }
}

fn target(hand: Side, time: f64) -> Target<f64> {
    Target {
        pose: Isometry3::translation(0.55, 0.1, 0.2),
        hand,
        time,
    }
}

fn st(phase: Phase, step: Step) -> State {
    State { phase, step }
}

/// Drives a task through its inputs, one per 2 ms, and checks the state
/// after each one.
struct Run {
    task: Task<f64>,
    time: f64,
}

impl Run {
    fn new() -> Self {
        let mut task = Task::new(poses(), TaskSettings::default()).expect("task");
        let out = task.update(&quiet(0.0));
        assert_eq!(out.motion, Motion::MoveTo(poses().home));
        Self { task, time: 0.0 }
    }

    fn step(&mut self, f: impl FnOnce(&mut Inputs<f64>)) -> ergo_core::robot::task::Output<f64> {
        self.time += 0.002;
        let mut i = quiet(self.time);
        f(&mut i);
        self.task.update(&i)
    }

    /// To CoManipulation/Holding at the optimised target, right hand.
    fn reach_holding(&mut self) {
        self.step(|i| i.motion_done = true);
        assert_eq!(self.task.state(), st(Phase::Homing, Step::Waiting));
        let out = self.step(|i| i.tool = Some(Side::Right));
        assert_eq!(out.motion, Motion::MoveTo(poses().part));
        assert_eq!(out.grip, Grip::Open);
        let out = self.step(|i| {
            i.tool = Some(Side::Right);
            i.motion_done = true;
        });
        assert_eq!(out.grip, Grip::Close);
        assert_eq!(self.task.state(), st(Phase::PartPicking, Step::Grasping));
        let out = self.step(|i| {
            i.tool = Some(Side::Right);
            i.grip = GripState::Holding;
        });
        assert_eq!(
            out.motion,
            Motion::MoveTo(poses().presentation[Side::Right.index()])
        );
        self.step(|i| {
            i.tool = Some(Side::Right);
            i.grip = GripState::Holding;
            i.motion_done = true;
        });
        assert_eq!(self.task.state(), st(Phase::CoManipulation, Step::Waiting));
        // A target computed before the wait began is not taken.
        let old = target(Side::Right, self.time - 1.0);
        let out = self.step(|i| {
            i.tool = Some(Side::Right);
            i.grip = GripState::Holding;
            i.target = Some(old);
        });
        assert_eq!(out.motion, Motion::Continue);
        let t = target(Side::Right, self.time);
        let out = self.step(|i| {
            i.tool = Some(Side::Right);
            i.grip = GripState::Holding;
            i.target = Some(t);
        });
        assert_eq!(out.motion, Motion::MoveTo(t.pose));
        assert_eq!(
            self.task.state(),
            st(Phase::CoManipulation, Step::Approaching)
        );
        self.holding(|i| i.motion_done = true);
        assert_eq!(self.task.state(), st(Phase::CoManipulation, Step::Holding));
    }

    fn holding(&mut self, f: impl FnOnce(&mut Inputs<f64>)) -> ergo_core::robot::task::Output<f64> {
        self.step(|i| {
            i.tool = Some(Side::Right);
            i.grip = GripState::Holding;
            f(i);
        })
    }
}

#[test]
fn the_whole_cycle_of_fig_4() {
    let mut r = Run::new();
    r.reach_holding();
    // Hand change: waits for a target for the left hand computed after it.
    r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
    });
    assert_eq!(r.task.state(), st(Phase::HandChange, Step::Waiting));
    assert_eq!(r.task.hand(), Side::Left);
    let right = target(Side::Right, r.time);
    let out = r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
        i.target = Some(right);
    });
    assert_eq!(
        out.motion,
        Motion::Continue,
        "a right-hand target is not taken"
    );
    let left = target(Side::Left, r.time);
    let out = r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
        i.target = Some(left);
    });
    assert_eq!(out.motion, Motion::MoveTo(left.pose));
    r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
        i.motion_done = true;
    });
    assert_eq!(r.task.state(), st(Phase::CoManipulation, Step::Holding));
    // The worker moved.
    r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
        i.worker_moved = true;
    });
    assert_eq!(r.task.state(), st(Phase::Replanning, Step::Waiting));
    let t = target(Side::Left, r.time);
    r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
        i.target = Some(t);
    });
    assert_eq!(r.task.state(), st(Phase::Replanning, Step::Approaching));
    // A push ends the task, even while moving.
    let out = r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
        i.push = true;
    });
    assert_eq!(out.motion, Motion::MoveTo(poses().part));
    assert_eq!(r.task.state(), st(Phase::ReturningPart, Step::Moving));
    let out = r.step(|i| {
        i.tool = Some(Side::Left);
        i.grip = GripState::Holding;
        i.motion_done = true;
    });
    assert_eq!(out.grip, Grip::Open);
    let out = r.step(|i| i.tool = Some(Side::Left));
    assert_eq!(out.motion, Motion::MoveTo(poses().home));
    let trans = out.transition.expect("a transition");
    assert_eq!(trans.to, st(Phase::Homing, Step::Moving));
    r.step(|i| {
        i.tool = Some(Side::Left);
        i.motion_done = true;
    });
    // The tool of the finished task is still in the hand: no new picking.
    let out = r.step(|i| i.tool = Some(Side::Left));
    assert_eq!(out.motion, Motion::Continue);
    assert_eq!(r.task.state(), st(Phase::Homing, Step::Waiting));
    r.step(|_| {});
    let out = r.step(|i| i.tool = Some(Side::Right));
    assert_eq!(out.motion, Motion::MoveTo(poses().part));
}

#[test]
fn a_stale_suit_holds_only_the_phases_that_use_the_body() {
    let mut r = Run::new();
    let out = r.step(|i| i.body_fresh = false);
    assert_eq!(out.motion, Motion::Continue, "homing does not use the body");
    r.reach_holding();
    let out = r.holding(|i| {
        i.body_fresh = false;
        i.worker_moved = true;
        i.push = true;
    });
    assert_eq!(out.motion, Motion::Hold(Fault::StaleBody));
    assert_eq!(r.task.state(), st(Phase::CoManipulation, Step::Holding));
    let out = r.holding(|_| {});
    assert_eq!(out.motion, Motion::Continue, "resumes when fresh");
}

#[test]
fn a_degraded_link_holds_and_a_lost_link_stops_for_good() {
    let mut r = Run::new();
    r.reach_holding();
    let out = r.holding(|i| i.link = RobotLink::Degraded);
    assert_eq!(out.motion, Motion::Hold(Fault::DegradedLink));
    assert_eq!(r.holding(|_| {}).motion, Motion::Continue);
    let out = r.holding(|i| i.link = RobotLink::Lost);
    assert_eq!(out.motion, Motion::Stop);
    assert_eq!(r.task.state().phase, Phase::Stopped);
    assert_eq!(r.holding(|_| {}).motion, Motion::Stop, "stays stopped");
    r.task.reset();
    assert_eq!(r.task.state(), st(Phase::Homing, Step::Moving));
}

#[test]
fn a_hand_fault_holds_the_part_or_sends_an_empty_robot_home() {
    let mut r = Run::new();
    r.reach_holding();
    let out = r.holding(|i| i.grip = GripState::Fault);
    assert_eq!(out.motion, Motion::Hold(Fault::Hand));
    assert_eq!(r.task.state(), st(Phase::CoManipulation, Step::Holding));
    // Without a part: home.
    let mut r = Run::new();
    r.step(|i| i.motion_done = true);
    r.step(|i| i.tool = Some(Side::Right));
    let out = r.step(|i| {
        i.tool = Some(Side::Right);
        i.grip = GripState::Fault;
    });
    assert_eq!(out.motion, Motion::MoveTo(poses().home));
    assert_eq!(r.task.state(), st(Phase::Homing, Step::Moving));
    // The fault persists: the robot goes on home once, then waits there.
    let fault = |i: &mut Inputs<f64>| {
        i.tool = Some(Side::Right);
        i.grip = GripState::Fault;
    };
    assert_eq!(r.step(fault).motion, Motion::Continue);
    r.step(|i| {
        fault(i);
        i.motion_done = true;
    });
    assert_eq!(r.task.state(), st(Phase::Homing, Step::Waiting));
    for _ in 0..10 {
        assert_eq!(r.step(fault).motion, Motion::Continue);
    }
    assert_eq!(r.task.state(), st(Phase::Homing, Step::Waiting));
    // Cleared: the task picks the part again.
    let out = r.step(|i| i.tool = Some(Side::Right));
    assert_eq!(out.motion, Motion::MoveTo(poses().part));
}

#[test]
fn a_grasp_that_never_holds_times_out() {
    let mut r = Run::new();
    r.step(|i| i.motion_done = true);
    r.step(|i| i.tool = Some(Side::Right));
    r.step(|i| {
        i.tool = Some(Side::Right);
        i.motion_done = true;
    });
    assert_eq!(r.task.state(), st(Phase::PartPicking, Step::Grasping));
    for _ in 0..1499 {
        r.step(|i| i.tool = Some(Side::Right));
    }
    assert_eq!(r.task.state().phase, Phase::PartPicking);
    let mut out = r.step(|i| i.tool = Some(Side::Right));
    while out.transition.is_none() {
        out = r.step(|i| i.tool = Some(Side::Right));
    }
    assert_eq!(out.grip, Grip::Open);
    assert_eq!(r.task.state(), st(Phase::Homing, Step::Moving));
}

#[test]
fn settings_and_poses_are_validated() {
    let bad = TaskSettings {
        grasp_timeout: f64::NAN,
    };
    assert_eq!(
        Task::new(poses(), bad).err(),
        Some(Error::NotFinite(Input::Task("grasp_timeout")))
    );
    let mut p = poses();
    p.home.translation.x = f64::INFINITY;
    assert_eq!(
        Task::new(p, TaskSettings::default()).err(),
        Some(Error::NotFinite(Input::RobotPose))
    );
}
