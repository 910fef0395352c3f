//! The PIL image under QEMU (Arm's Musca-B1 or the Netduino Plus 2), its UART on a Unix
//! socket that skinbot listens on.
//! QEMU never outlives skinbot: it is killed when [`Qemu`] drops (every return and unwind
//! path), it gets SIGKILL from the kernel when skinbot's process ends for any reason, a
//! SIGKILL included (`PR_SET_PDEATHSIG`), and the image's own watchdog ends it 3.3 to 3.4 s
//! after its last byte.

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

/// The QEMU machines the PIL image is built for (`firmware/pil/src/bin/`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Machine {
    /// Arm's Musca-B1: a Cortex-M33 with FPU and DSP (it runs the thumbv7em-none-eabihf
    /// build), UART0 a PL011 with a 16-byte receive FIFO. The fast one under QEMU: its UART
    /// takes bytes while the CPU is elsewhere.
    MuscaB1,
    /// The Netduino Plus 2: an STM32F405 (Cortex-M4F at 168 MHz), its USART1. QEMU hands it
    /// one byte per wakeup of its I/O thread, about 1.7 times slower.
    Netduinoplus2,
}

impl Machine {
    /// Every machine, the default first.
    pub const ALL: [Machine; 2] = [Machine::MuscaB1, Machine::Netduinoplus2];

    /// QEMU's name for it (`-M`), and the CLI's.
    pub fn name(self) -> &'static str {
        match self {
            Machine::MuscaB1 => "musca-b1",
            Machine::Netduinoplus2 => "netduinoplus2",
        }
    }

    /// The machine called `name`.
    pub fn from_name(name: &str) -> Option<Machine> {
        Machine::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Its image's file name in `firmware/target/thumbv7em-none-eabihf/release/`.
    pub fn image(self) -> &'static str {
        match self {
            Machine::MuscaB1 => "skinbot-pil-musca-b1",
            Machine::Netduinoplus2 => "skinbot-pil-netduinoplus2",
        }
    }

    /// The first of `places` that holds this machine's image (a regular file named
    /// [`Machine::image`]); the error names every place and path it tried.
    pub fn find_image(self, places: &[Place]) -> Result<PathBuf, String> {
        let mut tried = Vec::new();
        for place in places {
            match &place.dir {
                Some(dir) => {
                    let path = dir.join(self.image());
                    if path.is_file() {
                        return Ok(path);
                    }
                    tried.push(format!("{} ({})", path.display(), place.what));
                }
                None => tried.push(place.what.clone()),
            }
        }
        Err(format!(
            "--qemu: no image for {} found; tried {}: build it with `bash firmware/run.sh` in the repository, or name it with --image or ${IMAGES_VAR}",
            self.name(),
            tried.join(", ")
        ))
    }

    /// Where its flash is (start, end): the image's entry point must be in it.
    fn flash(self) -> (u32, u32) {
        match self {
            Machine::MuscaB1 => (0x1000_0000, 0x1200_0000),
            Machine::Netduinoplus2 => (0x0800_0000, 0x0810_0000),
        }
    }

    /// Checks that `image` is a 32-bit little-endian ARM ELF whose entry point is in this
    /// machine's flash (an image for the other machine locks QEMU's CPU up at reset).
    fn check_image(self, image: &Path) -> Result<(), String> {
        let shown = image.display();
        let mut head = [0u8; 0x1C];
        std::fs::File::open(image)
            .and_then(|mut f| f.read_exact(&mut head))
            .map_err(|e| format!("--image {shown}: cannot read its ELF header: {e}"))?;
        let half = |at: usize| u16::from_le_bytes([head[at], head[at + 1]]);
        if head[..4] != *b"\x7fELF" || head[4] != 1 || head[5] != 1 || half(0x12) != 40 {
            return Err(format!(
                "--image {shown}: not a 32-bit little-endian ARM ELF (the PIL images are firmware/pil's)"
            ));
        }
        let entry = u32::from_le_bytes([head[0x18], head[0x19], head[0x1A], head[0x1B]]);
        let within = |m: Machine| (m.flash().0..m.flash().1).contains(&entry);
        if within(self) {
            return Ok(());
        }
        let (start, end) = self.flash();
        let hint = match Machine::ALL.into_iter().find(|&m| within(m)) {
            Some(m) => format!(": an image for {} (--machine {})", m.name(), m.name()),
            None => String::new(),
        };
        Err(format!(
            "--image {shown}: its entry point {entry:#010x} is outside {}'s flash ({start:#010x} to {end:#010x}){hint}",
            self.name()
        ))
    }

    /// `-icount shift=N`: an instruction takes 2^N ns of virtual time, chosen so that SysTick
    /// (at the core clock, 40 or 168 MHz) ticks about 0.65 times an instruction and the
    /// image's meter resolves the step's instructions to 2 or so.
    fn icount_shift(self) -> u32 {
        match self {
            Machine::MuscaB1 => 4,
            Machine::Netduinoplus2 => 2,
        }
    }
}

/// The variable naming a directory of PIL images, the first place [`default_places`] gives.
pub const IMAGES_VAR: &str = "SKINBOT_PIL_IMAGES";

/// Where the images of the repository this crate was built from are (`firmware/run.sh` and
/// `cargo build --release` in `firmware/` build them there).
fn repository_images() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .unwrap_or(Path::new("."));
    root.join("firmware/target/thumbv7em-none-eabihf/release")
}

/// A directory where a machine's image may be, and what it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Place {
    /// The directory (`None`: the place is not set, as a variable that is not).
    pub dir: Option<PathBuf>,
    /// What the place is, as the error names it.
    pub what: String,
}

/// The places to look for an image that was not named, in this order: the directory in
/// `$SKINBOT_PIL_IMAGES` (`var`), the directory of the running program (`exe`), and the
/// firmware's target directory in the repository this program was built from.
pub fn places(var: Option<&std::ffi::OsStr>, exe: Option<&Path>) -> Vec<Place> {
    let var = var.filter(|v| !v.is_empty());
    vec![
        Place {
            dir: var.map(PathBuf::from),
            what: format!(
                "${IMAGES_VAR}{}",
                if var.is_some() { "" } else { " (not set)" }
            ),
        },
        Place {
            dir: exe.and_then(Path::parent).map(Path::to_path_buf),
            what: "beside skinbot".into(),
        },
        Place {
            dir: Some(repository_images()),
            what: "the repository skinbot was built from".into(),
        },
    ]
}

/// [`places`] for this process: its environment and its executable.
pub fn default_places() -> Vec<Place> {
    let var = std::env::var_os(IMAGES_VAR);
    places(var.as_deref(), std::env::current_exe().ok().as_deref())
}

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
    /// Starts `image` under QEMU's `machine` and returns it with the link to its UART.
    pub fn start(image: &Path, machine: Machine) -> Result<(Qemu, Link), String> {
        Qemu::start_with(image, machine, &[])
    }

    /// [`Qemu::start`] with `extra` arguments after QEMU's own (for example `-S` and `-gdb
    /// unix:PATH` to start the image halted under QEMU's gdbstub).
    pub fn start_with(
        image: &Path,
        machine: Machine,
        extra: &[&str],
    ) -> Result<(Qemu, Link), String> {
        if !image.is_file() {
            return Err(format!(
                "--qemu {}: no such image (build it with `bash firmware/run.sh`, or `cargo build --release --target thumbv7em-none-eabihf --bin {}` in firmware/)",
                image.display(),
                machine.image()
            ));
        }
        machine.check_image(image)?;
        let dir = tempfile::Builder::new()
            .prefix("skinbot-pil-")
            .tempdir()
            .map_err(|e| format!("cannot make a directory for QEMU's socket: {e}"))?;
        let sock: PathBuf = dir.path().join("uart.sock");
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
        cmd.args(["-M", machine.name(), "-display", "none", "-monitor", "none"])
            .args([
                "-chardev",
                &format!("socket,id=uart,path={}", sock.display()),
            ])
            .args(["-serial", "chardev:uart"])
            .args(["-semihosting-config", "enable=on,target=native"])
            .args(["-icount", &format!("shift={}", machine.icount_shift())])
            .arg("-kernel")
            .arg(image)
            .args(extra)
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
                Err(e) => return Err(format!("QEMU's UART did not connect: {e}")),
            }
            if let Ok(Some(status)) = q.child.try_wait() {
                return Err(format!("{QEMU} exited at start ({status}): {}", q.output()));
            }
            if start.elapsed() > CONNECT {
                return Err(format!(
                    "{QEMU} did not connect its UART within {CONNECT:?}"
                ));
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let link = Link::new(OwnedFd::from(stream)).map_err(|e| format!("QEMU's UART: {e}"))?;
        Ok((q, link))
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
