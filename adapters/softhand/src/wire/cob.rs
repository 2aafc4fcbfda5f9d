//! COB-IDs of the CANopen predefined connection set (fact sheet section 2.1):
//! which service and which node an 11-bit identifier belongs to.

/// The NMT command COB-ID.
pub const NMT: u16 = 0x000;
/// The SYNC COB-ID.
pub const SYNC: u16 = 0x080;
/// EMCY base: EMCY of node `n` is `EMCY + n`.
pub const EMCY: u16 = 0x080;
/// TIME stamp COB-ID.
pub const TIME: u16 = 0x100;
/// TPDO1 base (device to master); TPDO`k` is `TPDO1 + 0x100 (k-1) + node`.
pub const TPDO1: u16 = 0x180;
/// RPDO1 base (master to device); RPDO`k` is `RPDO1 + 0x100 (k-1) + node`.
pub const RPDO1: u16 = 0x200;
/// SDO server-to-client base.
pub const SDO_TX: u16 = 0x580;
/// SDO client-to-server base.
pub const SDO_RX: u16 = 0x600;
/// Heartbeat / boot-up / node-guarding base.
pub const HEARTBEAT: u16 = 0x700;

/// The service an 11-bit COB-ID carries in the predefined connection set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cob {
    /// NMT command (0x000).
    Nmt,
    /// SYNC (0x080).
    Sync,
    /// TIME stamp (0x100).
    Time,
    /// Emergency of a node (0x081..=0x0FF).
    Emcy(u8),
    /// Transmit PDO `pdo` (1..=4) of a node.
    Tpdo {
        /// PDO number, 1..=4.
        pdo: u8,
        /// Producing node.
        node: u8,
    },
    /// Receive PDO `pdo` (1..=4) of a node.
    Rpdo {
        /// PDO number, 1..=4.
        pdo: u8,
        /// Consuming node.
        node: u8,
    },
    /// SDO response of a node's server (0x581..=0x5FF).
    SdoResponse(u8),
    /// SDO request to a node's server (0x601..=0x67F).
    SdoRequest(u8),
    /// Heartbeat, boot-up or node guarding of a node (0x701..=0x77F).
    Heartbeat(u8),
    /// LSS master to slave (0x7E5).
    LssRequest,
    /// LSS slave to master (0x7E4).
    LssResponse,
    /// Any other identifier (manufacturer use, or a node-ID of 0).
    Other(u16),
}

impl Cob {
    /// Classifies an 11-bit COB-ID; identifiers above 0x7FF are `Other`.
    #[must_use]
    pub fn classify(cob_id: u16) -> Self {
        let node = (cob_id & 0x7F) as u8;
        let function = cob_id & 0x780;
        match (function, node) {
            _ if cob_id > 0x7FF => Self::Other(cob_id),
            (0x000, 0) => Self::Nmt,
            (0x080, 0) => Self::Sync,
            (0x100, 0) => Self::Time,
            (_, 0) => Self::Other(cob_id),
            (0x080, n) => Self::Emcy(n),
            (0x180 | 0x280 | 0x380 | 0x480, n) => Self::Tpdo {
                pdo: ((function - 0x080) >> 8) as u8,
                node: n,
            },
            (0x200 | 0x300 | 0x400 | 0x500, n) => Self::Rpdo {
                pdo: ((function - 0x100) >> 8) as u8,
                node: n,
            },
            (0x580, n) => Self::SdoResponse(n),
            (0x600, n) => Self::SdoRequest(n),
            (0x700, n) => Self::Heartbeat(n),
            _ if cob_id == 0x7E5 => Self::LssRequest,
            _ if cob_id == 0x7E4 => Self::LssResponse,
            _ => Self::Other(cob_id),
        }
    }

    /// The COB-ID of this service; `None` for an out-of-range PDO number or
    /// node-ID.
    #[must_use]
    pub fn cob_id(self) -> Option<u16> {
        let node_id = |base: u16, n: u8| (1..=127).contains(&n).then(|| base + u16::from(n));
        let pdo_id = |base: u16, pdo: u8, n: u8| {
            (1..=4)
                .contains(&pdo)
                .then(|| node_id(base + 0x100 * u16::from(pdo - 1), n))
                .flatten()
        };
        match self {
            Self::Nmt => Some(NMT),
            Self::Sync => Some(SYNC),
            Self::Time => Some(TIME),
            Self::Emcy(n) => node_id(EMCY, n),
            Self::Tpdo { pdo, node } => pdo_id(TPDO1, pdo, node),
            Self::Rpdo { pdo, node } => pdo_id(RPDO1, pdo, node),
            Self::SdoResponse(n) => node_id(SDO_TX, n),
            Self::SdoRequest(n) => node_id(SDO_RX, n),
            Self::Heartbeat(n) => node_id(HEARTBEAT, n),
            Self::LssRequest => Some(0x7E5),
            Self::LssResponse => Some(0x7E4),
            Self::Other(id) => (id <= 0x7FF).then_some(id),
        }
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn predefined_connection_set() {
        // Fact sheet section 2.1, node 5.
        assert_eq!(Cob::classify(0x000), Cob::Nmt);
        assert_eq!(Cob::classify(0x080), Cob::Sync);
        assert_eq!(Cob::classify(0x085), Cob::Emcy(5));
        assert_eq!(Cob::classify(0x185), Cob::Tpdo { pdo: 1, node: 5 });
        assert_eq!(Cob::classify(0x485), Cob::Tpdo { pdo: 4, node: 5 });
        assert_eq!(Cob::classify(0x205), Cob::Rpdo { pdo: 1, node: 5 });
        assert_eq!(Cob::classify(0x505), Cob::Rpdo { pdo: 4, node: 5 });
        assert_eq!(Cob::classify(0x585), Cob::SdoResponse(5));
        assert_eq!(Cob::classify(0x605), Cob::SdoRequest(5));
        assert_eq!(Cob::classify(0x705), Cob::Heartbeat(5));
        assert_eq!(Cob::classify(0x7E5), Cob::LssRequest);
        assert_eq!(Cob::classify(0x7E4), Cob::LssResponse);
        assert_eq!(Cob::classify(0x180), Cob::Other(0x180));
        assert_eq!(Cob::classify(0x6E5), Cob::Other(0x6E5));
    }

    #[test]
    fn every_identifier_round_trips() {
        for id in 0..=0x7FF_u16 {
            assert_eq!(Cob::classify(id).cob_id(), Some(id), "{id:#x}");
        }
        assert_eq!(Cob::classify(0x800), Cob::Other(0x800));
        assert_eq!(Cob::Tpdo { pdo: 5, node: 1 }.cob_id(), None);
        assert_eq!(Cob::Heartbeat(128).cob_id(), None);
    }
}
