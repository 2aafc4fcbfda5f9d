//! The master answers an SDO response its transfer does not expect with an
//! SDO abort (0x05040001, command specifier not valid) and a named fault
//! (issue 18, 13: a segmented-upload answer made the configuration end in
//! `SdoTimeout`, with no abort frame). Sans-IO: frames in, frames out.

use embedded_can::Frame;
use ergo_softhand::cia402::od;
use ergo_softhand::{CanFrame, Command, Fault, HandConfig, Master, Phase};

fn id(frame: &CanFrame) -> u16 {
    match frame.id() {
        embedded_can::Id::Standard(id) => id.as_raw(),
        embedded_can::Id::Extended(_) => u16::MAX,
    }
}

/// Boots `master` to its first SDO request and returns that request.
fn first_request(master: &mut Master, node: u16) -> CanFrame {
    let _ = master.cycle(0, Command::Open);
    let bootup = CanFrame::standard(0x700 + node, &[0]).expect("frame");
    master.on_frame(&bootup, 500);
    let frames = master.cycle(1000, Command::Open).to_vec();
    *frames
        .iter()
        .find(|f| id(f) == 0x600 + node)
        .expect("an SDO request")
}

#[test]
fn a_segmented_upload_answer_is_aborted_and_named() {
    let cfg = HandConfig::default();
    let node = u16::from(cfg.node);
    let mut master = Master::new(cfg).expect("config");
    let request = first_request(&mut master, node);
    // The first step reads the device type, 0x1000:0, expedited.
    assert_eq!(request.data()[..4], [0x40, 0x00, 0x10, 0x00]);
    // The hand answers with a segmented upload initiate of 4 bytes.
    let segmented =
        CanFrame::standard(0x580 + node, &[0x41, 0x00, 0x10, 0x00, 4, 0, 0, 0]).expect("frame");
    master.on_frame(&segmented, 1500);
    let frames = master.cycle(2000, Command::Open).to_vec();
    let abort = frames
        .iter()
        .find(|f| id(f) == 0x600 + node)
        .expect("an SDO abort");
    assert_eq!(
        abort.data(),
        [0x80, 0x00, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05]
    );
    let status = master.status();
    assert_eq!(status.phase, Phase::Stopped);
    assert_eq!(status.fault, Some(Fault::SdoUnexpected(od::DEVICE_TYPE)));
    assert_eq!(
        status.fault.map(|f| f.to_string()).as_deref(),
        Some("unexpected SDO response for 0x1000:0 (aborted with 0x05040001)")
    );
    // The abort goes out once.
    let later = master.cycle(3000, Command::Open).to_vec();
    assert!(later.iter().all(|f| id(f) != 0x600 + node));
}

#[test]
fn a_download_acknowledgement_to_a_read_is_aborted() {
    let cfg = HandConfig::default();
    let node = u16::from(cfg.node);
    let mut master = Master::new(cfg).expect("config");
    let _ = first_request(&mut master, node);
    let ack =
        CanFrame::standard(0x580 + node, &[0x60, 0x00, 0x10, 0x00, 0, 0, 0, 0]).expect("frame");
    master.on_frame(&ack, 1500);
    let frames = master.cycle(2000, Command::Open).to_vec();
    assert!(
        frames
            .iter()
            .any(|f| id(f) == 0x600 + node && f.data()[0] == 0x80)
    );
    assert_eq!(
        master.status().fault,
        Some(Fault::SdoUnexpected(od::DEVICE_TYPE))
    );
}
