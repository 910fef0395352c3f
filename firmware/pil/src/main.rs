//! Processor in the loop on QEMU's netduinoplus2 (an STM32F405, Cortex-M4F at 168 MHz): the
//! controller on the MCU, the plant on the host, one frame pair per control period over
//! USART1 (QEMU's first `-serial`). The protocol and the fault contract are skinbot-pil's
//! [`Station`]; this file is the USART, the SysTick meter and the watchdog.
//!
//! - Waiting for a byte, the CPU polls the USART, then sleeps in `wfi` with interrupts masked
//!   (a pending USART1 or SysTick interrupt still ends the sleep; no handler runs).
//! - The watchdog: with no byte received for [`WATCHDOG_WRAPS`] SysTick periods (about 3.4 s
//!   of virtual time, which runs at wall-clock speed while the CPU sleeps), the image exits
//!   through semihosting, so that a host killed without warning leaves no QEMU behind.
//! - The step's cost: on a board, the DWT cycle counter's cycles; under QEMU (no DWT),
//!   SysTick ticks (at the 168 MHz core clock) around the controller step, converted to
//!   instructions by a calibration loop of known length (`-icount shift=0`: one instruction
//!   is 1 ns).
#![no_std]
#![no_main]

use core::arch::asm;
use core::ptr::{read_volatile, write_volatile};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::{DWT, SYST};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use skinbot_pil::{Meter, Station, MAX_WIRE};

/// USART1 of the STM32F405.
const USART1: usize = 0x4001_1000;
const SR: usize = USART1;
const DR: usize = USART1 + 0x04;
const BRR: usize = USART1 + 0x08;
const CR1: usize = USART1 + 0x0C;
/// SR bits.
const RXNE: u32 = 1 << 5;
const TXE: u32 = 1 << 7;
/// CR1: USART enable, RXNE interrupt enable, transmitter and receiver enable.
const CR1_ON: u32 = (1 << 13) | (1 << 5) | (1 << 3) | (1 << 2);
/// BRR for 2 Mbaud from the 84 MHz APB2 clock (16× oversampling: 84e6 / 2e6 = 42.0).
const BRR_2M: u32 = 42 << 4;
/// RCC APB2ENR, bit 4: USART1's clock.
const RCC_APB2ENR: usize = 0x4002_3844;
/// NVIC: interrupt set-enable (USART1 is IRQ 37) and clear-pending registers.
const NVIC_ISER1: usize = 0xE000_E104;
const NVIC_ICPR1: usize = 0xE000_E284;
const NVIC_ISPR1: usize = 0xE000_E204;
const USART1_IRQ_BIT: u32 = 1 << (37 - 32);
/// SCB ICSR: PENDSTCLR clears a pending SysTick.
const SCB_ICSR: usize = 0xE000_ED04;
const PENDSTCLR: u32 = 1 << 25;

/// SysTick reload: 2^24 ticks of the 168 MHz core clock, 0.1 s.
const RELOAD: u32 = 0x00FF_FFFF;
/// SysTick periods without a byte before the watchdog ends the image (≈ 3.4 s).
const WATCHDOG_WRAPS: u32 = 34;
/// Polls of the USART before a wait sleeps (about 0.5 ms of virtual time): the next byte of
/// a frame, or the next frame of a running host, comes within them.
const SPIN: u32 = 5_000;
/// Instructions of the calibration loop (4 a pass: 2 × nop, subs, bne).
const CALIBRATION_INSNS: u32 = 40_000;

fn reg(addr: usize) -> u32 {
    // SAFETY: a device register of the STM32F405's memory map.
    unsafe { read_volatile(addr as *const u32) }
}

fn set(addr: usize, v: u32) {
    // SAFETY: a device register of the STM32F405's memory map.
    unsafe { write_volatile(addr as *mut u32, v) }
}

/// The watchdog's clock: SysTick wraps, counted from COUNTFLAG.
struct Clock {
    syst: SYST,
    wraps: u32,
}

impl Clock {
    fn poll(&mut self) -> u32 {
        if self.syst.has_wrapped() {
            self.wraps = self.wraps.wrapping_add(1);
        }
        self.wraps
    }

    /// The next byte: polling, then sleeping until it comes; `None` when the watchdog expires.
    fn read_byte(&mut self) -> Option<u8> {
        // polled on the NVIC's pending bit, not on SR: QEMU's model wakes its I/O thread on
        // every read of SR or DR, which costs it a thread switch (so SR is read once a byte)
        for _ in 0..SPIN {
            // the pending bit may be stale (a byte the sleeping path below already read):
            // cleared first, so that a byte arriving now pends it again, and then RXNE decides
            // (reading DR without RXNE would return the last byte a second time)
            if reg(NVIC_ISPR1) & USART1_IRQ_BIT != 0 {
                set(NVIC_ICPR1, USART1_IRQ_BIT);
                if reg(SR) & RXNE != 0 {
                    return Some((reg(DR) & 0xFF) as u8);
                }
            }
            unsafe {
                asm!("1:", "subs {n}, {n}, #1", "bne 1b", n = inout(reg) 100u32 => _, options(nomem, nostack));
            }
        }
        let start = self.poll();
        loop {
            if reg(SR) & RXNE != 0 {
                return Some((reg(DR) & 0xFF) as u8);
            }
            if self.poll().wrapping_sub(start) >= WATCHDOG_WRAPS {
                return None;
            }
            // clear what woke the last sleep, then sleep until the next byte or wrap
            set(NVIC_ICPR1, USART1_IRQ_BIT);
            set(SCB_ICSR, PENDSTCLR);
            if reg(SR) & RXNE == 0 {
                cortex_m::asm::wfi();
            }
        }
    }
}

fn write_bytes(b: &[u8]) {
    for &x in b {
        while reg(SR) & TXE == 0 {}
        set(DR, u32::from(x));
    }
}

/// SysTick ticks elapsed between two readings of the down-counter (within one wrap).
fn ticks(f: &mut dyn FnMut()) -> u32 {
    let start = SYST::get_current();
    f();
    start.wrapping_sub(SYST::get_current()) & RELOAD
}

/// The controller step's cost. On a board, its cycles by the DWT cycle counter; under QEMU,
/// which has none (the counter stays at 0), its SysTick ticks less an empty closure's, scaled
/// by the calibration loop's instructions per tick: instructions under `-icount shift=0`.
struct Systick {
    empty: u32,
    calib_ticks: u32,
    dwt: bool,
}

impl Meter for Systick {
    fn measure(&mut self, f: &mut dyn FnMut()) -> u32 {
        if self.dwt {
            let start = DWT::cycle_count();
            f();
            return DWT::cycle_count().wrapping_sub(start);
        }
        let t = ticks(f).saturating_sub(self.empty);
        let insns =
            u64::from(t) * u64::from(CALIBRATION_INSNS) / u64::from(self.calib_ticks.max(1));
        u32::try_from(insns).unwrap_or(u32::MAX)
    }
}

/// Stands for a segment longer than any frame (the station refuses it as too long).
static TOO_LONG: [u8; MAX_WIRE + 1] = [1; MAX_WIRE + 1];

#[entry]
fn main() -> ! {
    let Some(cp) = cortex_m::Peripherals::take() else {
        exit("peripherals taken twice", false)
    };
    let (mut dcb, mut dwt) = (cp.DCB, cp.DWT);
    dcb.enable_trace();
    dwt.enable_cycle_counter();
    let c0 = DWT::cycle_count();
    cortex_m::asm::delay(1000);
    let has_dwt = DWT::cycle_count() != c0;
    let mut syst = cp.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(RELOAD);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
    // masked for good: a pending interrupt only ends a wfi
    cortex_m::interrupt::disable();
    set(RCC_APB2ENR, reg(RCC_APB2ENR) | (1 << 4));
    set(BRR, BRR_2M);
    set(CR1, CR1_ON);
    set(NVIC_ISER1, USART1_IRQ_BIT);

    let calib_ticks = ticks(&mut || unsafe {
        asm!("1:", "nop", "nop", "subs {n}, {n}, #1", "bne 1b", n = inout(reg) CALIBRATION_INSNS / 4 => _, options(nomem, nostack));
    });
    let mut meter = Systick {
        empty: ticks(&mut || {}),
        calib_ticks,
        dwt: has_dwt,
    };
    let mut clock = Clock { syst, wraps: 0 };
    let mut station = Station::new();
    let mut segment = [0u8; MAX_WIRE];
    let mut len = 0usize;
    let mut overflow = false;
    let mut out = [0u8; MAX_WIRE];
    loop {
        let Some(b) = clock.read_byte() else {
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
        write_bytes(out.get(..n).unwrap_or(&[]));
        len = 0;
        overflow = false;
    }
}

fn exit(why: &str, ok: bool) -> ! {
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

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("skinbot-pil: panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
