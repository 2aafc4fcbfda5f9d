//! Instructions executed, as a [`Meter`] for the cell: QEMU runs with
//! `-icount shift=0` (the runner in `.cargo/config.toml`), so each
//! instruction advances the virtual clock by exactly 1 ns, and SysTick
//! counts mps2-an386's 25 MHz core clock on it: one tick per
//! [`PER_TICK`] instructions. (On a board SysTick counts core cycles, one
//! per tick.)

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use ergo_cell::Meter;

/// Instructions per SysTick tick under `-icount shift=0`: 1 ns each, a
/// 25 MHz tick every 40 ns.
pub(crate) const PER_TICK: u64 = 40;
/// SysTick's reload: the whole 24-bit counter, so a wrap is 2²⁴ ticks.
const RELOAD: u32 = 0x00ff_ffff;

/// Instructions since [`Instructions::start`], read often enough that
/// SysTick does not wrap twice between two reads (2²⁴ ticks: 671 M
/// instructions).
#[derive(Debug)]
pub(crate) struct Instructions {
    last: u32,
    ticks: u64,
}

impl Instructions {
    /// Starts SysTick counting down from [`RELOAD`] on the core clock.
    pub(crate) fn start(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        Self {
            last: SYST::get_current(),
            ticks: 0,
        }
    }

    /// Whether the count is right: `n` turns of `cortex_m::asm::delay`'s
    /// two-instruction loop read as 2n instructions to within 1 %; false
    /// when QEMU runs without `-icount`.
    pub(crate) fn calibrated(&mut self) -> bool {
        const TURNS: u32 = 1_000_000;
        let before = self.read();
        cortex_m::asm::delay(TURNS);
        let counted = self.read().wrapping_sub(before);
        let expected = 2 * u64::from(TURNS);
        counted.abs_diff(expected) * 100 <= expected
    }
}

impl Meter for Instructions {
    fn read(&mut self) -> u64 {
        let now = SYST::get_current();
        self.ticks += u64::from(self.last.wrapping_sub(now) & RELOAD);
        self.last = now;
        self.ticks * PER_TICK
    }
}
