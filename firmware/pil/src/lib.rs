//! Processor in the loop, the part that does not depend on the board: the receive ring the
//! UART's interrupt fills, the SysTick watchdog and step meter, and the loop that hands each
//! segment to skinbot-pil's [`Station`] and writes its answer back. A board (`src/bin/`) gives
//! its UART as a [`Uart`] and its interrupt handler pushes what the UART received with
//! [`receive`].
//!
//! - Waiting for a byte, the CPU spins on the ring (RAM only: under QEMU a device register
//!   takes its I/O thread's lock), then sleeps in `wfi` until an interrupt.
//! - The watchdog: with no byte received for [`WATCHDOG_PERIODS`] SysTick periods of 0.1 s
//!   (3.3 to 3.4 s: the wait starts within a period), the image exits through semihosting, so
//!   that a host killed without warning leaves no QEMU behind. Under `-icount` virtual time runs at wall-clock speed while the CPU sleeps.
//! - The step's cost: on a board, the DWT cycle counter's cycles; under QEMU (no DWT), SysTick
//!   ticks around the controller step, converted to instructions by a calibration loop of
//!   known length (under `-icount` one instruction is a fixed time, so ticks count them).
#![no_std]

use core::arch::asm;
use core::sync::atomic::{AtomicU32, AtomicU8, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::{DWT, SYST};
use cortex_m_semihosting::{debug, hprintln};
use skinbot_pil::{Meter, Station, MAX_WIRE};

/// A board's UART, as the loop uses it.
pub trait Uart {
    /// SysTick's clock (the core clock), in Hz.
    const CORE_HZ: u32;
    /// Turns on the UART, its receive interrupt and the interrupt's line in the NVIC.
    fn start(&mut self);
    /// Sends one byte, waiting for room in the transmitter.
    fn send(&mut self, b: u8);
}

/// Bytes received and not yet taken, a ring of [`RING`] (a power of two): the interrupt
/// handler owns the head, the loop the tail. A byte that finds the ring full is dropped, as a
/// UART overrun drops it, and its segment fails its CRC.
const RING: u32 = 256;
static RX: [AtomicU8; RING as usize] = [const { AtomicU8::new(0) }; RING as usize];
static RX_HEAD: AtomicU32 = AtomicU32::new(0);
static RX_TAIL: AtomicU32 = AtomicU32::new(0);
/// SysTick periods, for the watchdog.
static PERIODS: AtomicU32 = AtomicU32::new(0);

/// SysTick periods without a byte before the watchdog ends the image (3.3 to 3.4 s).
pub const WATCHDOG_PERIODS: u32 = 34;
/// Polls of the ring before a wait sleeps: the next byte of a frame comes within them.
const SPIN: u32 = 5_000;
/// Instructions of the calibration loop (4 a pass: 2 × nop, subs, bne).
const CALIBRATION_INSNS: u32 = 40_000;

/// Puts a received byte in the ring (from the UART's interrupt handler).
pub fn receive(b: u8) {
    let head = RX_HEAD.load(Ordering::Relaxed);
    if head.wrapping_sub(RX_TAIL.load(Ordering::Acquire)) >= RING {
        return;
    }
    if let Some(slot) = RX.get((head % RING) as usize) {
        slot.store(b, Ordering::Relaxed);
    }
    RX_HEAD.store(head.wrapping_add(1), Ordering::Release);
}

/// Counts a SysTick period (from the SysTick handler).
pub fn tick() {
    PERIODS.fetch_add(1, Ordering::Relaxed);
}

/// The next byte of the ring, if any.
fn take() -> Option<u8> {
    let tail = RX_TAIL.load(Ordering::Relaxed);
    if RX_HEAD.load(Ordering::Acquire) == tail {
        return None;
    }
    let b = RX
        .get((tail % RING) as usize)
        .map_or(0, |s| s.load(Ordering::Relaxed));
    RX_TAIL.store(tail.wrapping_add(1), Ordering::Release);
    Some(b)
}

/// The next byte: spinning on the ring, then sleeping until an interrupt; `None` when the
/// watchdog expires.
fn read_byte() -> Option<u8> {
    for _ in 0..SPIN {
        if let Some(b) = take() {
            return Some(b);
        }
    }
    let start = PERIODS.load(Ordering::Relaxed);
    loop {
        // masked between the check and the sleep, so that a byte arriving in between still
        // ends the sleep (a pending interrupt wakes wfi); its handler runs on unmasking
        cortex_m::interrupt::disable();
        if RX_HEAD.load(Ordering::Acquire) == RX_TAIL.load(Ordering::Relaxed) {
            cortex_m::asm::wfi();
        }
        // SAFETY: the loop holds no critical section (nothing here relies on being masked)
        unsafe { cortex_m::interrupt::enable() };
        if let Some(b) = take() {
            return Some(b);
        }
        if PERIODS.load(Ordering::Relaxed).wrapping_sub(start) >= WATCHDOG_PERIODS {
            return None;
        }
    }
}

/// SysTick ticks elapsed between two readings of the down-counter (within one period).
fn ticks(reload: u32, f: &mut dyn FnMut()) -> u32 {
    let start = SYST::get_current();
    f();
    let now = SYST::get_current();
    // the counter runs down from `reload` to 0, then starts again at `reload`
    if now <= start {
        start - now
    } else {
        start + (reload + 1) - now
    }
}

/// [`ticks`] with interrupts masked, so that no interrupt handler's instructions count as the
/// step's (in lockstep nothing arrives during the step; a PL011 keeps what does in its FIFO).
fn masked_ticks(reload: u32, f: &mut dyn FnMut()) -> u32 {
    cortex_m::interrupt::free(|_| ticks(reload, f))
}

/// The controller step's cost, measured with interrupts masked. On a board, its cycles by the
/// DWT cycle counter; under QEMU, which has none (the counter stays at 0), its SysTick ticks
/// less an empty closure's, scaled by the calibration loop's instructions per tick:
/// instructions under `-icount`.
struct Systick {
    reload: u32,
    empty: u32,
    calib_ticks: u32,
    dwt: bool,
}

impl Meter for Systick {
    fn measure(&mut self, f: &mut dyn FnMut()) -> u32 {
        if self.dwt {
            return cortex_m::interrupt::free(|_| {
                let start = DWT::cycle_count();
                f();
                DWT::cycle_count().wrapping_sub(start)
            });
        }
        let t = masked_ticks(self.reload, f).saturating_sub(self.empty);
        let insns =
            u64::from(t) * u64::from(CALIBRATION_INSNS) / u64::from(self.calib_ticks.max(1));
        u32::try_from(insns).unwrap_or(u32::MAX)
    }
}

/// Stands for a segment longer than any frame (the station refuses it as too long).
static TOO_LONG: [u8; MAX_WIRE + 1] = [1; MAX_WIRE + 1];

/// The board's program after reset: SysTick, the UART, then the station's loop, for good.
pub fn run<U: Uart>(mut uart: U) -> ! {
    // masked until the loop's first wait, which unmasks them
    cortex_m::interrupt::disable();
    let Some(cp) = cortex_m::Peripherals::take() else {
        exit("peripherals taken twice", false)
    };
    let (mut dcb, mut dwt) = (cp.DCB, cp.DWT);
    dcb.enable_trace();
    dwt.enable_cycle_counter();
    let c0 = DWT::cycle_count();
    cortex_m::asm::delay(1000);
    let has_dwt = DWT::cycle_count() != c0;
    // a SysTick period of 0.1 s, or the 24-bit counter's longest, 2^24 ticks, for a clock over
    // 167.77 MHz (99.9 ms at 168 MHz)
    let reload = (U::CORE_HZ / 10).clamp(2, 1 << 24) - 1;
    let mut syst = cp.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(reload);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
    uart.start();

    let calib_ticks = masked_ticks(reload, &mut || unsafe {
        asm!("1:", "nop", "nop", "subs {n}, {n}, #1", "bne 1b", n = inout(reg) CALIBRATION_INSNS / 4 => _, options(nomem, nostack));
    });
    let mut meter = Systick {
        reload,
        empty: masked_ticks(reload, &mut || {}),
        calib_ticks,
        dwt: has_dwt,
    };
    let mut station = Station::new();
    let mut segment = [0u8; MAX_WIRE];
    let mut len = 0usize;
    let mut overflow = false;
    let mut out = [0u8; MAX_WIRE];
    loop {
        let Some(b) = read_byte() else {
            exit("watchdog: no byte from the host for 3.4 s", true)
        };
        if b != 0 {
            match segment.get_mut(len) {
                Some(slot) => {
                    *slot = b;
                    len += 1;
                }
                None => overflow = true,
            }
            continue;
        }
        // a segment too long for any frame is refused as a whole, as too long
        let seg: &[u8] = if overflow {
            &TOO_LONG
        } else {
            segment.get(..len).unwrap_or(&[])
        };
        let n = station.handle(seg, &mut meter, &mut out);
        for &x in out.get(..n).unwrap_or(&[]) {
            uart.send(x);
        }
        len = 0;
        overflow = false;
    }
}

/// Says why on the semihosting console and ends the program (QEMU exits).
pub fn exit(why: &str, ok: bool) -> ! {
    hprintln!("skinbot-pil: {}", why);
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// A panic (none is reachable: skinbot-core's step has no panic path) ends the program.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("skinbot-pil: panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
