//! Processor in the loop on Arm's Musca-B1 (QEMU `musca-b1`): its Cortex-M33 (with FPU and
//! DSP, so the thumbv7em-none-eabihf build runs as on a Cortex-M4F), running in the secure
//! state it resets to, and UART0, a PL011 with 16-byte FIFOs, as the link. QEMU's PL011 takes
//! bytes into its FIFO while the CPU is elsewhere, where a one-byte receive register makes
//! QEMU wait for the CPU between bytes: this is the fast board under QEMU.
#![no_std]
#![no_main]

use core::ptr::{read_volatile, write_volatile};

use cortex_m_rt::{entry, exception};
use skinbot_fw_pil::{receive, run, tick, Uart};

/// UART0, at its secure alias (the PPC in front of it lets only secure accesses through).
const UART0: usize = 0x5010_5000;
const DR: usize = UART0;
const FR: usize = UART0 + 0x18;
const IBRD: usize = UART0 + 0x24;
const FBRD: usize = UART0 + 0x28;
const LCR_H: usize = UART0 + 0x2C;
const CR: usize = UART0 + 0x30;
const IFLS: usize = UART0 + 0x34;
const IMSC: usize = UART0 + 0x38;
const ICR: usize = UART0 + 0x44;
/// FR: receive FIFO empty, transmit FIFO full.
const RXFE: u32 = 1 << 4;
const TXFF: u32 = 1 << 5;
/// LCR_H: 8 data bits, FIFOs on.
const LCR_8N1_FIFO: u32 = (0b11 << 5) | (1 << 4);
/// CR: UART, transmitter and receiver enable.
const CR_ON: u32 = 1 | (1 << 8) | (1 << 9);
/// IMSC: the receive and receive-timeout interrupts (the timeout takes what stays below the
/// FIFO's trigger level on a board).
const IMSC_RX: u32 = (1 << 4) | (1 << 6);
/// ICR: every interrupt.
const ICR_ALL: u32 = 0x7FF;
/// 2 Mbaud from the 40 MHz UART clock: 40e6 / (16 × 2e6) = 1.25, so 1 and 0.25 × 64 = 16.
const IBRD_2M: u32 = 1;
const FBRD_2M: u32 = 16;
/// UART0's combined interrupt (receive, receive timeout, and the rest, which stay masked):
/// the SSE-200's expansion interrupt 12, NVIC line 32 + 12. The receive line alone (39) would
/// miss the timeout, which a board needs for the bytes below the trigger level.
const UART0_IRQ: i16 = 44;
const NVIC_ISER1: usize = 0xE000_E104;

fn reg(addr: usize) -> u32 {
    // SAFETY: a device register of the Musca-B1's memory map.
    unsafe { read_volatile(addr as *const u32) }
}

fn set(addr: usize, v: u32) {
    // SAFETY: a device register of the Musca-B1's memory map.
    unsafe { write_volatile(addr as *mut u32, v) }
}

struct Pl011;

impl Uart for Pl011 {
    /// The SSE-200's main clock, which QEMU's model runs its CPU and SysTick at.
    const CORE_HZ: u32 = 40_000_000;

    /// Sets the UART up while the host may already be writing: whatever comes in, at
    /// whichever write below, ends up in the ring or raises the interrupt that takes it there.
    /// QEMU's PL011 raises its receive interrupt only when its FIFO goes from empty to one
    /// byte (a PL011 when the FIFO crosses its trigger level), so clearing that interrupt with
    /// bytes in the FIFO would leave them, and all after them, unannounced: the FIFO is
    /// emptied after the clear, and from then on every byte finds it empty or its interrupt
    /// raised.
    fn start(&mut self) {
        set(IBRD, IBRD_2M);
        set(FBRD, FBRD_2M);
        set(LCR_H, LCR_8N1_FIFO);
        // what was raised before the FIFOs were on (the bytes behind it are taken below)
        set(ICR, ICR_ALL);
        // interrupt at 1/8 full (2 bytes), the rest by the receive timeout
        set(IFLS, 0);
        set(IMSC, IMSC_RX);
        set(CR, CR_ON);
        // what came in since the clear (interrupts are masked until the loop's first wait)
        drain();
        set(NVIC_ISER1, 1 << (UART0_IRQ - 32));
    }

    fn send(&mut self, b: u8) {
        while reg(FR) & TXFF != 0 {}
        set(DR, u32::from(b));
    }
}

#[exception]
fn SysTick() {
    tick();
}

/// Empties the receive FIFO into the ring. Emptying it clears both the receive and the
/// timeout interrupt (an ICR write instead could clear the interrupt of a byte that came after
/// the last read, and strand it).
fn drain() {
    while reg(FR) & RXFE == 0 {
        receive((reg(DR) & 0xFF) as u8);
    }
}

/// UART0's interrupt (no device crate, so the default handler dispatches): the FIFO, emptied
/// into the ring.
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if irqn == UART0_IRQ {
        drain();
    }
}

#[entry]
fn main() -> ! {
    run(Pl011)
}
