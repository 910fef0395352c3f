//! Processor in the loop on the Netduino Plus 2 (QEMU `netduinoplus2`): an STM32F405,
//! Cortex-M4F at 168 MHz, and its USART1 as the link. The USART holds one received byte, so
//! QEMU waits for the CPU to read it before it takes the next: the slower board under QEMU,
//! and the chip a robot's board is likely to carry.
#![no_std]
#![no_main]

use core::ptr::{read_volatile, write_volatile};

use cortex_m_rt::{entry, exception};
use skinbot_fw_pil::{receive, run, tick, Uart};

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
/// USART1's interrupt, and the NVIC's set-enable register for lines 32 to 63.
const USART1_IRQ: i16 = 37;
const NVIC_ISER1: usize = 0xE000_E104;

fn reg(addr: usize) -> u32 {
    // SAFETY: a device register of the STM32F405's memory map.
    unsafe { read_volatile(addr as *const u32) }
}

fn set(addr: usize, v: u32) {
    // SAFETY: a device register of the STM32F405's memory map.
    unsafe { write_volatile(addr as *mut u32, v) }
}

struct Usart1;

impl Uart for Usart1 {
    const CORE_HZ: u32 = 168_000_000;

    fn start(&mut self) {
        set(RCC_APB2ENR, reg(RCC_APB2ENR) | (1 << 4));
        set(BRR, BRR_2M);
        set(CR1, CR1_ON);
        set(NVIC_ISER1, 1 << (USART1_IRQ - 32));
    }

    fn send(&mut self, b: u8) {
        while reg(SR) & TXE == 0 {}
        set(DR, u32::from(b));
    }
}

#[exception]
fn SysTick() {
    tick();
}

/// USART1's interrupt (no device crate, so the default handler dispatches): SR, then DR when
/// RXNE says a byte is there (the pair also clears an overrun).
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if irqn == USART1_IRQ && reg(SR) & RXNE != 0 {
        receive((reg(DR) & 0xFF) as u8);
    }
}

#[entry]
fn main() -> ! {
    run(Usart1)
}
