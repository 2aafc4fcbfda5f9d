//! NMT commands on COB-ID 0x000 (fact sheet section 2.1): `[command, node]`,
//! node 0 addressing all nodes.

use super::unknown::code_enum;
use super::{Error, Result, need};

code_enum! {
    /// An NMT command specifier.
    pub enum Command: u8 {
        /// Start remote node: to Operational.
        Start = 0x01,
        /// Stop remote node: to Stopped.
        Stop = 0x02,
        /// Enter Pre-operational.
        EnterPreOperational = 0x80,
        /// Reset node (application and communication).
        ResetNode = 0x81,
        /// Reset communication.
        ResetCommunication = 0x82,
    }
}

/// An NMT command frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Repr {
    /// What the addressed nodes are told to do.
    pub command: Command,
    /// The addressed node, 0 for all nodes.
    pub node: u8,
}

impl Repr {
    /// The frame length.
    pub const LEN: usize = 2;

    /// Parses the data of an NMT frame.
    ///
    /// # Errors
    /// [`Error::BadLength`] unless the frame has two bytes;
    /// [`Error::BadNodeId`] for a node above 127.
    pub fn parse(data: &[u8]) -> Result<Self> {
        let &[command, node] = data else {
            return Err(Error::BadLength {
                service: "NMT",
                got: data.len() as u8,
            });
        };
        if node > 127 {
            return Err(Error::BadNodeId(node));
        }
        Ok(Self {
            command: command.into(),
            node,
        })
    }

    /// Whether this command addresses node `node`.
    #[must_use]
    pub fn addresses(&self, node: u8) -> bool {
        self.node == 0 || self.node == node
    }

    /// The bytes `emit` writes.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        Self::LEN
    }

    /// Writes the frame data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] if `buf` is shorter than `buffer_len()`.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        need(buf, Self::LEN)?;
        buf[0] = self.command.into();
        buf[1] = self.node;
        Ok(Self::LEN)
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn start_node_5_as_captured() {
        // Fact sheet 2.1 [run]: `000 [2] 01 05`.
        let r = Repr::parse(&[0x01, 0x05]).expect("parse");
        assert_eq!(
            r,
            Repr {
                command: Command::Start,
                node: 5
            }
        );
        let mut buf = [0; 2];
        assert_eq!(r.emit(&mut buf), Ok(2));
        assert_eq!(buf, [0x01, 0x05]);
        assert!(r.addresses(5) && !r.addresses(6));
    }

    #[test]
    fn command_codes() {
        for (raw, cmd) in [
            (0x01, Command::Start),
            (0x02, Command::Stop),
            (0x80, Command::EnterPreOperational),
            (0x81, Command::ResetNode),
            (0x82, Command::ResetCommunication),
            (0x03, Command::Unknown(0x03)),
        ] {
            assert_eq!(Command::from(raw), cmd);
            assert_eq!(u8::from(cmd), raw);
        }
    }

    #[test]
    fn impossible_frames() {
        assert!(matches!(
            Repr::parse(&[1]),
            Err(Error::BadLength { got: 1, .. })
        ));
        assert!(matches!(
            Repr::parse(&[1, 2, 3]),
            Err(Error::BadLength { .. })
        ));
        assert_eq!(Repr::parse(&[1, 128]), Err(Error::BadNodeId(128)));
        let r = Repr {
            command: Command::Stop,
            node: 0,
        };
        assert!(matches!(
            r.emit(&mut [0; 1]),
            Err(Error::BufferTooSmall { needed: 2, got: 1 })
        ));
    }
}
