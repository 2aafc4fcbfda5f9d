//! The receive side of the master: every frame is classified by its
//! COB-ID and handled by the phase that expects it; everything else is
//! counted.

use embedded_can::Frame;

use super::grasp::Grasp;
use super::setup::{Check, Step};
use super::{Fault, Master, Phase, bump};
use crate::cia402;
use crate::wire::cob::Cob;
use crate::wire::emcy;
use crate::wire::heartbeat::{self, State as NmtState};
use crate::wire::pdo::Feedback;
use crate::wire::sdo::{AbortCode, Request, Response};

impl Master {
    /// Takes one received frame. Frames that do not belong to this hand, or
    /// that the current phase does not expect, are counted and ignored.
    pub fn on_frame(&mut self, frame: &impl Frame, now_us: u64) {
        bump(&mut self.counters.received);
        let node = self.cfg.node;
        let cob = match frame.id() {
            embedded_can::Id::Standard(id) if !frame.is_remote_frame() => {
                Cob::classify(id.as_raw())
            }
            _ => return bump(&mut self.counters.unexpected),
        };
        let data = frame.data();
        match cob {
            Cob::Heartbeat(n) if n == node => self.on_heartbeat(data, now_us),
            Cob::Emcy(n) if n == node => self.on_emcy(data),
            Cob::SdoResponse(n) if n == node => self.on_sdo(data),
            Cob::Tpdo { pdo: 1, node: n } if n == node => self.on_feedback(data),
            _ => bump(&mut self.counters.unexpected),
        }
    }

    fn on_heartbeat(&mut self, data: &[u8], now_us: u64) {
        let Ok(hb) = heartbeat::Repr::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        match (self.phase, hb.state) {
            (Phase::Booting, NmtState::BootUp) => {
                self.step = 0;
                self.enter(Phase::Configuring, now_us);
            }
            (Phase::Starting, NmtState::Operational) => {
                self.last_heartbeat_us = now_us;
                self.grasp = Grasp::at(0);
                self.enter(Phase::Running, now_us);
            }
            (Phase::Running, NmtState::Operational) | (Phase::Stopped, _) => {
                self.last_heartbeat_us = now_us;
            }
            (Phase::Running, other) => self.stop(Fault::NodeState(other)),
            (Phase::Configuring | Phase::Starting, _) => {}
            (Phase::Booting, _) => bump(&mut self.counters.unexpected),
        }
    }

    fn on_emcy(&mut self, data: &[u8]) {
        let Ok(e) = emcy::Repr::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        bump(&mut self.counters.emcy);
        if !e.is_reset() {
            self.stop(Fault::Emcy {
                code: e.code,
                register: e.register,
            });
        }
    }

    fn on_feedback(&mut self, data: &[u8]) {
        let Ok(fb) = Feedback::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        if !matches!(self.phase, Phase::Running | Phase::Stopped) {
            return bump(&mut self.counters.unexpected);
        }
        if self.fresh {
            bump(&mut self.counters.duplicate_feedback);
        }
        self.feedback = Some(fb);
        self.fresh = true;
    }

    fn on_sdo(&mut self, data: &[u8]) {
        let Ok(resp) = Response::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        let Some(p) = self.pending.filter(|p| p.step.object() == resp.object()) else {
            return bump(&mut self.counters.unexpected);
        };
        match (p.step, resp) {
            (_, Response::Abort { object, code }) => self.stop(Fault::SdoAbort { object, code }),
            (Step::Write(..), Response::DownloadAck { .. }) => self.sdo_done(),
            (Step::Read(object, check), Response::Upload { value, .. }) => {
                let v = value.to_u32();
                let ok = match check {
                    Check::DeviceType => v & 0xFFFF == cia402::od::DEVICE_TYPE_SERVO & 0xFFFF,
                    Check::SupportsCsp => v & cia402::od::SUPPORTS_CSP != 0,
                    Check::RatedCurrent => {
                        self.rated_ma = v;
                        v > 0
                    }
                };
                if ok {
                    self.sdo_done();
                } else {
                    self.stop(Fault::WrongDevice(object));
                }
            }
            _ => {
                let object = p.step.object();
                self.abort = Some(Request::Abort {
                    object,
                    code: AbortCode::BadCommand,
                });
                self.stop(Fault::SdoUnexpected(object));
            }
        }
    }

    fn sdo_done(&mut self) {
        self.pending = None;
        self.step += 1;
    }
}
