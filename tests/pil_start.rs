//! Processor in the loop, the start: the image configures however the host's first bytes meet
//! its UART's start, on both machines, start after start as CI runs it.

use std::io::{Read, Write};
use std::os::fd::OwnedFd;
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use skinbot_pil::{encode, Config, ControllerCode, Frame, MAX_WIRE};
use skinbot_pil_host::inject::Faults;
use skinbot_pil_host::link::Link;
use skinbot_pil_host::qemu::{self, Machine, Qemu, IMAGES_VAR};
use skinbot_pil_host::PilSpec;
use skinbot_scenario::{Override, Scenario};
use skinbot_workspace::{pil_images, scratch, skinbot_bin, workspace_root};

use skinbot_workspace::gdb::Gdb;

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

/// `skinbot pil` on the paper's first 20 periods as CI runs it: under `timeout`, in a session
/// of its own (no controlling terminal), stdin from /dev/null, pinned to core 0, in `dir`, with
/// `env` set; the image found as a user's would be (no --image).
fn pil_as_ci(machine: Machine, dir: &Path, env: &[(&str, &Path)]) -> std::process::Output {
    let paper = workspace_root().join("scenarios/paper.toml");
    let mut cmd = Command::new("setsid");
    cmd.args(["--wait", "timeout", "-k", "2", "60", "taskset", "-c", "0"])
        .arg(skinbot_bin())
        .arg("pil")
        .arg(paper)
        .args(["--qemu", "--machine", machine.name()])
        .args(["--set", "simulation.duration_s=0.02", "--no-log"])
        .current_dir(dir)
        .env_remove(IMAGES_VAR)
        .stdin(Stdio::null());
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output()
        .expect("setsid, timeout and taskset (util-linux, coreutils) run")
}

/// How many starts in a row each machine's test makes: `SKINBOT_PIL_STARTS`, or 10 in the
/// suite (`scripts/bench-pil.sh` makes 50 of each).
fn starts() -> usize {
    std::env::var("SKINBOT_PIL_STARTS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(10)
}

/// [`starts`] starts in a row of `machine`'s image, each configured and run to its end.
fn starts_in_a_row(machine: Machine) {
    pil_images();
    let dir = scratch(&format!("pil_starts_{}", machine.name()));
    let n = starts();
    for i in 0..n {
        let o = pil_as_ci(machine, &dir, &[]);
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        assert!(
            o.status.success(),
            "{machine:?}, start {i} of {n}: {}{out}{err}",
            o.status
        );
        assert!(out.contains("· completed"), "{out}");
        assert!(out.contains("pil: 20 exchanges"), "{out}");
        assert!(
            out.contains("differing from the host's f32 controller 0"),
            "{out}"
        );
    }
}

#[test]
fn starts_in_a_row_of_the_musca_b1_image_as_ci_runs_them_all_configure_and_complete() {
    starts_in_a_row(Machine::MuscaB1);
}

#[test]
fn starts_in_a_row_of_the_netduinoplus2_image_as_ci_runs_them_all_configure_and_complete() {
    starts_in_a_row(Machine::Netduinoplus2);
}

/// The image `skinbot pil` used, from its `image:` line.
fn image_line(stdout: &[u8]) -> PathBuf {
    let text = String::from_utf8_lossy(stdout);
    let line = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("image: "))
        .unwrap_or_else(|| panic!("no image line: {text}"));
    PathBuf::from(line)
}

#[test]
fn run_from_outside_the_repository_skinbot_finds_its_image() {
    let images = pil_images();
    // a folder outside the repository, and a folder of images named by the variable
    let outside = std::env::temp_dir().join(format!("skinbot-elsewhere-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&outside);
    std::fs::create_dir_all(outside.join("images")).unwrap();
    assert!(!outside.starts_with(workspace_root()));
    let image = Machine::MuscaB1.image();
    // no variable: the repository skinbot was built from
    let o = pil_as_ci(Machine::MuscaB1, &outside, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        image_line(&o.stdout).canonicalize().unwrap(),
        images.join(image).canonicalize().unwrap()
    );
    // the variable first, when its folder has the image
    let mine = outside.join("images");
    std::fs::copy(images.join(image), mine.join(image)).unwrap();
    let o = pil_as_ci(Machine::MuscaB1, &outside, &[(IMAGES_VAR, &mine)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(image_line(&o.stdout), mine.join(image));
    // a folder without it: the next place
    let o = pil_as_ci(Machine::MuscaB1, &outside, &[(IMAGES_VAR, &outside)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        image_line(&o.stdout).canonicalize().unwrap(),
        images.join(image).canonicalize().unwrap()
    );
    std::fs::remove_dir_all(&outside).unwrap();
}

#[test]
fn the_places_an_image_is_looked_for_come_in_their_documented_order() {
    let dir = scratch("pil_image_places");
    let (var, bin) = (dir.join("var"), dir.join("bin"));
    for d in [&var, &bin] {
        std::fs::create_dir_all(d).unwrap();
    }
    let exe = bin.join("skinbot");
    let places = qemu::places(Some(var.as_os_str()), Some(&exe));
    let dirs: Vec<_> = places.iter().map(|p| p.dir.clone()).collect();
    let repository = workspace_root().join("firmware/target/thumbv7em-none-eabihf/release");
    assert_eq!(
        dirs,
        [Some(var.clone()), Some(bin.clone()), Some(repository)]
    );
    // an empty variable is no variable
    let unset = qemu::places(Some(std::ffi::OsStr::new("")), Some(&exe));
    assert_eq!(unset[0].dir, None);
    assert!(unset[0].what.contains("not set"), "{}", unset[0].what);
    // the first place that has it wins; a folder, or a file of another name, is not it
    let m = Machine::Netduinoplus2;
    std::fs::create_dir_all(var.join(m.image())).unwrap();
    std::fs::write(bin.join(Machine::MuscaB1.image()), b"x").unwrap();
    let two = &places[..2];
    let err = m.find_image(two).unwrap_err();
    // one line, every path tried, and what to do
    assert!(!err.contains('\n'), "{err}");
    for p in [var.join(m.image()), bin.join(m.image())] {
        assert!(err.contains(&p.display().to_string()), "{err}");
    }
    assert!(
        err.contains("$SKINBOT_PIL_IMAGES") && err.contains("beside skinbot"),
        "{err}"
    );
    assert!(
        err.contains("firmware/run.sh") && err.contains("--image"),
        "{err}"
    );
    std::fs::write(bin.join(m.image()), b"x").unwrap();
    assert_eq!(m.find_image(two).unwrap(), bin.join(m.image()));
    std::fs::remove_dir(var.join(m.image())).unwrap();
    std::fs::write(var.join(m.image()), b"x").unwrap();
    assert_eq!(m.find_image(two).unwrap(), var.join(m.image()));
    // the variable not set: the other places, and the error says it was not
    let none = qemu::places(None, Some(&dir.join("nowhere/skinbot")));
    let err = m.find_image(&none[..2]).unwrap_err();
    assert!(err.contains("$SKINBOT_PIL_IMAGES (not set)"), "{err}");
}

#[test]
fn a_write_the_other_end_never_takes_fails_by_its_deadline() {
    // a firmware that stops reading (its UART's FIFO full, nothing draining it) fills the
    // link: the host's write ends at its deadline instead of hanging the run
    let (mine, mut theirs) = UnixStream::pair().unwrap();
    let mut link = Link::new(OwnedFd::from(mine)).unwrap();
    let wait = Duration::from_millis(300);
    // on a thread, so that a write that hangs fails the test instead of hanging it
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let t0 = Instant::now();
        let e = link.send_by(&vec![1u8; 16 << 20], t0 + wait).unwrap_err();
        tx.send((e, t0.elapsed(), link)).unwrap();
    });
    let (e, took, mut link) = rx
        .recv_timeout(Duration::from_secs(10))
        .expect("the write still hangs 10 s on");
    assert_eq!(e.kind(), std::io::ErrorKind::TimedOut, "{e}");
    assert!(took >= wait && took < Duration::from_secs(3), "{took:?}");
    // what it counts as sent is what the other end can read, and not all of it
    theirs.set_nonblocking(true).unwrap();
    let mut got = Vec::new();
    let _ = theirs.read_to_end(&mut got);
    assert_eq!(got.len() as u64, link.bytes_out);
    assert!(link.bytes_out > 0 && link.bytes_out < 16 << 20);
    // and the link still works both ways
    link.send(&[0, 5, 0]).unwrap();
    theirs.set_nonblocking(false).unwrap();
    theirs.write_all(&[0, 7, 7, 0]).unwrap();
    let seg = link.segment(Duration::from_secs(5)).unwrap();
    assert_eq!(seg.as_deref(), Some(&[7u8, 7][..]));
}
