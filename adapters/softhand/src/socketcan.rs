//! SocketCAN transport (Linux, feature `socketcan`): opens a raw CAN socket
//! for [`crate::Driver`] and tells a machine without kernel CAN (fact sheet
//! section 4: `EAFNOSUPPORT`, errno 97, or a missing interface, `ENODEV`,
//! errno 19) from other failures.

use std::io;

use socketcan::{CanSocket, Socket};

/// Why a CAN socket could not be opened.
#[derive(Debug)]
pub enum OpenError {
    /// The kernel has no CAN support (errno 97, address family not
    /// supported).
    NoKernelCan(io::Error),
    /// No such interface (errno 19).
    NoInterface(io::Error),
    /// Any other failure.
    Other(io::Error),
}

impl core::fmt::Display for OpenError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NoKernelCan(e) => write!(f, "this kernel has no CAN support: {e}"),
            Self::NoInterface(e) => write!(f, "no such CAN interface: {e}"),
            Self::Other(e) => write!(f, "cannot open the CAN socket: {e}"),
        }
    }
}

impl std::error::Error for OpenError {}

/// errno EAFNOSUPPORT on Linux.
const EAFNOSUPPORT: i32 = 97;
/// errno ENODEV on Linux.
const ENODEV: i32 = 19;

/// Opens interface `iface` (e.g. `"can0"`) as a non-blocking raw CAN socket,
/// ready for [`crate::Driver`].
///
/// # Errors
/// [`OpenError`], classified by errno.
pub fn open(iface: &str) -> Result<CanSocket, OpenError> {
    let classify = |e: io::Error| match e.raw_os_error() {
        Some(EAFNOSUPPORT) => OpenError::NoKernelCan(e),
        Some(ENODEV) => OpenError::NoInterface(e),
        _ => OpenError::Other(e),
    };
    let socket = CanSocket::open(iface).map_err(classify)?;
    socket.set_nonblocking(true).map_err(classify)?;
    Ok(socket)
}
