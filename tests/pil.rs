//! Processor in the loop: `skinbot pil` against the PIL images under QEMU (musca-b1, the
//! default, and netduinoplus2), a board emulated on a pseudo-terminal, the firmware's
//! refusals, its watchdog, and QEMU's lifetime under signals.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use skinbot_pil::{decode, encode, Command as Answer, Frame, Refusal, Sample, Station, Status};
use skinbot_pil_host::qemu::{Machine, Qemu};
use skinbot_workspace::{pil_images, scratch, skinbot, skinbot_bin, workspace_root};

use skinbot_workspace::json;

fn paper() -> String {
    workspace_root()
        .join("scenarios/paper.toml")
        .display()
        .to_string()
}

/// `machine`'s PIL image, built.
fn image(machine: Machine) -> PathBuf {
    pil_images().join(machine.image())
}

fn qemu_args(machine: Machine) -> Vec<String> {
    vec![
        "--qemu".into(),
        "--machine".into(),
        machine.name().into(),
        "--image".into(),
        image(machine).display().to_string(),
    ]
}

/// `skinbot pil paper.toml --qemu --machine M ARGS` in `dir`.
fn pil_on(machine: Machine, dir: &Path, args: &[&str]) -> skinbot_workspace::Output {
    let p = paper();
    let mut all: Vec<&str> = vec!["pil", &p];
    let q = qemu_args(machine);
    all.extend(q.iter().map(String::as_str));
    all.extend_from_slice(args);
    skinbot(dir, &all)
}

/// `skinbot pil paper.toml --qemu ARGS` in `dir`, on the default machine (musca-b1).
fn pil(dir: &Path, args: &[&str]) -> skinbot_workspace::Output {
    pil_on(Machine::MuscaB1, dir, args)
}

/// QEMU with `machine`'s image, and the link to it.
fn start(machine: Machine) -> (Qemu, skinbot_pil_host::link::Link) {
    Qemu::start(&image(machine), machine).unwrap()
}

/// Whether process `pid` is gone (or a zombie no one reaped: it runs no more).
fn gone(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat
            .rsplit(')')
            .next()
            .and_then(|rest| rest.split_whitespace().next())
            .is_some_and(|state| state == "Z" || state == "X"),
    }
}

/// How many seconds of the paper's run the bit-for-bit test drives through the firmware:
/// `SKINBOT_PIL_SECONDS`, or 4 in the suite (`scripts/bench-pil.sh` drives all 20).
fn paper_seconds() -> u64 {
    std::env::var("SKINBOT_PIL_SECONDS")
        .ok()
        .and_then(|n| n.parse().ok())
        .filter(|n| (1..=20).contains(n))
        .unwrap_or(4)
}

#[test]
fn the_paper_run_in_pil_is_the_host_f32_controller_bit_for_bit() {
    let dir = scratch("pil_paper");
    let secs = paper_seconds();
    let duration = format!("simulation.duration_s={secs}");
    let o = pil(
        &dir,
        &[
            "--set",
            &duration,
            "--summary",
            "s.json",
            "-o",
            "pil.mcap",
            "--log-rate",
            "100",
        ],
    );
    assert_eq!(o.code, 0, "{}{}", o.stdout, o.stderr);
    let s = json(&dir.join("s.json"));
    let p = &s["pil"];
    // every exchange, each answer equal bit for bit to the host's f32 station on the same
    // frames, and no fault on the link
    assert_eq!(p["exchanges"], secs * 1000);
    assert_eq!(p["mismatches"], 0, "{}", p["first_mismatch"]);
    assert_eq!(
        (p["held"].as_u64(), p["refused_by_firmware"].as_u64()),
        (Some(0), Some(0))
    );
    assert_eq!(s["completed"], true);
    assert_eq!(s["periods"], secs * 1000);
    // the MCU's step costs what the firmware's closed loop measures, about 2 000 instructions
    let cost = p["cost_mean"].as_f64().unwrap();
    assert!((1_500.0..3_000.0).contains(&cost), "{cost}");
    // the loop closes through the MCU's f32 controller: the error ranges of the host's own f64
    // run of the same seconds (over all 20, Table 1's), within f32's reach
    let host = skinbot(
        &dir,
        &[
            "run",
            &paper(),
            "--set",
            &duration,
            "--no-log",
            "--summary",
            "host.json",
        ],
    );
    assert_eq!(host.code, 0, "{}", host.stderr);
    let h = json(&dir.join("host.json"));
    for key in ["error_min", "error_max"] {
        for i in 0..3 {
            let (a, b) = (s[key][i].as_f64().unwrap(), h[key][i].as_f64().unwrap());
            assert!((a - b).abs() < 2e-5, "{key}[{i}]: pil {a}, host {b}");
        }
    }
    // the log: /pil at the log's rate, every message valid (the independent reader)
    if let Ok(py) = std::env::var("SKINBOT_PYTHON") {
        let check = workspace_root().join("tests/python/check_mcap.py");
        let out = Command::new(py)
            .arg(check)
            .arg(dir.join("pil.mcap"))
            .args(["--pil", "--every", "10"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{text}");
        assert!(text.contains(&format!("/pil {}", secs * 100)), "{text}");
    }
}

#[test]
fn the_two_boards_answer_alike_to_the_bit() {
    // the same image code on two chips and two UARTs: the STM32F405's USART1 and the
    // Musca-B1's PL011. Equal torques on every period make equal trajectories, so equal
    // summaries, to the last digit
    let dir = scratch("pil_boards");
    let mut summaries = Vec::new();
    for machine in Machine::ALL {
        let file = format!("{}.json", machine.name());
        let o = pil_on(
            machine,
            &dir,
            &[
                "--set",
                "simulation.duration_s=2",
                "--no-log",
                "--summary",
                &file,
            ],
        );
        assert_eq!(o.code, 0, "{machine:?}: {}{}", o.stdout, o.stderr);
        assert!(
            o.stdout.contains(&format!("QEMU {} (pid", machine.name())),
            "{}",
            o.stdout
        );
        let mut s = json(&dir.join(file));
        let p = s["pil"].take();
        assert_eq!(p["machine"], machine.name());
        assert_eq!(p["exchanges"], 2_000, "{machine:?}");
        assert_eq!(p["mismatches"], 0, "{machine:?}: {}", p["first_mismatch"]);
        assert_eq!(p["refused_by_firmware"], 0, "{machine:?}");
        // each board's meter counts the same step's instructions
        let cost = p["cost_mean"].as_f64().unwrap();
        assert!((1_500.0..3_000.0).contains(&cost), "{machine:?}: {cost}");
        summaries.push((s, cost));
    }
    let ((musca, c1), (stm32, c2)) = (&summaries[0], &summaries[1]);
    assert_eq!(musca, stm32);
    assert!((c1 - c2).abs() < 20.0, "{c1} {c2}");
}

#[test]
fn bare_qemu_runs_the_musca_b1_image_where_firmware_run_sh_builds_it() {
    // from the repository's root, as the README says: no --machine, no --image
    pil_images();
    let o = skinbot(
        &workspace_root(),
        &[
            "pil",
            &paper(),
            "--qemu",
            "--set",
            "simulation.duration_s=0.5",
            "--no-log",
        ],
    );
    assert_eq!(o.code, 0, "{}{}", o.stdout, o.stderr);
    assert!(o.stdout.contains("on QEMU musca-b1 (pid"), "{}", o.stdout);
    assert!(o.stdout.contains("pil: 500 exchanges"), "{}", o.stdout);
}

#[test]
fn injected_faults_are_counted_exactly_and_the_run_completes() {
    let dir = scratch("pil_faults");
    let o = pil(
        &dir,
        &[
            "--set",
            "simulation.duration_s=2.5",
            "--drop",
            "0.02",
            "--corrupt",
            "0.02",
            "--seed",
            "1",
            "--summary",
            "s.json",
            "-o",
            "f.mcap",
        ],
    );
    assert_eq!(o.code, 0, "{}{}", o.stdout, o.stderr);
    let s = json(&dir.join("s.json"));
    let p = &s["pil"];
    let n = |k: &str, f: &str| p[k][f].as_u64().unwrap();
    assert_eq!(s["completed"], true);
    assert!(p["stop"].is_null());
    assert_eq!(n("to_firmware", "frames"), 2_500);
    assert!(n("to_firmware", "dropped") > 20 && n("to_firmware", "corrupted") > 20);
    // the firmware's own count of what it refused is every segment the host sent but the
    // frames it sent intact (a flipped bit that makes a zero splits a frame in two); it
    // answered every segment that reached it
    let intact = n("to_firmware", "frames")
        - n("to_firmware", "dropped")
        - n("to_firmware", "corrupted")
        - n("to_firmware", "delayed");
    let segments = p["segments_to_firmware"].as_u64().unwrap();
    assert_eq!(
        p["refused_by_firmware"].as_u64().unwrap(),
        segments - intact
    );
    assert!(segments >= n("to_firmware", "frames") - n("to_firmware", "dropped"));
    assert_eq!(n("from_firmware", "frames"), segments);
    // every corrupted answer was refused by the host (one flipped bit: CRC-32 catches it)
    assert!(p["refused_by_host"].as_u64().unwrap() >= n("from_firmware", "corrupted"));
    // a period is held when its sample or its answer did not make it, at most once each
    let faults = n("to_firmware", "dropped")
        + n("to_firmware", "corrupted")
        + n("from_firmware", "dropped")
        + n("from_firmware", "corrupted");
    let held = p["held"].as_u64().unwrap();
    assert!(
        held <= faults && held + 10 >= faults,
        "held {held}, faults {faults}"
    );
    assert_eq!(p["mismatches"], 0, "{}", p["first_mismatch"]);
    // the log says so: one /pil message a period, `held` where the host held
    let chans = skinbot_log::channels::read(&dir.join("f.mcap"), &[]).unwrap();
    let exchanges = chans.iter().find(|c| c.topic == "/pil").unwrap();
    assert_eq!(exchanges.messages.len(), 2_500);
    let logged = exchanges
        .messages
        .iter()
        .filter(|m| m["held"] == true)
        .count() as u64;
    assert_eq!(logged, held);
    let log = chans.iter().find(|c| c.topic == "/log").unwrap();
    assert!(log.messages.iter().any(|m| m["message"]
        .as_str()
        .unwrap()
        .contains("the host applies the last torque it received")));
    // the same seed, the same faults
    let again = pil(
        &dir,
        &[
            "--set",
            "simulation.duration_s=2.5",
            "--drop",
            "0.02",
            "--corrupt",
            "0.02",
            "--seed",
            "1",
            "--summary",
            "again.json",
            "--no-log",
        ],
    );
    assert_eq!(again.code, 0, "{}", again.stderr);
    let a = json(&dir.join("again.json"));
    for k in [
        "to_firmware",
        "from_firmware",
        "held",
        "refused_by_firmware",
    ] {
        assert_eq!(a["pil"][k], p[k], "{k}");
    }
}

/// The paper's first 1.2 s in PIL with a burst of lost frames (T,N), its summary at `summary`.
fn burst(dir: &Path, t_n: &str, summary: &str) -> skinbot_workspace::Output {
    let args = [
        "--set",
        "simulation.duration_s=1.2",
        "--drop-burst",
        t_n,
        "--no-log",
    ];
    pil(dir, &[&args[..], &["--summary", summary]].concat())
}

#[test]
fn a_burst_of_four_lost_frames_stops_the_firmware_and_three_do_not() {
    let dir = scratch("pil_burst");
    let o = burst(&dir, "1,4", "s.json");
    assert_eq!(o.code, 3, "{}{}", o.stdout, o.stderr);
    assert!(
        o.stderr
            .contains("the firmware stopped at t = 1.004 s (link_lost)"),
        "{}",
        o.stderr
    );
    let s = json(&dir.join("s.json"));
    assert_eq!(s["pil"]["stop"]["tick"], 1004);
    assert_eq!(s["pil"]["held"], 4);
    assert_eq!(s["completed"], false);
    // five lost: the firmware never hears of it in time; the host holds 3 periods, applies
    // zero torque for one, and stops on the fifth
    let o = burst(&dir, "1,5", "s5.json");
    assert_eq!(o.code, 3, "{}{}", o.stdout, o.stderr);
    assert!(
        o.stderr
            .contains("no answer from the firmware for 5 periods at t = 1.004 s"),
        "{}",
        o.stderr
    );
    let s5 = json(&dir.join("s5.json"));
    assert_eq!(
        (
            s5["pil"]["stop"]["code"].as_str(),
            s5["pil"]["stop"]["tick"].as_u64()
        ),
        (Some("no_answer"), Some(1004))
    );
    let o = burst(&dir, "1,3", "s3.json");
    assert_eq!(o.code, 0, "{}{}", o.stdout, o.stderr);
    assert!(o.stdout.contains("held 3 "), "{}", o.stdout);
}

#[test]
fn the_sliding_mode_runs_on_the_firmware_and_late_frames_are_refused_as_late() {
    let dir = scratch("pil_smc");
    let smc = workspace_root().join("scenarios/paper-smc.toml");
    let mut args = vec!["pil".to_string(), smc.display().to_string()];
    args.extend(qemu_args(Machine::MuscaB1));
    for a in [
        "--set",
        "simulation.duration_s=1",
        "--delay",
        "0.02",
        "--delay-periods",
        "2",
        "--seed",
        "2",
        "--no-log",
        "--summary",
        "s.json",
    ] {
        args.push(a.into());
    }
    let o = skinbot(&dir, &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.code, 0, "{}{}", o.stdout, o.stderr);
    let s = json(&dir.join("s.json"));
    let p = &s["pil"];
    let n = |k: &str, f: &str| p[k][f].as_u64().unwrap();
    assert_eq!(s["controller"], "smc");
    assert_eq!(p["mismatches"], 0, "{}", p["first_mismatch"]);
    let cost = p["cost_mean"].as_f64().unwrap();
    assert!((300.0..1_000.0).contains(&cost), "{cost}");
    // a sample two periods late reaches the firmware after a newer one: refused as late
    let on_time = n("to_firmware", "frames") - n("to_firmware", "delayed");
    assert!(n("to_firmware", "delayed") > 5);
    assert_eq!(
        p["refused_by_firmware"].as_u64().unwrap(),
        p["segments_to_firmware"].as_u64().unwrap() - on_time
    );
    // an answer two periods late is one for an earlier period: discarded, counted
    assert!(p["late"].as_u64().unwrap() > 0);
    assert!(n("from_firmware", "delayed") >= p["late"].as_u64().unwrap());
}

fn framed(f: &Frame) -> Vec<u8> {
    let mut out = [0u8; skinbot_pil::MAX_WIRE];
    let n = encode(f, &mut out);
    out[..n].to_vec()
}

fn answer(link: &mut skinbot_pil_host::link::Link) -> Answer {
    let seg = link
        .segment(Duration::from_secs(10))
        .unwrap()
        .expect("an answer");
    match decode(&seg) {
        Ok(Frame::Command(c)) => c,
        other => panic!("not a command: {other:?}"),
    }
}

/// A sample at the paper's start: q of x_d = (0.75, 0.75, 0.75) m.
fn sample(seq: u32) -> Sample {
    let q = skinbot_core::Model::<f64>::paper()
        .inverse(&nalgebra::Vector3::new(0.75, 0.75, 0.75))
        .unwrap();
    Sample {
        seq,
        tick: seq - 1,
        q: [q.x as f32, q.y as f32, q.z as f32],
        qd: [0.0; 3],
        x_d: [0.75, 0.75, 0.75],
        xdot_d: [0.0; 3],
        xddot_d: [0.0; 3],
    }
}

#[test]
fn the_firmware_refuses_garbage_truncated_and_wrong_version_frames_and_counts_them() {
    let (mut q, mut link) = start(Machine::MuscaB1);
    let scenario = skinbot_scenario::Scenario::load(Path::new(&paper())).unwrap();
    let cfg = skinbot_pil::Config::of(
        skinbot_pil::ControllerCode::BlfFuzzy,
        scenario.blf(),
        scenario.smc(),
    )
    .unwrap();
    // the UART may drop what comes before the firmware enables it: configure until answered
    let start = Instant::now();
    'configured: for attempt in 0u32.. {
        let cfg = skinbot_pil::Config {
            seq: attempt,
            ..cfg
        };
        link.send(&framed(&Frame::Config(cfg))).unwrap();
        // the answers to earlier attempts may come first: only this one's counts
        while let Some(seg) = link.segment(Duration::from_millis(200)).unwrap() {
            if let Ok(Frame::ConfigReply(r)) = decode(&seg) {
                if r.seq == attempt {
                    assert!(r.ok);
                    break 'configured;
                }
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no answer to the configuration"
        );
    }
    link.send(&framed(&Frame::Sample(sample(1)))).unwrap();
    let ok = answer(&mut link);
    assert_eq!((ok.seq, ok.status), (1, Status::Ok));
    let good = framed(&Frame::Sample(sample(2)));
    let body = &good[1..good.len() - 1];
    // wrong version, with a valid CRC
    let mut raw = vec![2u8, 0x02];
    raw.extend_from_slice(&[0u8; 68]);
    raw.extend_from_slice(&crc32fast::hash(&raw).to_le_bytes());
    let mut enc = vec![0u8; 100];
    let n = cobs::try_encode(&raw, &mut enc).unwrap();
    let mut version = vec![0u8];
    version.extend_from_slice(&enc[..n]);
    version.push(0);
    let cases: [(&str, Vec<u8>, &[Refusal]); 3] = [
        (
            "garbage",
            b"\x00\x13\x37 line noise \xff\x00".to_vec(),
            &[Refusal::Framing, Refusal::Crc, Refusal::Length],
        ),
        (
            "truncated",
            [&[0u8][..], &body[..body.len() - 9], &[0u8][..]].concat(),
            &[Refusal::Crc, Refusal::Framing],
        ),
        ("wrong version", version, &[Refusal::Version]),
    ];
    let mut last_good = ok.tau;
    for (i, (what, bytes, why)) in cases.iter().enumerate() {
        link.send(bytes).unwrap();
        let c = answer(&mut link);
        assert_eq!(c.status, Status::Holding, "{what}");
        assert!(
            why.iter().any(|r| *r as u8 == c.code),
            "{what}: code {}",
            c.code
        );
        assert_eq!(c.refused, i as u32 + 1, "{what}: counted");
        assert_eq!(c.tau, last_good, "{what}: the last good torque is held");
        // the next good frame runs the controller again
        link.send(&framed(&Frame::Sample(sample(2 + i as u32))))
            .unwrap();
        let c = answer(&mut link);
        assert_eq!(
            (c.status, c.seq, c.refused),
            (Status::Ok, 2 + i as u32, i as u32 + 1),
            "{what}"
        );
        last_good = c.tau;
    }
    // a segment longer than any frame
    let mut long = vec![0u8];
    long.extend(std::iter::repeat_n(0x55u8, 400));
    long.push(0);
    link.send(&long).unwrap();
    let c = answer(&mut link);
    assert_eq!(
        (c.status, c.code),
        (Status::Holding, Refusal::TooLong as u8)
    );
    q.stop();
}

#[test]
fn the_image_ends_itself_when_the_host_is_gone() {
    // both boards: their SysTicks run at 40 and 168 MHz, each with its own reload; under
    // load: QEMU pinned to core 0, which a busy loop shares
    let _load = Busy::on_core_0();
    for machine in Machine::ALL {
        watchdog_ends(machine);
    }
}

/// A busy loop pinned to core 0, for as long as it lives.
struct Busy(std::process::Child);

impl Busy {
    fn on_core_0() -> Busy {
        let child = Command::new("taskset")
            .args(["-c", "0", "sh", "-c", "while :; do :; done"])
            .spawn()
            .expect("taskset (util-linux) runs");
        Busy(child)
    }
}

impl Drop for Busy {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn watchdog_ends(machine: Machine) {
    let (mut q, mut link) = start(machine);
    let pinned = Command::new("taskset")
        .args(["-a", "-p", "-c", "0", &q.pid().to_string()])
        .output()
        .unwrap();
    assert!(pinned.status.success(), "{pinned:?}");
    // a frame, answered (the firmware is up), then the host's end closes without a word
    let start = Instant::now();
    loop {
        link.send(&framed(&Frame::Sample(sample(1)))).unwrap();
        if link.segment(Duration::from_millis(200)).unwrap().is_some() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the firmware never answered"
        );
    }
    let last = Instant::now();
    drop(link);
    let status = q
        .wait_exit(Duration::from_secs(5))
        .unwrap_or_else(|| panic!("{machine:?}: QEMU still runs 5 s after the last frame"));
    let took = last.elapsed();
    assert!(status.success(), "{machine:?}: {status}");
    // its watchdog, not a crash, and in wall time: 34 SysTick periods of 0.1 s counted from
    // within the first (3.3 to 3.4 s), virtual time running at wall-clock speed while the image
    // sleeps, also on a loaded core; plus QEMU's exit and this loop's 10 ms polls
    assert!(
        took > Duration::from_millis(3_280) && took < Duration::from_millis(3_550),
        "{machine:?}: {took:?}"
    );
    assert!(q.output().contains("watchdog"));
}

/// Starts `skinbot pil` on the paper's 20 s, and returns it with its QEMU's pid (from the
/// line it prints first).
fn running_pil(dir: &Path) -> (std::process::Child, u32) {
    let mut child = Command::new(skinbot_bin())
        .arg("pil")
        .arg(paper())
        .args(qemu_args(Machine::MuscaB1))
        .arg("--no-log")
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.as_mut().unwrap())
        .read_line(&mut first)
        .unwrap();
    let pid: u32 = first
        .split("(pid ")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no QEMU pid in {first:?}"));
    assert!(!gone(pid));
    // the signal comes on the first line, as the run starts: its handlers are set before it
    // is printed, and the run stops at its next period (configured or not)
    (child, pid)
}

#[test]
fn every_signal_ends_skinbots_qemu() {
    use rustix::process::{kill_process, Pid, Signal};
    let dir = scratch("pil_signals");
    for (sig, code) in [
        (Signal::INT, Some(130)),
        (Signal::TERM, Some(143)),
        (Signal::HUP, Some(129)),
        (Signal::KILL, None),
    ] {
        let (mut child, qemu) = running_pil(&dir);
        let pid = Pid::from_raw(i32::try_from(child.id()).unwrap()).unwrap();
        kill_process(pid, sig).unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), code, "{sig:?}");
        let t = Instant::now();
        while !gone(qemu) {
            assert!(
                t.elapsed() < Duration::from_secs(5),
                "{sig:?}: QEMU {qemu} outlived skinbot"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        if code == Some(130) || code == Some(143) {
            assert!(err.contains("stopped by a signal"), "{sig:?}: {err}");
        }
    }
}

#[test]
fn a_board_on_a_serial_port_is_driven_the_same_way() {
    use rustix::pty::{grantpt, openpt, ptsname, unlockpt, OpenptFlags};
    let master = openpt(OpenptFlags::RDWR | OpenptFlags::NOCTTY).unwrap();
    grantpt(&master).unwrap();
    unlockpt(&master).unwrap();
    let slave = ptsname(&master, Vec::new()).unwrap().into_string().unwrap();
    let mut board = std::fs::File::from(master);
    // the board: skinbot-pil's Station, as the firmware runs it, on the pty's other end
    let emulated = std::thread::spawn(move || {
        let mut station = Station::new();
        let (mut seg, mut buf, mut answered) = (Vec::new(), [0u8; 4096], 0u32);
        let mut out = [0u8; skinbot_pil::MAX_WIRE];
        loop {
            let n = match board.read(&mut buf) {
                Ok(0) | Err(_) => return answered, // the host closed its end
                Ok(n) => n,
            };
            for &b in &buf[..n] {
                if b != 0 {
                    seg.push(b);
                    continue;
                }
                let m = station.handle(&seg, &mut skinbot_pil::NoMeter, &mut out);
                if m > 0 {
                    board.write_all(&out[..m]).unwrap();
                    answered += 1;
                }
                seg.clear();
            }
        }
    });
    let dir = scratch("pil_serial");
    let o = skinbot(
        &dir,
        &[
            "pil",
            &paper(),
            "--serial",
            &slave,
            "--baud",
            "115200",
            "--set",
            "simulation.duration_s=0.5",
            "--corrupt",
            "0.01",
            "--seed",
            "3",
            "--no-log",
            "--summary",
            "s.json",
        ],
    );
    assert_eq!(o.code, 0, "{}{}", o.stdout, o.stderr);
    let s = json(&dir.join("s.json"));
    assert_eq!(s["pil"]["exchanges"], 500);
    assert_eq!(s["pil"]["mismatches"], 0);
    assert!(s["pil"]["machine"].is_null(), "a board on --serial");
    let p = &s["pil"];
    let intact = 500 - p["to_firmware"]["corrupted"].as_u64().unwrap();
    assert!(p["to_firmware"]["corrupted"].as_u64().unwrap() > 0);
    assert_eq!(
        p["refused_by_firmware"].as_u64().unwrap(),
        p["segments_to_firmware"].as_u64().unwrap() - intact
    );
    assert!(
        o.stdout.contains(&format!("{slave} at 115200 baud")),
        "{}",
        o.stdout
    );
    // the board answered the configuration and every frame that reached it
    let answered = emulated.join().unwrap();
    assert!(answered >= 501, "{answered}");
    // a rate a serial port does not take, and a path that is not a serial port
    let o = skinbot(
        &dir,
        &["pil", &paper(), "--serial", &slave, "--baud", "12345"],
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(
        o.stderr.contains("--baud 12345: not a rate"),
        "{}",
        o.stderr
    );
    let o = skinbot(
        &dir,
        &["pil", &paper(), "--serial", "/dev/null", "--no-log"],
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(
        o.stderr.contains("--serial /dev/null: not a serial port"),
        "{}",
        o.stderr
    );
}

#[test]
fn bad_pil_options_are_one_line_errors() {
    let dir = scratch("pil_bad");
    for (args, want) in [
        (vec!["--drop", "1.5"], "--drop 1.5: must be a probability"),
        (
            vec!["--drop", "0.6", "--corrupt", "0.6"],
            "their sum must be at most 1",
        ),
        (vec!["--drop-burst", "x"], "--drop-burst \"x\": must be T,N"),
        (
            vec!["--timeout", "0"],
            "--timeout 0: must be from 0.01 to 3600 s",
        ),
    ] {
        let o = pil(&dir, &args);
        assert_ne!(o.code, 0, "{args:?}");
        skinbot_workspace::assert_one_line_error(&o);
        assert!(o.stderr.contains(want), "{args:?}: {}", o.stderr);
    }
    let o = skinbot(
        &dir,
        &[
            "pil",
            &paper(),
            "--qemu",
            "--image",
            "/nonexistent.elf",
            "--no-log",
        ],
    );
    assert_eq!(o.code, 1, "{}", o.stderr);
    skinbot_workspace::assert_one_line_error(&o);
    assert!(
        o.stderr.contains("--qemu /nonexistent.elf: no such image"),
        "{}",
        o.stderr
    );
    let o = skinbot(
        &dir,
        &["pil", &paper(), "--qemu", "--machine", "pdp11", "--no-log"],
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(
        o.stderr
            .contains("\"pdp11\": must be one of musca-b1, netduinoplus2"),
        "{}",
        o.stderr
    );
    // an image for the other machine (it would lock QEMU's CPU up at reset)
    let stm32 = image(Machine::Netduinoplus2);
    let o = skinbot(
        &dir,
        &[
            "pil",
            &paper(),
            "--qemu",
            "--image",
            stm32.to_str().unwrap(),
            "--no-log",
        ],
    );
    assert_eq!(o.code, 1, "{}", o.stderr);
    skinbot_workspace::assert_one_line_error(&o);
    assert!(
        o.stderr.contains(
            "its entry point 0x08000401 is outside musca-b1's flash (0x10000000 to 0x12000000): an image for netduinoplus2 (--machine netduinoplus2)"
        ),
        "{}",
        o.stderr
    );
    // QEMU's options with --serial, and the serial port's with --qemu
    for args in [
        vec!["--serial", "/dev/null", "--machine", "netduinoplus2"],
        vec!["--serial", "/dev/null", "--image", "x.elf"],
        vec!["--qemu", "--baud", "9600"],
    ] {
        let p = paper();
        let o = skinbot(
            &dir,
            &[&["pil", p.as_str(), "--no-log"][..], &args].concat(),
        );
        assert_eq!(o.code, 2, "{args:?}: {}", o.stderr);
        assert!(
            o.stderr.contains("cannot be used with"),
            "{args:?}: {}",
            o.stderr
        );
    }
    let walk = workspace_root().join("scenarios/fuselage-walk.toml");
    let o = skinbot(&dir, &["pil", walk.to_str().unwrap(), "--qemu"]);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr
            .contains("a mission (a walk): pil runs scenarios on the plane"),
        "{}",
        o.stderr
    );
}
