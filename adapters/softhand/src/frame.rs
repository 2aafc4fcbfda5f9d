//! A classic CAN data or remote frame as a plain value.
//!
//! [`CanFrame`] implements [`embedded_can::Frame`], so the master's outputs go
//! to any CAN peripheral, and it is `Copy` and allocation-free, so the master
//! keeps its transmit queue in a fixed array.

use embedded_can::{Frame, Id, StandardId};

/// The largest payload of a classic CAN frame.
pub const MAX_DATA: usize = 8;

/// One classic CAN frame: identifier, length and up to eight data bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CanFrame {
    id: Id,
    remote: bool,
    len: u8,
    data: [u8; MAX_DATA],
}

impl CanFrame {
    /// A data frame on an 11-bit identifier; `None` if `cob_id > 0x7FF` or
    /// `data` is longer than eight bytes.
    #[must_use]
    pub fn standard(cob_id: u16, data: &[u8]) -> Option<Self> {
        Self::new(StandardId::new(cob_id)?, data)
    }

    /// Copies any [`embedded_can::Frame`] into a `CanFrame`.
    #[must_use]
    pub fn from_frame(frame: &impl Frame) -> Self {
        let mut data = [0; MAX_DATA];
        let payload = frame.data();
        let len = payload.len().min(MAX_DATA);
        data[..len].copy_from_slice(&payload[..len]);
        Self {
            id: frame.id(),
            remote: frame.is_remote_frame(),
            len: if frame.is_remote_frame() {
                frame.dlc().min(MAX_DATA) as u8
            } else {
                len as u8
            },
            data,
        }
    }

    /// The 11-bit identifier, or `None` for an extended (29-bit) frame.
    #[must_use]
    pub fn cob_id(&self) -> Option<u16> {
        match self.id {
            Id::Standard(id) => Some(id.as_raw()),
            Id::Extended(_) => None,
        }
    }
}

impl Frame for CanFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        if data.len() > MAX_DATA {
            return None;
        }
        let mut bytes = [0; MAX_DATA];
        bytes[..data.len()].copy_from_slice(data);
        Some(Self {
            id: id.into(),
            remote: false,
            len: data.len() as u8,
            data: bytes,
        })
    }

    fn new_remote(id: impl Into<Id>, dlc: usize) -> Option<Self> {
        if dlc > MAX_DATA {
            return None;
        }
        Some(Self {
            id: id.into(),
            remote: true,
            len: dlc as u8,
            data: [0; MAX_DATA],
        })
    }

    fn is_extended(&self) -> bool {
        matches!(self.id, Id::Extended(_))
    }

    fn is_remote_frame(&self) -> bool {
        self.remote
    }

    fn id(&self) -> Id {
        self.id
    }

    fn dlc(&self) -> usize {
        usize::from(self.len)
    }

    fn data(&self) -> &[u8] {
        if self.remote {
            &[]
        } else {
            &self.data[..usize::from(self.len)]
        }
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn standard_frames_keep_their_bytes() {
        let f = CanFrame::standard(0x605, &[0x40, 0x00, 0x10, 0x00]).expect("frame");
        assert_eq!(f.cob_id(), Some(0x605));
        assert_eq!(f.data(), &[0x40, 0x00, 0x10, 0x00]);
        assert_eq!(f.dlc(), 4);
        assert!(!f.is_extended());
    }

    #[test]
    fn impossible_frames_are_refused() {
        assert!(CanFrame::standard(0x800, &[]).is_none());
        assert!(CanFrame::standard(0x100, &[0; 9]).is_none());
        let id = StandardId::new(0x705).expect("id");
        assert!(CanFrame::new_remote(id, 9).is_none());
        let rtr = CanFrame::new_remote(id, 1).expect("rtr");
        assert!(rtr.is_remote_frame());
        assert_eq!(rtr.data(), &[] as &[u8]);
        assert_eq!(CanFrame::from_frame(&rtr), rtr);
    }
}
