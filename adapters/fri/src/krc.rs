//! The older KRC FRI (KRC2/KRC4 with the LBR IV+, `friComm.h` era): fixed
//! little-endian C structs with 4-byte padding and IEEE-754 single floats
//! (fact sheet `fri.md` §4). A measurement datagram (`tFriMsrData`) is 916
//! bytes, a command (`tFriCmdData`) 376 bytes; both start with the 8-byte
//! header and the 132-byte KRL data block.
//!
//! [`MsrPacket`] / [`CmdPacket`] are checked zero-copy views; [`MsrRepr`] /
//! [`CmdRepr`] the plain values with `parse` / `emit` / `buffer_len`. After
//! `check_len` succeeds no accessor panics; `emit` never panics on a buffer of
//! at least `buffer_len()` bytes.

use crate::codes::enum_with_unknown;
use crate::error::{Error, Result};

/// Default UDP port of the KRC FRI (`FRI_DEFAULT_SERVER_PORT`).
pub const DEFAULT_PORT: u16 = 49938;
/// `datagramId` of a measurement packet (`FRI_DATAGRAM_ID_MSR`).
pub const MSR_ID: u16 = 0x2006;
/// `datagramId` of a command packet (`FRI_DATAGRAM_ID_CMD`).
pub const CMD_ID: u16 = 0x1005;
/// Size of `tFriMsrData`.
pub const MSR_LEN: usize = 916;
/// Size of `tFriCmdData`.
pub const CMD_LEN: usize = 376;

/// Bits of `tFriRobotCommand.cmdFlags`.
pub mod flags {
    /// `jntPos` is valid.
    pub const JNTPOS: u32 = 0x1;
    /// `addJntTrq` is valid.
    pub const JNTTRQ: u32 = 0x4;
    /// `jntStiffness` is valid.
    pub const JNTSTIFF: u32 = 0x10;
    /// `jntDamping` is valid.
    pub const JNTDAMP: u32 = 0x20;
    /// `cartPos` is valid.
    pub const CARTPOS: u32 = 0x100;
    /// `addTcpFT` is valid.
    pub const TCPFT: u32 = 0x400;
    /// `cartStiffness` is valid.
    pub const CARTSTIFF: u32 = 0x1000;
    /// `cartDamping` is valid.
    pub const CARTDAMP: u32 = 0x2000;
}

enum_with_unknown! {
    /// `tFriIntfState.state`.
    KrcState: u16 {
        /// FRI off.
        #[default]
        Off = 0,
        /// Monitor mode.
        Monitor = 1,
        /// Command mode.
        Command = 2,
    }
}

enum_with_unknown! {
    /// `tFriIntfState.quality`.
    KrcQuality: u16 {
        /// Unacceptable.
        #[default]
        Unacceptable = 0,
        /// Bad.
        Bad = 1,
        /// OK.
        Ok = 2,
        /// Perfect.
        Perfect = 3,
    }
}

enum_with_unknown! {
    /// `tFriRobotState.control`.
    KrcControl: u16 {
        /// Other.
        #[default]
        Other = 0,
        /// Joint position control.
        Position = 1,
        /// Cartesian impedance control.
        CartesianImpedance = 2,
        /// Joint impedance control.
        JointImpedance = 3,
    }
}

/// Byte offsets (all fields little-endian).
mod field {
    pub(super) const SEND_SEQ: usize = 0;
    pub(super) const REFL_SEQ: usize = 2;
    pub(super) const PACKET_SIZE: usize = 4;
    pub(super) const DATAGRAM_ID: usize = 6;
    pub(super) const KRL_REAL: usize = 8;
    pub(super) const KRL_INT: usize = 72;
    pub(super) const KRL_BOOL: usize = 136;
    // tFriIntfState
    pub(super) const TIMESTAMP: usize = 140;
    pub(super) const STATE: usize = 144;
    pub(super) const QUALITY: usize = 146;
    pub(super) const MSR_SAMPLE_TIME: usize = 148;
    pub(super) const CMD_SAMPLE_TIME: usize = 152;
    pub(super) const SAFETY_LIMITS: usize = 156;
    pub(super) const STATS: usize = 160;
    pub(super) const MISS_COUNTER: usize = 176;
    // tFriRobotState
    pub(super) const POWER: usize = 180;
    pub(super) const CONTROL: usize = 182;
    pub(super) const ERROR: usize = 184;
    pub(super) const WARNING: usize = 186;
    pub(super) const TEMPERATURE: usize = 188;
    // tFriRobotData
    pub(super) const MSR_JNT_POS: usize = 216;
    pub(super) const CMD_JNT_POS: usize = 244;
    pub(super) const CMD_JNT_POS_OFFSET: usize = 272;
    pub(super) const MSR_JNT_TRQ: usize = 300;
    pub(super) const EST_EXT_JNT_TRQ: usize = 328;
    pub(super) const GRAVITY: usize = 356;
    pub(super) const MSR_CART_POS: usize = 384;
    pub(super) const CMD_CART_POS: usize = 432;
    pub(super) const CMD_CART_POS_OFFSET: usize = 480;
    pub(super) const EST_EXT_TCP_FT: usize = 528;
    pub(super) const JACOBIAN: usize = 552;
    pub(super) const MASS_MATRIX: usize = 720;
    // tFriRobotCommand
    pub(super) const CMD_FLAGS: usize = 140;
    pub(super) const CMD_JNT_POS_OUT: usize = 144;
    pub(super) const CMD_CART_POS_OUT: usize = 172;
    pub(super) const ADD_JNT_TRQ: usize = 220;
    pub(super) const ADD_TCP_FT: usize = 248;
    pub(super) const JNT_STIFFNESS: usize = 272;
    pub(super) const JNT_DAMPING: usize = 300;
    pub(super) const CART_STIFFNESS: usize = 328;
    pub(super) const CART_DAMPING: usize = 352;
}

fn bytes<const N: usize>(b: &[u8], at: usize) -> [u8; N] {
    let mut out = [0u8; N];
    out.copy_from_slice(&b[at..at + N]);
    out
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes(bytes(b, at))
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes(b, at))
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes(bytes(b, at))
}

fn f32s<const N: usize>(b: &[u8], at: usize) -> [f32; N] {
    core::array::from_fn(|i| f32_at(b, at + 4 * i))
}

fn rows<const R: usize, const C: usize>(b: &[u8], at: usize) -> [[f32; C]; R] {
    core::array::from_fn(|r| f32s(b, at + 4 * C * r))
}

fn i32s<const N: usize>(b: &[u8], at: usize) -> [i32; N] {
    core::array::from_fn(|i| i32::from_le_bytes(bytes(b, at + 4 * i)))
}

fn put(b: &mut [u8], at: usize, v: &[u8]) {
    b[at..at + v.len()].copy_from_slice(v);
}

fn put_f32s(b: &mut [u8], at: usize, v: &[f32]) {
    for (i, x) in v.iter().enumerate() {
        put(b, at + 4 * i, &x.to_le_bytes());
    }
}

/// `tFriHeader`: the first 8 bytes of both packets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Header {
    /// `sendSeqCount`: the sender's counter (wraps after 65535).
    pub send_seq: u16,
    /// `reflSeqCount`: the counter of the last packet received.
    pub refl_seq: u16,
}

/// `tFriKrlData`: values exchanged with the KRL program (`$FRI_TO_*`,
/// `$FRI_FRM_*`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KrlData {
    /// `realData`.
    pub real: [f32; 16],
    /// `intData`.
    pub int: [i32; 16],
    /// `boolData` bits.
    pub bools: u16,
}

fn check(b: &[u8], len: usize, id: u16) -> Result<()> {
    if b.len() < len {
        return Err(Error::Truncated);
    }
    if b.len() > len {
        return Err(Error::BadLength {
            declared: len,
            available: b.len(),
        });
    }
    let found = u16_at(b, field::DATAGRAM_ID);
    if found != id {
        return Err(Error::WrongMessageId {
            expected: id.into(),
            found: found.into(),
        });
    }
    let declared = usize::from(u16_at(b, field::PACKET_SIZE));
    if declared != len {
        return Err(Error::BadLength {
            declared,
            available: len,
        });
    }
    Ok(())
}

fn header(b: &[u8]) -> Header {
    Header {
        send_seq: u16_at(b, field::SEND_SEQ),
        refl_seq: u16_at(b, field::REFL_SEQ),
    }
}

fn krl(b: &[u8]) -> KrlData {
    KrlData {
        real: f32s(b, field::KRL_REAL),
        int: i32s(b, field::KRL_INT),
        bools: u16_at(b, field::KRL_BOOL),
    }
}

fn emit_head(b: &mut [u8], h: &Header, k: &KrlData, len: usize, id: u16) {
    b[..len].fill(0);
    put(b, field::SEND_SEQ, &h.send_seq.to_le_bytes());
    put(b, field::REFL_SEQ, &h.refl_seq.to_le_bytes());
    let size = u16::try_from(len).unwrap_or(u16::MAX);
    put(b, field::PACKET_SIZE, &size.to_le_bytes());
    put(b, field::DATAGRAM_ID, &id.to_le_bytes());
    put_f32s(b, field::KRL_REAL, &k.real);
    for (i, x) in k.int.iter().enumerate() {
        put(b, field::KRL_INT + 4 * i, &x.to_le_bytes());
    }
    put(b, field::KRL_BOOL, &k.bools.to_le_bytes());
}

/// A read view of a measurement datagram (`tFriMsrData`).
#[derive(Debug, Clone, Copy)]
pub struct MsrPacket<T: AsRef<[u8]>> {
    buffer: T,
}

impl<T: AsRef<[u8]>> MsrPacket<T> {
    /// Wraps a buffer without checks.
    pub const fn new_unchecked(buffer: T) -> Self {
        Self { buffer }
    }

    /// Wraps a received datagram after [`check_len`](Self::check_len).
    pub fn new_checked(buffer: T) -> Result<Self> {
        let p = Self::new_unchecked(buffer);
        p.check_len()?;
        Ok(p)
    }

    /// Checks the length (exactly 916), `datagramId` and `packetSize`.
    pub fn check_len(&self) -> Result<()> {
        check(self.buffer.as_ref(), MSR_LEN, MSR_ID)
    }

    /// Returns the buffer.
    pub fn into_inner(self) -> T {
        self.buffer
    }

    /// `tFriHeader` counters.
    pub fn header(&self) -> Header {
        header(self.buffer.as_ref())
    }

    /// `tFriIntfState.state`.
    pub fn state(&self) -> KrcState {
        u16_at(self.buffer.as_ref(), field::STATE).into()
    }

    /// `tFriIntfState.quality`.
    pub fn quality(&self) -> KrcQuality {
        u16_at(self.buffer.as_ref(), field::QUALITY).into()
    }

    /// `msrJntPos` (rad).
    pub fn msr_jnt_pos(&self) -> [f32; 7] {
        f32s(self.buffer.as_ref(), field::MSR_JNT_POS)
    }

    /// `cmdJntPos` (rad).
    pub fn cmd_jnt_pos(&self) -> [f32; 7] {
        f32s(self.buffer.as_ref(), field::CMD_JNT_POS)
    }

    /// `cmdJntPosFriOffset` (rad).
    pub fn cmd_jnt_pos_fri_offset(&self) -> [f32; 7] {
        f32s(self.buffer.as_ref(), field::CMD_JNT_POS_OFFSET)
    }
}

/// `tFriIntfStatistics`, averaged by the controller over 100 packets.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Statistics {
    /// `answerRate`.
    pub answer_rate: f32,
    /// `latency` (s).
    pub latency: f32,
    /// `jitter` (s).
    pub jitter: f32,
    /// `missRate`.
    pub miss_rate: f32,
    /// `missCounter`.
    pub miss_counter: u32,
}

/// The values of a measurement datagram (`tFriMsrData`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MsrRepr {
    /// Header counters.
    pub header: Header,
    /// KRL data.
    pub krl: KrlData,
    /// `timestamp` (s).
    pub timestamp: f32,
    /// FRI state.
    pub state: KrcState,
    /// Connection quality.
    pub quality: KrcQuality,
    /// `desiredMsrSampleTime` (s).
    pub desired_msr_sample_time: f32,
    /// `desiredCmdSampleTime` (s).
    pub desired_cmd_sample_time: f32,
    /// `safetyLimits`.
    pub safety_limits: f32,
    /// Link statistics.
    pub stats: Statistics,
    /// `power` bits (one per drive).
    pub power: u16,
    /// Control scheme.
    pub control: KrcControl,
    /// `error` bits.
    pub error: u16,
    /// `warning` bits.
    pub warning: u16,
    /// Drive temperatures.
    pub temperature: [f32; 7],
    /// Measured joint positions (rad).
    pub msr_jnt_pos: [f32; 7],
    /// Commanded joint positions (rad).
    pub cmd_jnt_pos: [f32; 7],
    /// Offset the FRI adds to `cmd_jnt_pos` (rad).
    pub cmd_jnt_pos_fri_offset: [f32; 7],
    /// Measured joint torques (N·m).
    pub msr_jnt_trq: [f32; 7],
    /// Estimated external joint torques (N·m).
    pub est_ext_jnt_trq: [f32; 7],
    /// Gravity torques (N·m).
    pub gravity: [f32; 7],
    /// Measured Cartesian frame, 3×4 row-major.
    pub msr_cart_pos: [f32; 12],
    /// Commanded Cartesian frame, 3×4 row-major.
    pub cmd_cart_pos: [f32; 12],
    /// FRI offset of the commanded frame, 3×4 row-major.
    pub cmd_cart_pos_fri_offset: [f32; 12],
    /// Estimated external TCP wrench.
    pub est_ext_tcp_ft: [f32; 6],
    /// Jacobian, 6×7 (rows on the wire one after the other).
    pub jacobian: [[f32; 7]; 6],
    /// Mass matrix, 7×7.
    pub mass_matrix: [[f32; 7]; 7],
}

impl MsrRepr {
    /// Reads a checked packet.
    pub fn parse<T: AsRef<[u8]>>(packet: &MsrPacket<T>) -> Result<Self> {
        packet.check_len()?;
        let b = packet.buffer.as_ref();
        Ok(Self {
            header: header(b),
            krl: krl(b),
            timestamp: f32_at(b, field::TIMESTAMP),
            state: packet.state(),
            quality: packet.quality(),
            desired_msr_sample_time: f32_at(b, field::MSR_SAMPLE_TIME),
            desired_cmd_sample_time: f32_at(b, field::CMD_SAMPLE_TIME),
            safety_limits: f32_at(b, field::SAFETY_LIMITS),
            stats: Statistics {
                answer_rate: f32_at(b, field::STATS),
                latency: f32_at(b, field::STATS + 4),
                jitter: f32_at(b, field::STATS + 8),
                miss_rate: f32_at(b, field::STATS + 12),
                miss_counter: u32_at(b, field::MISS_COUNTER),
            },
            power: u16_at(b, field::POWER),
            control: u16_at(b, field::CONTROL).into(),
            error: u16_at(b, field::ERROR),
            warning: u16_at(b, field::WARNING),
            temperature: f32s(b, field::TEMPERATURE),
            msr_jnt_pos: f32s(b, field::MSR_JNT_POS),
            cmd_jnt_pos: f32s(b, field::CMD_JNT_POS),
            cmd_jnt_pos_fri_offset: f32s(b, field::CMD_JNT_POS_OFFSET),
            msr_jnt_trq: f32s(b, field::MSR_JNT_TRQ),
            est_ext_jnt_trq: f32s(b, field::EST_EXT_JNT_TRQ),
            gravity: f32s(b, field::GRAVITY),
            msr_cart_pos: f32s(b, field::MSR_CART_POS),
            cmd_cart_pos: f32s(b, field::CMD_CART_POS),
            cmd_cart_pos_fri_offset: f32s(b, field::CMD_CART_POS_OFFSET),
            est_ext_tcp_ft: f32s(b, field::EST_EXT_TCP_FT),
            jacobian: rows(b, field::JACOBIAN),
            mass_matrix: rows(b, field::MASS_MATRIX),
        })
    }

    /// Decodes a datagram.
    pub fn parse_bytes(datagram: &[u8]) -> Result<Self> {
        Self::parse(&MsrPacket::new_checked(datagram)?)
    }

    /// Always [`MSR_LEN`].
    pub const fn buffer_len(&self) -> usize {
        MSR_LEN
    }

    /// Writes the packet into `buffer[..916]`; returns 916.
    pub fn emit(&self, buffer: &mut [u8]) -> Result<usize> {
        let available = buffer.len();
        let b = buffer.get_mut(..MSR_LEN).ok_or(Error::BufferTooSmall {
            needed: MSR_LEN,
            available,
        })?;
        emit_head(b, &self.header, &self.krl, MSR_LEN, MSR_ID);
        put(b, field::TIMESTAMP, &self.timestamp.to_le_bytes());
        put(b, field::STATE, &u16::from(self.state).to_le_bytes());
        put(b, field::QUALITY, &u16::from(self.quality).to_le_bytes());
        put(
            b,
            field::MSR_SAMPLE_TIME,
            &self.desired_msr_sample_time.to_le_bytes(),
        );
        put(
            b,
            field::CMD_SAMPLE_TIME,
            &self.desired_cmd_sample_time.to_le_bytes(),
        );
        put(b, field::SAFETY_LIMITS, &self.safety_limits.to_le_bytes());
        let s = &self.stats;
        put_f32s(
            b,
            field::STATS,
            &[s.answer_rate, s.latency, s.jitter, s.miss_rate],
        );
        put(b, field::MISS_COUNTER, &s.miss_counter.to_le_bytes());
        put(b, field::POWER, &self.power.to_le_bytes());
        put(b, field::CONTROL, &u16::from(self.control).to_le_bytes());
        put(b, field::ERROR, &self.error.to_le_bytes());
        put(b, field::WARNING, &self.warning.to_le_bytes());
        put_f32s(b, field::TEMPERATURE, &self.temperature);
        put_f32s(b, field::MSR_JNT_POS, &self.msr_jnt_pos);
        put_f32s(b, field::CMD_JNT_POS, &self.cmd_jnt_pos);
        put_f32s(b, field::CMD_JNT_POS_OFFSET, &self.cmd_jnt_pos_fri_offset);
        put_f32s(b, field::MSR_JNT_TRQ, &self.msr_jnt_trq);
        put_f32s(b, field::EST_EXT_JNT_TRQ, &self.est_ext_jnt_trq);
        put_f32s(b, field::GRAVITY, &self.gravity);
        put_f32s(b, field::MSR_CART_POS, &self.msr_cart_pos);
        put_f32s(b, field::CMD_CART_POS, &self.cmd_cart_pos);
        put_f32s(b, field::CMD_CART_POS_OFFSET, &self.cmd_cart_pos_fri_offset);
        put_f32s(b, field::EST_EXT_TCP_FT, &self.est_ext_tcp_ft);
        put_f32s(b, field::JACOBIAN, self.jacobian.as_flattened());
        put_f32s(b, field::MASS_MATRIX, self.mass_matrix.as_flattened());
        Ok(MSR_LEN)
    }

    /// The joint position a client must mirror when it does not command
    /// (not in command state, or drives off): `cmdJntPos + cmdJntPosFriOffset`.
    pub fn mirror_position(&self) -> [f32; 7] {
        core::array::from_fn(|i| self.cmd_jnt_pos[i] + self.cmd_jnt_pos_fri_offset[i])
    }
}

/// A read view of a command datagram (`tFriCmdData`).
#[derive(Debug, Clone, Copy)]
pub struct CmdPacket<T: AsRef<[u8]>> {
    buffer: T,
}

impl<T: AsRef<[u8]>> CmdPacket<T> {
    /// Wraps a buffer without checks.
    pub const fn new_unchecked(buffer: T) -> Self {
        Self { buffer }
    }

    /// Wraps a received datagram after [`check_len`](Self::check_len).
    pub fn new_checked(buffer: T) -> Result<Self> {
        let p = Self::new_unchecked(buffer);
        p.check_len()?;
        Ok(p)
    }

    /// Checks the length (exactly 376), `datagramId` and `packetSize`.
    pub fn check_len(&self) -> Result<()> {
        check(self.buffer.as_ref(), CMD_LEN, CMD_ID)
    }

    /// Returns the buffer.
    pub fn into_inner(self) -> T {
        self.buffer
    }

    /// `cmdFlags`.
    pub fn cmd_flags(&self) -> u32 {
        u32_at(self.buffer.as_ref(), field::CMD_FLAGS)
    }

    /// `jntPos` (rad).
    pub fn jnt_pos(&self) -> [f32; 7] {
        f32s(self.buffer.as_ref(), field::CMD_JNT_POS_OUT)
    }
}

/// The values of a command datagram (`tFriCmdData`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CmdRepr {
    /// Header counters.
    pub header: Header,
    /// KRL data.
    pub krl: KrlData,
    /// Which of the following are valid ([`flags`]).
    pub cmd_flags: u32,
    /// Joint positions (rad).
    pub jnt_pos: [f32; 7],
    /// Cartesian frame, 3×4 row-major.
    pub cart_pos: [f32; 12],
    /// Additional joint torques (N·m).
    pub add_jnt_trq: [f32; 7],
    /// Additional TCP wrench.
    pub add_tcp_ft: [f32; 6],
    /// Joint stiffness.
    pub jnt_stiffness: [f32; 7],
    /// Joint damping.
    pub jnt_damping: [f32; 7],
    /// Cartesian stiffness.
    pub cart_stiffness: [f32; 6],
    /// Cartesian damping.
    pub cart_damping: [f32; 6],
}

impl CmdRepr {
    /// Reads a checked packet.
    pub fn parse<T: AsRef<[u8]>>(packet: &CmdPacket<T>) -> Result<Self> {
        packet.check_len()?;
        let b = packet.buffer.as_ref();
        Ok(Self {
            header: header(b),
            krl: krl(b),
            cmd_flags: packet.cmd_flags(),
            jnt_pos: packet.jnt_pos(),
            cart_pos: f32s(b, field::CMD_CART_POS_OUT),
            add_jnt_trq: f32s(b, field::ADD_JNT_TRQ),
            add_tcp_ft: f32s(b, field::ADD_TCP_FT),
            jnt_stiffness: f32s(b, field::JNT_STIFFNESS),
            jnt_damping: f32s(b, field::JNT_DAMPING),
            cart_stiffness: f32s(b, field::CART_STIFFNESS),
            cart_damping: f32s(b, field::CART_DAMPING),
        })
    }

    /// Decodes a datagram.
    pub fn parse_bytes(datagram: &[u8]) -> Result<Self> {
        Self::parse(&CmdPacket::new_checked(datagram)?)
    }

    /// Always [`CMD_LEN`].
    pub const fn buffer_len(&self) -> usize {
        CMD_LEN
    }

    /// Writes the packet into `buffer[..376]`; returns 376.
    pub fn emit(&self, buffer: &mut [u8]) -> Result<usize> {
        let available = buffer.len();
        let b = buffer.get_mut(..CMD_LEN).ok_or(Error::BufferTooSmall {
            needed: CMD_LEN,
            available,
        })?;
        emit_head(b, &self.header, &self.krl, CMD_LEN, CMD_ID);
        put(b, field::CMD_FLAGS, &self.cmd_flags.to_le_bytes());
        put_f32s(b, field::CMD_JNT_POS_OUT, &self.jnt_pos);
        put_f32s(b, field::CMD_CART_POS_OUT, &self.cart_pos);
        put_f32s(b, field::ADD_JNT_TRQ, &self.add_jnt_trq);
        put_f32s(b, field::ADD_TCP_FT, &self.add_tcp_ft);
        put_f32s(b, field::JNT_STIFFNESS, &self.jnt_stiffness);
        put_f32s(b, field::JNT_DAMPING, &self.jnt_damping);
        put_f32s(b, field::CART_STIFFNESS, &self.cart_stiffness);
        put_f32s(b, field::CART_DAMPING, &self.cart_damping);
        Ok(CMD_LEN)
    }

    /// The reply friremote.cpp's handshake gives to `msr`: next counter,
    /// `msr`'s counter reflected, and `jntPos` mirroring
    /// [`MsrRepr::mirror_position`] with [`flags::JNTPOS`] set.
    pub fn mirror(msr: &MsrRepr, send_seq: u16) -> Self {
        Self {
            header: Header {
                send_seq,
                refl_seq: msr.header.send_seq,
            },
            cmd_flags: flags::JNTPOS,
            jnt_pos: msr.mirror_position(),
            ..Self::default()
        }
    }
}
