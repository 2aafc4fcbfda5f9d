//! Any frame of the hand's bus decoded into its service: what a bus monitor
//! prints, and what the fuzz targets drive through every decoder.

use embedded_can::Frame;

use crate::frame::CanFrame;
use crate::wire::cob::Cob;
use crate::wire::pdo::{Feedback, Setpoint};
use crate::wire::{Error, Result, emcy, heartbeat, nmt, sdo, sync};

/// One decoded frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Message {
    /// NMT command.
    Nmt(nmt::Repr),
    /// SYNC.
    Sync(sync::Repr),
    /// Emergency of `node`.
    Emcy(u8, emcy::Repr),
    /// Heartbeat or boot-up of `node`.
    Heartbeat(u8, heartbeat::Repr),
    /// SDO request to `node`.
    SdoRequest(u8, sdo::Request),
    /// SDO response of `node`.
    SdoResponse(u8, sdo::Response),
    /// RPDO1 of `node` in the hand's mapping.
    Setpoint(u8, Setpoint),
    /// TPDO1 of `node` in the hand's mapping.
    Feedback(u8, Feedback),
    /// A frame of no service decoded here (other PDOs, TIME, LSS, extended
    /// or remote frames), kept as it was.
    Other(CanFrame),
}

impl Message {
    /// Decodes `frame` by its COB-ID.
    ///
    /// # Errors
    /// The codec's [`Error`] when the data does not fit the service.
    pub fn decode(frame: &impl Frame) -> Result<Self> {
        let raw = CanFrame::from_frame(frame);
        let cob = match raw.cob_id() {
            Some(id) if !raw.is_remote_frame() => Cob::classify(id),
            _ => return Ok(Self::Other(raw)),
        };
        let d = raw.data();
        Ok(match cob {
            Cob::Nmt => Self::Nmt(nmt::Repr::parse(d)?),
            Cob::Sync => Self::Sync(sync::Repr::parse(d)?),
            Cob::Emcy(n) => Self::Emcy(n, emcy::Repr::parse(d)?),
            Cob::Heartbeat(n) => Self::Heartbeat(n, heartbeat::Repr::parse(d)?),
            Cob::SdoRequest(n) => Self::SdoRequest(n, sdo::Request::parse(d)?),
            Cob::SdoResponse(n) => Self::SdoResponse(n, sdo::Response::parse(d)?),
            Cob::Rpdo { pdo: 1, node } => Self::Setpoint(node, Setpoint::parse(d)?),
            Cob::Tpdo { pdo: 1, node } => Self::Feedback(node, Feedback::parse(d)?),
            _ => Self::Other(raw),
        })
    }

    /// Encodes the message back into a frame.
    ///
    /// # Errors
    /// [`Error::BadNodeId`] for a node-ID outside 1..=127.
    pub fn encode(&self) -> Result<CanFrame> {
        let mut buf = [0; 8];
        let (cob, n) = match self {
            Self::Nmt(r) => (Cob::Nmt, r.emit(&mut buf)?),
            Self::Sync(r) => (Cob::Sync, r.emit(&mut buf)?),
            Self::Emcy(node, r) => (Cob::Emcy(*node), r.emit(&mut buf)?),
            Self::Heartbeat(node, r) => (Cob::Heartbeat(*node), r.emit(&mut buf)?),
            Self::SdoRequest(node, r) => (Cob::SdoRequest(*node), r.emit(&mut buf)?),
            Self::SdoResponse(node, r) => (Cob::SdoResponse(*node), r.emit(&mut buf)?),
            Self::Setpoint(node, r) => (
                Cob::Rpdo {
                    pdo: 1,
                    node: *node,
                },
                r.emit(&mut buf)?,
            ),
            Self::Feedback(node, r) => (
                Cob::Tpdo {
                    pdo: 1,
                    node: *node,
                },
                r.emit(&mut buf)?,
            ),
            Self::Other(f) => return Ok(*f),
        };
        let node = match cob {
            Cob::Emcy(n) | Cob::Heartbeat(n) | Cob::SdoRequest(n) | Cob::SdoResponse(n) => n,
            Cob::Rpdo { node, .. } | Cob::Tpdo { node, .. } => node,
            _ => 0,
        };
        cob.cob_id()
            .and_then(|id| CanFrame::standard(id, &buf[..n]))
            .ok_or(Error::BadNodeId(node))
    }
}

/// Decodes `frame`, encodes the result and decodes that again; `Ok` carries
/// the message when both decodings agree, `Err` the two when they do not
/// (a codec bug, which the fuzz targets look for). Frames that do not decode
/// give `Ok(None)`.
///
/// # Errors
/// The two disagreeing decodings.
pub fn round_trip(
    frame: &impl Frame,
) -> core::result::Result<Option<Message>, (Message, Option<Message>)> {
    let Ok(first) = Message::decode(frame) else {
        return Ok(None);
    };
    let again = first.encode().ok().and_then(|f| Message::decode(&f).ok());
    if again == Some(first) {
        Ok(Some(first))
    } else {
        Err((first, again))
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn decodes_by_cob_id() {
        let f = CanFrame::standard(0x605, &[0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0]).expect("frame");
        assert!(matches!(
            Message::decode(&f),
            Ok(Message::SdoRequest(5, sdo::Request::Upload { .. }))
        ));
        let f = CanFrame::standard(0x000, &[0x01, 0x05]).expect("frame");
        assert!(matches!(Message::decode(&f), Ok(Message::Nmt(_))));
        let f = CanFrame::standard(0x705, &[0x05, 0x00]).expect("frame");
        assert!(Message::decode(&f).is_err());
        let f = CanFrame::standard(0x285, &[1, 2, 3]).expect("frame");
        assert_eq!(Message::decode(&f), Ok(Message::Other(f)));
    }

    #[test]
    fn round_trips() {
        let f = CanFrame::standard(0x585, &[0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0]).expect("frame");
        assert!(matches!(
            round_trip(&f),
            Ok(Some(Message::SdoResponse(5, _)))
        ));
        let bad = CanFrame::standard(0x585, &[0x60]).expect("frame");
        assert_eq!(round_trip(&bad), Ok(None));
    }
}
