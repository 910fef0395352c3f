//! The PIL image under QEMU's netduinoplus2, its USART1 on a Unix socket that skinbot listens
//! on.
//! QEMU never outlives skinbot: it is killed when [`Qemu`] drops (every return and unwind
//! path), it gets SIGKILL from the kernel when skinbot's process ends for any reason, a
//! SIGKILL included (`PR_SET_PDEATHSIG`), and the image's own watchdog ends it 3.4 s after
//! its last byte.

use std::io::Read;
use std::os::fd::OwnedFd;
use std::os::unix::net::UnixListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::link::Link;

/// `name` on the PATH.
fn which(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH")?
        .to_str()?
        .split(':')
        .map(|d| Path::new(d).join(name))
        .find(|p| p.is_file())
}

/// The QEMU machine: the Netduino Plus 2, an STM32F405 (Cortex-M4F at 168 MHz), its USART1
/// on QEMU's first serial port.
pub const MACHINE: &str = "netduinoplus2";

/// The QEMU program.
pub const QEMU: &str = "qemu-system-arm";

/// How long QEMU has to start and connect.
const CONNECT: Duration = Duration::from_secs(20);

/// A running QEMU with the image.
pub struct Qemu {
    child: Child,
    pdeathsig: bool,
    _dir: tempfile::TempDir,
}

impl Qemu {
    /// Starts `image` under QEMU and returns it with the link to its USART1.
    pub fn start(image: &Path) -> Result<(Qemu, Link), String> {
        if !image.is_file() {
            return Err(format!(
                "--qemu {}: no such image (build it with `bash firmware/run.sh`, or `cargo build --release --target thumbv7em-none-eabihf --bin skinbot-pil` in firmware/)",
                image.display()
            ));
        }
        let dir = tempfile::Builder::new()
            .prefix("skinbot-pil-")
            .tempdir()
            .map_err(|e| format!("cannot make a directory for QEMU's socket: {e}"))?;
        let sock: PathBuf = dir.path().join("usart1.sock");
        let listener = UnixListener::bind(&sock)
            .map_err(|e| format!("cannot listen on {}: {e}", sock.display()))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| format!("cannot listen on {}: {e}", sock.display()))?;
        // setpriv (util-linux) sets QEMU's parent-death signal and execs it: QEMU gets SIGKILL
        // when skinbot's process ends, however it ends
        let setpriv = which("setpriv");
        let pdeathsig = setpriv.is_some();
        let mut cmd = match setpriv {
            Some(setpriv) => {
                let mut c = Command::new(setpriv);
                c.args(["--pdeathsig", "KILL", "--", QEMU]);
                c
            }
            None => Command::new(QEMU),
        };
        cmd.args(["-M", MACHINE, "-display", "none", "-monitor", "none"])
            .args([
                "-chardev",
                &format!("socket,id=usart1,path={}", sock.display()),
            ])
            .args(["-serial", "chardev:usart1"])
            .args(["-semihosting-config", "enable=on,target=native"])
            .args(["-icount", "shift=0"])
            .arg("-kernel")
            .arg(image)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let child = cmd.spawn().map_err(|e| {
            format!("--qemu: cannot start {QEMU}: {e} (firmware/run.sh installs it: apt-get install qemu-system-arm)")
        })?;
        let mut q = Qemu {
            child,
            pdeathsig,
            _dir: dir,
        };
        let start = Instant::now();
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
                Err(e) => return Err(format!("QEMU's USART1 did not connect: {e}")),
            }
            if let Ok(Some(status)) = q.child.try_wait() {
                return Err(format!("{QEMU} exited at start ({status}): {}", q.output()));
            }
            if start.elapsed() > CONNECT {
                return Err(format!(
                    "{QEMU} did not connect its USART1 within {CONNECT:?}"
                ));
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        stream
            .set_nonblocking(false)
            .map_err(|e| format!("QEMU's USART1: {e}"))?;
        Ok((q, Link::new(OwnedFd::from(stream))))
    }

    /// Whether QEMU gets SIGKILL when skinbot's process ends (util-linux's `setpriv` was on
    /// the PATH); without it, the image's watchdog ends it.
    pub fn dies_with_skinbot(&self) -> bool {
        self.pdeathsig
    }

    /// QEMU's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// What QEMU and the image printed (once QEMU has exited), on one line.
    pub fn output(&mut self) -> String {
        let mut text = String::new();
        for pipe in [
            self.child
                .stdout
                .take()
                .map(|p| Box::new(p) as Box<dyn Read>),
            self.child
                .stderr
                .take()
                .map(|p| Box::new(p) as Box<dyn Read>),
        ]
        .into_iter()
        .flatten()
        {
            let mut p = pipe;
            let _ = p.read_to_string(&mut text);
        }
        text.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// Waits at most `timeout` for QEMU to exit by itself: its exit status, or `None` while it
    /// still runs.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<std::process::ExitStatus> {
        let start = Instant::now();
        loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                return Some(status);
            }
            if start.elapsed() > timeout {
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Ends QEMU and waits for it.
    pub fn stop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        self.stop();
    }
}
