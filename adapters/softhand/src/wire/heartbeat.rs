//! Heartbeat, boot-up and node-guarding replies on COB-ID 0x700 + node (fact
//! sheet sections 2.1 and 2.2): one byte, the NMT state in bits 0–6 and the
//! node-guarding toggle in bit 7.

use super::unknown::code_enum;
use super::{Error, Result, need};

code_enum! {
    /// The NMT state a node reports.
    pub enum State: u8 {
        /// Boot-up message: the node has just left initialisation.
        BootUp = 0x00,
        /// Stopped.
        Stopped = 0x04,
        /// Operational.
        Operational = 0x05,
        /// Pre-operational.
        PreOperational = 0x7F,
    }
}

/// A heartbeat (toggle clear) or node-guarding reply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Repr {
    /// The reported NMT state.
    pub state: State,
    /// The node-guarding toggle bit (bit 7); always clear in a heartbeat.
    pub toggle: bool,
}

impl Repr {
    /// The frame length.
    pub const LEN: usize = 1;

    /// A heartbeat reporting `state`.
    #[must_use]
    pub const fn heartbeat(state: State) -> Self {
        Self {
            state,
            toggle: false,
        }
    }

    /// Parses the data of a heartbeat frame.
    ///
    /// # Errors
    /// [`Error::BadLength`] unless the frame has one byte.
    pub fn parse(data: &[u8]) -> Result<Self> {
        let &[byte] = data else {
            return Err(Error::BadLength {
                service: "heartbeat",
                got: data.len() as u8,
            });
        };
        Ok(Self {
            state: (byte & 0x7F).into(),
            toggle: byte & 0x80 != 0,
        })
    }

    /// The bytes `emit` writes.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        Self::LEN
    }

    /// Writes the frame data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] on an empty `buf`.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        need(buf, Self::LEN)?;
        buf[0] = (u8::from(self.state) & 0x7F) | if self.toggle { 0x80 } else { 0 };
        Ok(Self::LEN)
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn states_from_the_fact_sheet() {
        for (byte, state) in [
            (0x00, State::BootUp),
            (0x04, State::Stopped),
            (0x05, State::Operational),
            (0x7F, State::PreOperational),
            (0x33, State::Unknown(0x33)),
        ] {
            let r = Repr::parse(&[byte]).expect("parse");
            assert_eq!(r, Repr::heartbeat(state));
            let mut buf = [0xAA];
            assert_eq!(r.emit(&mut buf), Ok(1));
            assert_eq!(buf, [byte]);
        }
    }

    #[test]
    fn guarding_toggle_is_bit_7() {
        let r = Repr::parse(&[0x85]).expect("parse");
        assert_eq!(r.state, State::Operational);
        assert!(r.toggle);
    }

    #[test]
    fn impossible_frames() {
        assert!(matches!(
            Repr::parse(&[]),
            Err(Error::BadLength { got: 0, .. })
        ));
        assert!(matches!(
            Repr::parse(&[5, 5]),
            Err(Error::BadLength { got: 2, .. })
        ));
        assert!(Repr::heartbeat(State::BootUp).emit(&mut []).is_err());
    }
}
