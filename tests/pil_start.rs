//! Processor in the loop, the start: the image configures however the host's first bytes meet
//! its UART's start, on both machines, start after start as CI runs it.

use std::os::unix::net::UnixListener;
use std::time::Duration;

use skinbot_pil::{encode, Config, ControllerCode, Frame, MAX_WIRE};
use skinbot_pil_host::inject::Faults;
use skinbot_pil_host::qemu::{Machine, Qemu};
use skinbot_pil_host::PilSpec;
use skinbot_scenario::{Override, Scenario};
use skinbot_workspace::{pil_images, workspace_root};

use crate::common::gdb::Gdb;

/// The paper's scenario, 20 control periods of it.
fn short_paper() -> Scenario {
    let set = Override::parse("simulation.duration_s=0.02").unwrap();
    Scenario::load_with(&workspace_root().join("scenarios/paper.toml"), &[set]).unwrap()
}

/// `machine`'s UART registers (their first address and their span): the block a board's
/// `Uart::start` writes.
fn uart_registers(machine: Machine) -> (u32, u32) {
    match machine {
        // the PL011 of UART0 at its secure alias: DR to ICR
        Machine::MuscaB1 => (0x5010_5000, 0x48),
        // USART1 of the STM32F405: SR to GTPR
        Machine::Netduinoplus2 => (0x4001_1000, 0x1C),
    }
}

/// The NVIC's set-enable register of lines 32 to 63, both boards' UART interrupt's: its
/// write ends the UART's start.
const NVIC_ISER1: (u32, u32) = (0xE000_E104, 4);

/// A configuration frame on the wire, as an earlier attempt of the host's would be (a seq the
/// host's own attempts do not reach, so that its answer is not taken for theirs).
fn early_config(s: &Scenario) -> Vec<u8> {
    let cfg = Config::of(ControllerCode::BlfFuzzy, s.blf(), s.smc()).unwrap();
    let mut out = [0u8; MAX_WIRE];
    let n = encode(&Frame::Config(Config { seq: 7_777, ..cfg }), &mut out);
    out[..n].to_vec()
}

/// Halts `machine`'s image after every write of its UART's start and lets the bytes the host
/// wrote before the image ran come in there, so that they meet each state of the start: the
/// receiver off, its FIFO just turned on, its interrupts just cleared, and so on. Then the host
/// configures the image and runs 20 periods.
fn start_with_bytes_at_every_write(machine: Machine) -> Result<(), String> {
    // (under /tmp: a socket's path has at most 107 bytes)
    let sock = std::env::temp_dir().join(format!(
        "skinbot-gdb-{}-{}.sock",
        std::process::id(),
        machine.name()
    ));
    let _ = std::fs::remove_file(&sock);
    let listener = UnixListener::bind(&sock).unwrap();
    let gdb_arg = format!("unix:{}", sock.display());
    let image = pil_images().join(machine.image());
    let (mut qemu, mut link) =
        Qemu::start_with(&image, machine, &["-S", "-gdb", &gdb_arg]).unwrap();
    let mut gdb = Gdb::accept(&listener);
    let _ = std::fs::remove_file(&sock);
    let s = short_paper();
    link.send(&early_config(&s)).unwrap();
    let uart = uart_registers(machine);
    let mut writes = 0;
    loop {
        for (addr, len) in [uart, NVIC_ISER1] {
            gdb.watch_writes(addr, len);
        }
        let at = gdb.cont();
        for (addr, len) in [uart, NVIC_ISER1] {
            gdb.unwatch(addr, len);
        }
        // the write itself
        gdb.step();
        if at == NVIC_ISER1.0 {
            break;
        }
        assert!((uart.0..uart.0 + uart.1).contains(&at), "{at:#x}");
        writes += 1;
        // QEMU's main loop goes round while the image is halted: the UART takes what it can
        for _ in 0..3 {
            gdb.poke();
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    // the PL011's start writes 7 registers, the USART's 2
    assert!(writes >= 2, "{machine:?}: {writes} writes");
    gdb.detach();
    let run = skinbot_pil_host::run(
        &s,
        &mut link,
        PilSpec {
            faults: Faults::default(),
            timeout: Duration::from_secs(5),
            log: None,
            keep_going: &|| true,
        },
    );
    let run = run.map_err(|e| {
        qemu.stop();
        format!("{machine:?}: {e} (QEMU: {})", qemu.output())
    })?;
    assert!(run.result.completed, "{machine:?}");
    assert_eq!(run.report.exchanges, 20);
    assert_eq!(run.report.mismatches, 0, "{:?}", run.report.first_mismatch);
    assert_eq!(run.report.held, 0);
    Ok(())
}

#[test]
fn bytes_meeting_every_step_of_the_uarts_start_do_not_strand_the_receiver() {
    // both machines, then what failed
    let failed: Vec<String> = Machine::ALL
        .into_iter()
        .filter_map(|m| start_with_bytes_at_every_write(m).err())
        .collect();
    assert!(failed.is_empty(), "{}", failed.join("; "));
}
