//! The simulated hand's object dictionary: the objects of fact sheet
//! sections 2.4–2.7 that the master (and python-canopen) reads and writes,
//! with their sizes, access rights and SDO abort codes, and the PDO mapping
//! that packs them into TPDO1 and unpacks RPDO1.

use ergo_softhand::cia402::{mode, od};
use ergo_softhand::wire::pdo::Mapping;
use ergo_softhand::wire::sdo::{AbortCode, Object, Value};

/// The identity object 0x1018.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Identity {
    /// Vendor-ID (0x1018:1).
    pub vendor: u32,
    /// Product code (0x1018:2).
    pub product: u32,
    /// Revision number (0x1018:3).
    pub revision: u32,
    /// Serial number (0x1018:4).
    pub serial: u32,
}

/// A PDO's communication and mapping parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pdo {
    /// COB-ID (sub1); bit 31 set = disabled.
    pub cob_id: u32,
    /// Transmission type (sub2).
    pub kind: u8,
    /// Number of mapped objects (mapping sub0).
    pub count: u8,
    /// Mapping entries (mapping sub1..=8).
    pub entries: [u32; 8],
}

impl Pdo {
    const DISABLED: u32 = 1 << 31;

    fn new(cob_id: u32, kind: u8) -> Self {
        Self {
            cob_id: cob_id | Self::DISABLED,
            kind,
            count: 0,
            entries: [0; 8],
        }
    }

    /// Whether the PDO exists (bit 31 of the COB-ID clear).
    #[must_use]
    pub const fn enabled(&self) -> bool {
        self.cob_id & Self::DISABLED == 0
    }

    /// The mapped entries.
    pub fn mapping(&self) -> impl Iterator<Item = Mapping> + '_ {
        self.entries[..usize::from(self.count.min(8))]
            .iter()
            .map(|&e| Mapping::from_u32(e))
    }
}

/// The object dictionary.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dictionary {
    /// Identity (read-only).
    pub identity: Identity,
    /// Error register 0x1001.
    pub error_register: u8,
    /// Consumer heartbeat time 0x1016:1.
    pub consumer: u32,
    /// Producer heartbeat time 0x1017, ms.
    pub producer_ms: u16,
    /// RPDO1.
    pub rpdo: Pdo,
    /// TPDO1.
    pub tpdo: Pdo,
    /// Abort connection option 0x6007.
    pub abort_option: i16,
    /// Controlword 0x6040.
    pub controlword: u16,
    /// Statusword 0x6041 (kept by the drive).
    pub statusword: u16,
    /// Modes of operation 0x6060.
    pub mode: i8,
    /// Position actual value 0x6064.
    pub position: i32,
    /// Max current 0x6073, ‰ of the rated current.
    pub max_current: u16,
    /// Motor rated current 0x6075, mA.
    pub rated_ma: u32,
    /// Current actual value 0x6078, ‰.
    pub current: i16,
    /// Target position 0x607A.
    pub target: i32,
    /// Software position limits 0x607D:1 and :2.
    pub limits: (i32, i32),
}

/// Supported drive modes 0x6502: cyclic synchronous position only.
const SUPPORTED: u32 = od::SUPPORTS_CSP;

impl Dictionary {
    /// The power-on values for a hand with `identity` and `rated_ma`, node
    /// `node`.
    #[must_use]
    pub fn new(identity: Identity, rated_ma: u32, node: u8) -> Self {
        Self {
            identity,
            error_register: 0,
            consumer: 0,
            producer_ms: 0,
            rpdo: Pdo::new(0x200 + u32::from(node), 255),
            tpdo: Pdo::new(0x180 + u32::from(node), 1),
            abort_option: 1,
            controlword: 0,
            statusword: 0,
            mode: 0,
            position: 0,
            max_current: 1000,
            rated_ma,
            current: 0,
            target: 0,
            limits: (0, 19_000),
        }
    }

    /// The CiA 301 "reset communication": the 0x1000–0x1FFF objects to
    /// their power-on values.
    pub fn reset_communication(&mut self, node: u8) {
        let fresh = Self::new(self.identity, self.rated_ma, node);
        self.error_register = 0;
        self.consumer = fresh.consumer;
        self.producer_ms = fresh.producer_ms;
        self.rpdo = fresh.rpdo;
        self.tpdo = fresh.tpdo;
    }

    /// Reads an object as an SDO upload would.
    ///
    /// # Errors
    /// The abort code a CANopen server gives.
    pub fn read(&self, o: Object) -> Result<Value, AbortCode> {
        let (index, sub) = (o.index, o.subindex);
        let pdo_comm = |p: &Pdo, sub| match sub {
            0 => Ok(Value::u8(2)),
            1 => Ok(Value::u32(p.cob_id)),
            2 => Ok(Value::u8(p.kind)),
            _ => Err(AbortCode::NoSubindex),
        };
        let pdo_map = |p: &Pdo, sub: u8| match sub {
            0 => Ok(Value::u8(p.count)),
            1..=8 => Ok(Value::u32(p.entries[usize::from(sub - 1)])),
            _ => Err(AbortCode::NoSubindex),
        };
        let only0 = |v: Value| {
            if sub == 0 {
                Ok(v)
            } else {
                Err(AbortCode::NoSubindex)
            }
        };
        match index {
            0x1000 => only0(Value::u32(od::DEVICE_TYPE_SERVO)),
            0x1001 => only0(Value::u8(self.error_register)),
            0x1016 => match sub {
                0 => Ok(Value::u8(1)),
                1 => Ok(Value::u32(self.consumer)),
                _ => Err(AbortCode::NoSubindex),
            },
            0x1017 => only0(Value::u16(self.producer_ms)),
            0x1018 => match sub {
                0 => Ok(Value::u8(4)),
                1 => Ok(Value::u32(self.identity.vendor)),
                2 => Ok(Value::u32(self.identity.product)),
                3 => Ok(Value::u32(self.identity.revision)),
                4 => Ok(Value::u32(self.identity.serial)),
                _ => Err(AbortCode::NoSubindex),
            },
            0x1400 => pdo_comm(&self.rpdo, sub),
            0x1600 => pdo_map(&self.rpdo, sub),
            0x1800 => pdo_comm(&self.tpdo, sub),
            0x1A00 => pdo_map(&self.tpdo, sub),
            0x6007 => only0(Value::u16(self.abort_option as u16)),
            0x6040 => only0(Value::u16(self.controlword)),
            0x6041 => only0(Value::u16(self.statusword)),
            0x6060 => only0(Value::u8(self.mode as u8)),
            0x6061 => only0(Value::u8(self.mode_display() as u8)),
            0x6064 => only0(Value::i32(self.position)),
            0x6073 => only0(Value::u16(self.max_current)),
            0x6075 => only0(Value::u32(self.rated_ma)),
            0x6078 => only0(Value::u16(self.current as u16)),
            0x607A => only0(Value::i32(self.target)),
            0x607D => match sub {
                0 => Ok(Value::u8(2)),
                1 => Ok(Value::i32(self.limits.0)),
                2 => Ok(Value::i32(self.limits.1)),
                _ => Err(AbortCode::NoSubindex),
            },
            0x6502 => only0(Value::u32(SUPPORTED)),
            _ => Err(AbortCode::NoObject),
        }
    }

    /// The mode the drive runs: the requested one if supported, else 0.
    #[must_use]
    pub fn mode_display(&self) -> i8 {
        if self.mode == mode::CYCLIC_SYNC_POSITION {
            self.mode
        } else {
            0
        }
    }

    /// Writes an object as an SDO download would.
    ///
    /// # Errors
    /// The abort code a CANopen server gives.
    pub fn write(&mut self, o: Object, v: Value) -> Result<(), AbortCode> {
        let current = self.read(o)?;
        if current.len() != v.len() {
            return Err(AbortCode::LengthMismatch);
        }
        let (u, i) = (v.to_u32(), v.to_i32());
        match (o.index, o.subindex) {
            (0x1400 | 0x1800, 1) => {
                if u & (1 << 29) != 0 {
                    return Err(AbortCode::ValueInvalid);
                }
                self.pdo_mut(o.index).cob_id = u;
                Ok(())
            }
            (0x1400 | 0x1800, 2) => {
                self.pdo_mut(o.index).kind = u as u8;
                Ok(())
            }
            (0x1600 | 0x1A00, 0) => self.set_count(o.index, u as u8),
            (0x1016, 1) => {
                self.consumer = u;
                Ok(())
            }
            (0x1017, 0) => {
                self.producer_ms = u as u16;
                Ok(())
            }
            (0x1600 | 0x1A00, sub) => {
                let pdo = self.pdo_mut(o.index);
                if pdo.enabled() || pdo.count != 0 {
                    return Err(AbortCode::DeviceState);
                }
                pdo.entries[usize::from(sub - 1)] = u;
                Ok(())
            }
            (0x6007, _) => {
                if !(0..=3).contains(&i) {
                    return Err(AbortCode::ValueInvalid);
                }
                self.abort_option = i as i16;
                Ok(())
            }
            (0x6040, _) => {
                self.controlword = u as u16;
                Ok(())
            }
            (0x6060, _) => {
                self.mode = i as i8;
                Ok(())
            }
            (0x6073, _) => {
                if u > 2000 {
                    return Err(AbortCode::ValueTooHigh);
                }
                self.max_current = u as u16;
                Ok(())
            }
            (0x607A, _) => {
                self.target = i;
                Ok(())
            }
            (0x607D, 1) => {
                self.limits.0 = i;
                Ok(())
            }
            (0x607D, 2) => {
                self.limits.1 = i;
                Ok(())
            }
            _ => Err(AbortCode::ReadOnly),
        }
    }

    fn pdo_mut(&mut self, index: u16) -> &mut Pdo {
        if matches!(index, 0x1400 | 0x1600) {
            &mut self.rpdo
        } else {
            &mut self.tpdo
        }
    }

    /// Sets a mapping's count after checking its entries: mappable objects,
    /// widths equal to their sizes, 64 bits in all.
    fn set_count(&mut self, index: u16, n: u8) -> Result<(), AbortCode> {
        let receive = index == 0x1600;
        let pdo = *self.pdo_mut(index);
        if pdo.enabled() {
            return Err(AbortCode::DeviceState);
        }
        if n > 8 {
            return Err(AbortCode::ValueTooHigh);
        }
        let mut bits = 0u32;
        for e in &pdo.entries[..usize::from(n)] {
            let m = Mapping::from_u32(*e);
            let size = self
                .read(m.object)
                .map_err(|_| AbortCode::NotMappable)?
                .len();
            if !mappable(m.object, receive) || u32::from(m.bits) != 8 * u32::from(size) {
                return Err(AbortCode::NotMappable);
            }
            bits += u32::from(m.bits);
        }
        if bits > 64 {
            return Err(AbortCode::PdoLengthExceeded);
        }
        self.pdo_mut(index).count = n;
        Ok(())
    }

    /// The data of TPDO1 from its mapping; `None` if disabled.
    #[must_use]
    pub fn tpdo_data(&self) -> Option<heapless::Vec<u8, 8>> {
        if !self.tpdo.enabled() {
            return None;
        }
        let mut out = heapless::Vec::new();
        for m in self.tpdo.mapping() {
            let v = self.read(m.object).ok()?;
            out.extend_from_slice(v.bytes()).ok()?;
        }
        Some(out)
    }

    /// Applies RPDO1 `data` through its mapping; `false` (nothing applied)
    /// if disabled or the length does not match the mapping.
    pub fn apply_rpdo(&mut self, data: &[u8]) -> bool {
        if !self.rpdo.enabled() {
            return false;
        }
        let total: usize = self.rpdo.mapping().map(|m| usize::from(m.bits / 8)).sum();
        if total != data.len() || total == 0 {
            return false;
        }
        let mut at = 0;
        let rpdo = self.rpdo;
        for m in rpdo.mapping() {
            let n = usize::from(m.bits / 8);
            let mut b = [0; 4];
            b[..n].copy_from_slice(&data[at..at + n]);
            at += n;
            let applied = Value::new(b, n as u8).map(|v| self.write(m.object, v));
            if !matches!(applied, Ok(Ok(()))) {
                return false;
            }
        }
        true
    }
}

/// Which objects a PDO may carry.
fn mappable(o: Object, receive: bool) -> bool {
    if receive {
        [od::CONTROLWORD, od::TARGET_POSITION, od::MODE].contains(&o)
    } else {
        [
            od::STATUSWORD,
            od::POSITION_ACTUAL,
            od::CURRENT_ACTUAL,
            od::MODE_DISPLAY,
            od::ERROR_REGISTER,
        ]
        .contains(&o)
    }
}

#[cfg(test)]
mod test {
    use super::*;

    fn dict() -> Dictionary {
        let id = Identity {
            vendor: 1,
            product: 2,
            revision: 3,
            serial: 4,
        };
        Dictionary::new(id, 2000, 5)
    }

    #[test]
    fn aborts_like_a_canopen_server() {
        let mut d = dict();
        assert_eq!(d.read(Object::new(0x3000, 0)), Err(AbortCode::NoObject));
        assert_eq!(d.read(Object::new(0x1018, 9)), Err(AbortCode::NoSubindex));
        assert_eq!(
            d.write(od::DEVICE_TYPE, Value::u32(1)),
            Err(AbortCode::ReadOnly)
        );
        assert_eq!(
            d.write(od::MODE, Value::u16(8)),
            Err(AbortCode::LengthMismatch)
        );
        assert_eq!(
            d.write(od::MAX_CURRENT, Value::u16(5000)),
            Err(AbortCode::ValueTooHigh)
        );
        // Mapping a valid PDO is refused (remap procedure, section 2.4).
        assert_eq!(
            d.write(Object::new(0x1A00, 1), Value::u32(0x6041_0010)),
            Ok(())
        );
        d.tpdo.cob_id = 0x185;
        assert_eq!(
            d.write(Object::new(0x1A00, 1), Value::u32(0x6041_0010)),
            Err(AbortCode::DeviceState)
        );
    }

    #[test]
    fn remapped_pdos_pack_and_unpack() {
        let mut d = dict();
        let w = |d: &mut Dictionary, i, s, v| d.write(Object::new(i, s), v);
        for (s, e) in [(1, 0x6041_0010), (2, 0x6064_0020), (3, 0x6078_0010)] {
            assert_eq!(w(&mut d, 0x1A00, s, Value::u32(e)), Ok(()));
        }
        assert_eq!(w(&mut d, 0x1A00, 0, Value::u8(3)), Ok(()));
        assert_eq!(w(&mut d, 0x1800, 1, Value::u32(0x4000_0185)), Ok(()));
        d.statusword = 0x0237;
        d.position = 10_000;
        d.current = 500;
        let data = d.tpdo_data().expect("tpdo");
        assert_eq!(&data[..], &[0x37, 0x02, 0x10, 0x27, 0, 0, 0xF4, 0x01]);

        for (s, e) in [(1, 0x6040_0010), (2, 0x607A_0020)] {
            assert_eq!(w(&mut d, 0x1600, s, Value::u32(e)), Ok(()));
        }
        assert_eq!(w(&mut d, 0x1600, 0, Value::u8(2)), Ok(()));
        assert!(
            !d.apply_rpdo(&[0x0F, 0, 0x38, 0x4A, 0, 0]),
            "still disabled"
        );
        assert_eq!(w(&mut d, 0x1400, 1, Value::u32(0x205)), Ok(()));
        assert!(d.apply_rpdo(&[0x0F, 0, 0x38, 0x4A, 0, 0]));
        assert_eq!((d.controlword, d.target), (0x0F, 19_000));
        assert!(!d.apply_rpdo(&[0x0F, 0]), "length mismatch");
    }

    #[test]
    fn unmappable_and_too_long_mappings() {
        let mut d = dict();
        assert_eq!(
            d.write(Object::new(0x1600, 1), Value::u32(0x6041_0010)),
            Ok(())
        );
        assert_eq!(
            d.write(Object::new(0x1600, 0), Value::u8(1)),
            Err(AbortCode::NotMappable)
        );
        for s in 1..=3 {
            assert_eq!(
                d.write(Object::new(0x1A00, s), Value::u32(0x6064_0020)),
                Ok(())
            );
        }
        assert_eq!(
            d.write(Object::new(0x1A00, 0), Value::u8(3)),
            Err(AbortCode::PdoLengthExceeded)
        );
    }
}
