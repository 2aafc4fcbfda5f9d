//! The bodies of ergo-fri's fuzz targets (`fuzz/fuzz_targets/fri_*.rs`),
//! shared with the stable corpus replay (`tests/fuzz_corpus.rs`). Each
//! decodes arbitrary bytes, must not panic, and checks that what decodes
//! re-encodes to a fixed point: emit(parse(emit(parse(x)))) == emit(parse(x)).

use ergo_fri::krc::{CmdRepr, MsrRepr};
use ergo_fri::{
    Action, Answer, Command, CommandMode, Config, Error, Event, Monitoring, Session, Setpoint,
    Version,
};

const VERSIONS: [Version; 3] = [Version::V1_14, Version::V2_5, Version::V2_7];

/// Sunrise monitoring decoder, every version.
pub(crate) fn monitoring(data: &[u8]) {
    for v in VERSIONS {
        if let Ok(m) = Monitoring::parse(v, data) {
            let mut once = vec![0u8; m.buffer_len(v)];
            assert_eq!(m.emit(v, &mut once), Ok(once.len()));
            let again = Monitoring::parse(v, &once).expect("re-encoding parses");
            let mut twice = vec![0u8; again.buffer_len(v)];
            assert_eq!(again.emit(v, &mut twice), Ok(twice.len()));
            assert_eq!(once, twice, "{v:?}");
        }
    }
}

/// Sunrise command decoder, every version.
pub(crate) fn command(data: &[u8]) {
    for v in VERSIONS {
        if let Ok(c) = Command::parse(v, data) {
            let mut once = vec![0u8; c.buffer_len(v)];
            assert_eq!(c.emit(v, &mut once), Ok(once.len()));
            let again = Command::parse(v, &once).expect("re-encoding parses");
            let mut twice = vec![0u8; again.buffer_len(v)];
            assert_eq!(again.emit(v, &mut twice), Ok(twice.len()));
            assert_eq!(once, twice, "{v:?}");
        }
    }
}

/// KRC measurement and command decoders.
pub(crate) fn krc(data: &[u8]) {
    if let Ok(m) = MsrRepr::parse_bytes(data) {
        let mut once = [0u8; 916];
        assert_eq!(m.emit(&mut once), Ok(916));
        let mut twice = [0u8; 916];
        MsrRepr::parse_bytes(&once)
            .expect("re-encoding parses")
            .emit(&mut twice)
            .expect("emit");
        assert_eq!(once, twice);
    }
    if let Ok(c) = CmdRepr::parse_bytes(data) {
        let mut once = [0u8; 376];
        assert_eq!(c.emit(&mut once), Ok(376));
        let mut twice = [0u8; 376];
        CmdRepr::parse_bytes(&once)
            .expect("re-encoding parses")
            .emit(&mut twice)
            .expect("emit");
        assert_eq!(once, twice);
    }
}

/// The client session on a sequence of datagrams (each prefixed by its
/// length, u16 little-endian). The k-th is answered the way `k mod 8`
/// says: low bits 0 `handle`, 1 a set-point, 2 an application hold, 3 no
/// reply; bit 2 a second reply. It must not panic, every reply must decode and stay
/// within the joint limits, a second reply to a message is refused, and a
/// reply to an earlier message after a later receive is refused too.
pub(crate) fn session(data: &[u8]) {
    let v = Version::V2_7;
    let config = Config::lbr_iiwa_14(v, CommandMode::JointPosition);
    let mut session = Session::new(config).expect("config");
    let mut out = [0u8; 1500];
    let mut rest = data;
    let setpoint = |m: &Monitoring| Setpoint {
        joint_position: m
            .ipo_joint_position()
            .unwrap_or_default()
            .map(|q| q * 3.0 + 0.5),
        ..Setpoint::default()
    };
    let mut previous = None;
    for choice in (0..64u8).map(|k| k % 8) {
        let Some((len, tail)) = rest.split_first_chunk::<2>() else {
            break;
        };
        let n = usize::from(u16::from_le_bytes(*len)).min(tail.len());
        let (datagram, tail) = tail.split_at(n);
        rest = tail;
        let outcome = if choice & 3 == 0 {
            session.handle(datagram, &mut out, &mut |m: &Monitoring| setpoint(m))
        } else {
            let Ok(Event::Due(due)) = session.receive(datagram) else {
                continue;
            };
            let (ticket, answer) = match choice & 3 {
                1 => (due.ticket, due.answer_with(setpoint)),
                2 => (due.ticket, Answer::Hold),
                _ => {
                    previous = Some(due.ticket);
                    continue;
                }
            };
            if let Some(old) = previous.replace(ticket) {
                assert_eq!(
                    session.reply(old, Answer::Hold, &mut out),
                    Err(Error::Superseded)
                );
            }
            let outcome = session.reply(ticket, answer, &mut out);
            if choice & 4 != 0 {
                let mut again = [0u8; 1500];
                assert_eq!(
                    session.reply(ticket, Answer::Hold, &mut again),
                    Err(Error::AlreadyAnswered)
                );
            }
            outcome
        };
        let Ok(o) = outcome else {
            continue;
        };
        if o.len == 0 {
            continue;
        }
        let c = Command::parse(v, &out[..o.len]).expect("reply parses");
        if let (Some(q), Action::Command { .. }) = (c.joint_position(), o.action) {
            for i in 0..7 {
                assert!(q[i] >= config.q_min[i] && q[i] <= config.q_max[i], "{q:?}");
            }
        }
    }
}
