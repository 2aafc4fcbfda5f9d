//! SYNC on COB-ID 0x080 (fact sheet section 2.1): no data, or one counter
//! byte (1..=240) when the producer's synchronous counter overflow is set.

use super::{Error, Result, need};

/// A SYNC frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Repr {
    /// The optional counter byte.
    pub counter: Option<u8>,
}

impl Repr {
    /// Parses the data of a SYNC frame.
    ///
    /// # Errors
    /// [`Error::BadLength`] for more than one byte.
    pub fn parse(data: &[u8]) -> Result<Self> {
        match data {
            [] => Ok(Self { counter: None }),
            &[c] => Ok(Self { counter: Some(c) }),
            _ => Err(Error::BadLength {
                service: "SYNC",
                got: data.len() as u8,
            }),
        }
    }

    /// The bytes `emit` writes: 0 or 1.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        if self.counter.is_some() { 1 } else { 0 }
    }

    /// Writes the frame data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] if `buf` is shorter than `buffer_len()`.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        need(buf, self.buffer_len())?;
        if let Some(c) = self.counter {
            buf[0] = c;
        }
        Ok(self.buffer_len())
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn with_and_without_counter() {
        assert_eq!(Repr::parse(&[]), Ok(Repr { counter: None }));
        assert_eq!(Repr::parse(&[7]), Ok(Repr { counter: Some(7) }));
        assert!(Repr::parse(&[1, 2]).is_err());
        let mut buf = [0; 1];
        assert_eq!(Repr { counter: Some(9) }.emit(&mut buf), Ok(1));
        assert_eq!(buf, [9]);
        assert_eq!(Repr { counter: None }.emit(&mut []), Ok(0));
    }
}
