//! The SDO configuration the master performs in Pre-operational (fact sheet
//! sections 2.3–2.7): check the device, set cyclic synchronous position
//! mode, the position and current limits, both heartbeats (the CANopen form
//! of the qb watchdog), and remap RPDO1 and TPDO1 with the remap procedure of
//! section 2.4.

use crate::cia402::{mode, od};
use crate::config::HandConfig;
use crate::wire::pdo::{FEEDBACK_MAPPING, Mapping, SETPOINT_MAPPING};
use crate::wire::sdo::{Object, Value};

/// Bit 31 of a PDO COB-ID: the PDO does not exist (is disabled).
const PDO_INVALID: u32 = 1 << 31;
/// Bit 30 of a TPDO COB-ID: no RTR allowed.
const PDO_NO_RTR: u32 = 1 << 30;
/// TPDO1 transmission type: on every SYNC.
const ON_EVERY_SYNC: u8 = 1;
/// RPDO1 transmission type: applied on receipt (event-driven).
const ON_RECEIPT: u8 = 255;
/// 0x6007 value: disable voltage (motor off) on a lost connection.
const ABORT_DISABLE_VOLTAGE: u16 = 2;

/// A value read during configuration that the master checks or keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Check {
    /// 0x1000 must report the CiA 402 profile.
    DeviceType,
    /// 0x6502 must include cyclic synchronous position.
    SupportsCsp,
    /// 0x6075 gives the rated current that scales 0x6073 and 0x6078.
    RatedCurrent,
}

/// One SDO transfer of the configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Read an object and check or keep its value.
    Read(Object, Check),
    /// Write an object.
    Write(Object, Value),
}

impl Step {
    /// The object the step addresses.
    #[must_use]
    pub const fn object(&self) -> Object {
        match *self {
            Self::Read(o, _) | Self::Write(o, _) => o,
        }
    }
}

/// The remap of one PDO: disable, clear, map, count, configure, enable.
fn remap(
    comm: u16,
    map: u16,
    cob_id: u32,
    kind: u8,
    entries: &[Mapping],
    k: usize,
) -> Option<Step> {
    let n = entries.len();
    let write = |index, sub, value| Some(Step::Write(Object::new(index, sub), value));
    match k {
        0 => write(comm, 1, Value::u32(cob_id | PDO_INVALID)),
        1 => write(map, 0, Value::u8(0)),
        k if k < 2 + n => write(map, (k - 1) as u8, Value::u32(entries[k - 2].to_u32())),
        k if k == 2 + n => write(map, 0, Value::u8(n as u8)),
        k if k == 3 + n => write(comm, 2, Value::u8(kind)),
        k if k == 4 + n => write(comm, 1, Value::u32(cob_id)),
        _ => None,
    }
}

/// The number of steps of the remap of a PDO with `n` entries.
const fn remap_len(n: usize) -> usize {
    5 + n
}

/// The `k`-th configuration step, or `None` after the last. `rated_ma` is
/// the rated current read at the [`Check::RatedCurrent`] step (step 2), used
/// by the steps after it.
#[must_use]
pub fn step(cfg: &HandConfig, rated_ma: u32, k: usize) -> Option<Step> {
    let node = u32::from(cfg.node);
    let fixed: [Step; 10] = [
        Step::Read(od::DEVICE_TYPE, Check::DeviceType),
        Step::Read(od::SUPPORTED_MODES, Check::SupportsCsp),
        Step::Read(od::RATED_CURRENT, Check::RatedCurrent),
        Step::Write(od::MODE, Value::u8(mode::CYCLIC_SYNC_POSITION as u8)),
        Step::Write(od::POSITION_LIMIT_MIN, Value::i32(0)),
        Step::Write(od::POSITION_LIMIT_MAX, Value::i32(cfg.closure_max)),
        Step::Write(
            od::MAX_CURRENT,
            Value::u16(permille(cfg.current_limit_ma, rated_ma)),
        ),
        Step::Write(od::HEARTBEAT_PRODUCER, Value::u16(cfg.hand_heartbeat_ms)),
        Step::Write(
            od::HEARTBEAT_CONSUMER,
            Value::u32(u32::from(cfg.master_node) << 16 | u32::from(cfg.hand_watchdog_ms)),
        ),
        Step::Write(od::ABORT_CONNECTION, Value::u16(ABORT_DISABLE_VOLTAGE)),
    ];
    let rpdo = remap_len(SETPOINT_MAPPING.len());
    if k < fixed.len() {
        Some(fixed[k])
    } else if k < fixed.len() + rpdo {
        let cob = 0x200 + node;
        remap(
            od::RPDO1_COMM,
            od::RPDO1_MAP,
            cob,
            ON_RECEIPT,
            &SETPOINT_MAPPING,
            k - fixed.len(),
        )
    } else {
        let cob = (0x180 + node) | PDO_NO_RTR;
        let k = k - fixed.len() - rpdo;
        remap(
            od::TPDO1_COMM,
            od::TPDO1_MAP,
            cob,
            ON_EVERY_SYNC,
            &FEEDBACK_MAPPING,
            k,
        )
    }
}

/// `ma` in ‰ of `rated_ma`, saturating; 0 when the rated current is 0.
#[must_use]
pub fn permille(ma: u16, rated_ma: u32) -> u16 {
    if rated_ma == 0 {
        return 0;
    }
    (u32::from(ma) * 1000 / rated_ma).min(u32::from(u16::MAX)) as u16
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn the_whole_sequence() {
        let cfg = HandConfig::default();
        let steps: heapless::Vec<Step, 32> = (0..).map_while(|k| step(&cfg, 2000, k)).collect();
        assert_eq!(steps.len(), 10 + 7 + 8);
        assert_eq!(steps[0], Step::Read(od::DEVICE_TYPE, Check::DeviceType));
        // 1500 mA of a 2000 mA rated motor: 750 ‰.
        assert_eq!(steps[6], Step::Write(od::MAX_CURRENT, Value::u16(750)));
        assert_eq!(
            steps[8],
            Step::Write(od::HEARTBEAT_CONSUMER, Value::u32(0x0001_0032))
        );
        // RPDO1 remap: disable, clear, two entries, count 2, type, enable.
        assert_eq!(
            steps[10],
            Step::Write(Object::new(0x1400, 1), Value::u32(0x8000_0205))
        );
        assert_eq!(
            steps[12],
            Step::Write(Object::new(0x1600, 1), Value::u32(0x6040_0010))
        );
        assert_eq!(steps[14], Step::Write(Object::new(0x1600, 0), Value::u8(2)));
        assert_eq!(
            steps[16],
            Step::Write(Object::new(0x1400, 1), Value::u32(0x205))
        );
        // TPDO1: no RTR, every SYNC, three entries.
        assert_eq!(
            steps[17],
            Step::Write(Object::new(0x1800, 1), Value::u32(0xC000_0185))
        );
        assert_eq!(
            steps[21],
            Step::Write(Object::new(0x1A00, 3), Value::u32(0x6078_0010))
        );
        assert_eq!(steps[23], Step::Write(Object::new(0x1800, 2), Value::u8(1)));
        assert_eq!(
            steps[24],
            Step::Write(Object::new(0x1800, 1), Value::u32(0x4000_0185))
        );
    }

    #[test]
    fn permille_saturates() {
        assert_eq!(permille(1500, 1500), 1000);
        assert_eq!(permille(1500, 0), 0);
        assert_eq!(permille(u16::MAX, 1), u16::MAX);
    }
}
