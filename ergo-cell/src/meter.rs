//! The cost of each stage, in a unit the caller chooses.

/// A counter the caller reads for the cell: CPU cycles (a Cortex-M's DWT
/// `CYCCNT`), nanoseconds of a host clock, retired instructions. The cell
/// reads it at the stage boundaries of a step and reports the differences
/// ([`Costs`](crate::Costs)); it never reads a clock itself.
///
/// `()` reads 0 (no metering); any `FnMut() -> u64` is a meter:
///
/// ```
/// use ergo_cell::Meter;
/// let mut ticks = 0u64;
/// let mut meter = || { ticks += 10; ticks };
/// assert_eq!(meter.read(), 10);
/// assert_eq!(().read(), 0);
/// ```
pub trait Meter {
    /// The counter now.
    fn read(&mut self) -> u64;
}

impl Meter for () {
    fn read(&mut self) -> u64 {
        0
    }
}

impl<F: FnMut() -> u64> Meter for F {
    fn read(&mut self) -> u64 {
        self()
    }
}
