//! Panic-freedom of ergo-mvn's datagram path, proven at link time.
//!
//! The panic handler calls a function that exists nowhere, so
//! `cargo build --release` (fat LTO) links only if the optimiser removed
//! every panic from the code reachable here: `Message::parse` of any bytes
//! with every item decoded, `Message::emit` of the result, the
//! `Reassembler`, and the sans-IO `Session` (source and character filter,
//! reassembly, parsing, late-sample rules, attaching types 20 and 24) over
//! a mapping that publishes the pelvis pose, the type-20 angles and the
//! CoM. (ergo-core's body-model construction, which the real `Mapping`
//! needs, does not link panic-free yet, so `Mapping` itself is not in
//! here.) The input comes through
//! `black_box`, so nothing is known about it at compile time.

#![no_std]
#![no_main]

use core::hint::black_box;

use core::net::IpAddr;
use cortex_m as _;
use cortex_m_rt::entry;

use ergo_core::time::{Duration, Instant};
use ergo_mvn::body_mapping::BodyMapping;
use ergo_mvn::mapping::{Alignment, ComState, MapError, SegmentPoses};
use ergo_mvn::reassembly::{Outcome, Reassembler};
use ergo_mvn::segments::Segment;
use ergo_mvn::session::{Session, SessionConfig};
use ergo_mvn::{Body, CenterOfMass, Items, JointAngle, Message};
use nalgebra::{UnitQuaternion, Vector3};

/// Publishes the pelvis pose, the summed type-20 angles and the CoM.
struct Pelvis(Alignment<f32>);

impl BodyMapping<f32> for Pelvis {
    type Posture = (Vector3<f32>, UnitQuaternion<f32>);
    type JointAngles = f32;

    fn posture(&self, poses: &SegmentPoses<f32>) -> Result<Self::Posture, MapError> {
        let (p, r) = poses.get(Segment::Pelvis)?;
        Ok((self.0.point(p), self.0.rotation * r))
    }

    fn joint_angles(&self, joints: Items<'_, JointAngle>) -> Result<f32, MapError> {
        Ok(joints.map(|j| j.angles_deg[2]).sum())
    }

    fn com(&self, com: &CenterOfMass) -> ComState<f32> {
        let v = |x: [f32; 3]| self.0.vector(&Vector3::from(x));
        ComState {
            position: self.0.point(&Vector3::from(com.position)),
            velocity: com.motion.map(|m| v(m.velocity)),
            acceleration: com.motion.map(|m| v(m.acceleration)),
        }
    }
}

/// Decodes every value of a datagram into a sum.
fn decode(d: &[u8]) -> f32 {
    let Ok(m) = Message::parse(d) else {
        return 0.0;
    };
    // Emit it back (the emitters are on the checked path too).
    let mut out = [0u8; 3100];
    let emitted = m.emit(&mut out).map_or(0.0, |n| n as f32);
    emitted
        + match m.body {
            Body::PoseEuler(i) => i.map(|p| p.position_cm[0] + p.rotation_deg[2]).sum(),
            Body::PoseQuaternion(i) => i.map(|p| p.position[0] + p.orientation[3]).sum(),
            Body::PointPositions(i) => i.map(|p| p.position_cm[1]).sum(),
            Body::MetaData(meta) => meta.name().map_or(0.0, |n| n.len() as f32),
            Body::Scaling(s) => {
                s.segments().map(|x| x.origin[2]).sum::<f32>()
                    + s.points().map(|p| p.position[0]).sum::<f32>()
            }
            Body::JointAngles(i) => i.map(|j| j.angles_deg[0]).sum(),
            Body::LinearKinematics(i) => i.map(|l| l.acceleration[2]).sum(),
            Body::AngularKinematics(i) => i.map(|a| a.angular_velocity[1]).sum(),
            Body::TrackerKinematics(i) => i.map(|t| t.magnetic_field[0]).sum(),
            Body::CenterOfMass(c) => c.position[2],
            Body::TimeCode(t) => f32::from(t.millis),
            Body::Unknown(raw) => raw.len() as f32,
        }
}

#[entry]
fn main() -> ! {
    let mut input = [0u8; 3000];
    let mut joined = [0u8; 3000];
    let mut sum = 0.0f32;
    let mut reassembler = Reassembler::new(&mut joined[..]);
    let config = black_box(SessionConfig::default());
    let mut session = Session::new(config, Pelvis(black_box(Alignment::default())), [0u8; 3000]);
    let from = black_box(Some(IpAddr::from([192, 0, 2, 1])));
    loop {
        let len = black_box(input.len());
        let d = black_box(&mut input[..]).get(..len).unwrap_or(&[]);
        sum += decode(d);
        if let Ok(Outcome::Complete(whole)) = reassembler.push(d) {
            sum += decode(whole);
        }
        let now = Instant::from_micros(black_box(0));
        let _ = black_box(session.handle(d, from, now));
        if let Some(s) = session.fresh(Duration::from_millis(black_box(50)), now) {
            sum += s.posture.0.z + s.joint_angles.unwrap_or(0.0);
            sum += s.com.map_or(0.0, |c| c.position.z);
        }
        black_box(sum);
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    unsafe extern "C" {
        /// Defined nowhere: referencing it fails the link.
        fn ergo_mvn_panic_is_reachable() -> !;
    }
    // SAFETY: never executed; the build fails if this is reachable.
    unsafe { ergo_mvn_panic_is_reachable() }
}
