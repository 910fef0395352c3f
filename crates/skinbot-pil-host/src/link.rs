//! The byte link to the firmware: a Unix socket to QEMU's serial port, or a serial device
//! (a board's UART, or a pseudo-terminal) in raw mode at a baud rate. The descriptor is
//! non-blocking: reads and writes wait with `poll(2)` for at most a timeout, so that an other
//! end that stops reading (a full socket, a stuck UART) fails the write instead of hanging it.
//! Segments are the bytes between two zeros.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::os::fd::OwnedFd;
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;
use std::time::{Duration, Instant};

use rustix::event::{poll, PollFd, PollFlags, Timespec};
use rustix::termios;

/// `O_NOCTTY`: opening a terminal does not make it the process's controlling terminal;
/// `O_NONBLOCK`: nor does the open wait for the modem's carrier (CLOCAL is set just after).
fn open_flags() -> i32 {
    (rustix::fs::OFlags::NOCTTY | rustix::fs::OFlags::NONBLOCK).bits() as i32
}

/// The baud rates a serial port can be set to (termios' own).
pub const BAUD_RATES: [u32; 16] = [
    9_600, 19_200, 38_400, 57_600, 115_200, 230_400, 460_800, 500_000, 576_000, 921_600, 1_000_000,
    1_152_000, 1_500_000, 2_000_000, 3_000_000, 4_000_000,
];

/// How long a read waits for more of a segment it has begun, µs.
const COALESCE_US: u64 = 100;

/// How long [`Link::send`] waits for the other end to take bytes.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(5);

/// Makes `file`'s descriptor non-blocking.
fn nonblocking(file: &File) -> io::Result<()> {
    let flags = rustix::fs::fcntl_getfl(file)?;
    rustix::fs::fcntl_setfl(file, flags | rustix::fs::OFlags::NONBLOCK)?;
    Ok(())
}

/// Waits at most `left` for `file` to be ready for `flags`; false when the time ran out.
fn ready(file: &File, flags: PollFlags, left: Duration) -> io::Result<bool> {
    let ts = Timespec {
        tv_sec: i64::try_from(left.as_secs()).unwrap_or(i64::MAX),
        tv_nsec: i64::from(left.subsec_nanos()),
    };
    let mut fds = [PollFd::new(file, flags)];
    match poll(&mut fds, Some(&ts)) {
        Ok(0) => Ok(false),
        Ok(_) | Err(rustix::io::Errno::INTR) => Ok(true),
        Err(e) => Err(e.into()),
    }
}

/// A link: what is written goes to the firmware; what it answers is read in segments.
pub struct Link {
    file: File,
    buf: Vec<u8>,
    /// Bytes written and read, for the summary.
    pub bytes_out: u64,
    /// Bytes read.
    pub bytes_in: u64,
}

impl Link {
    /// A link over an open socket or device (made non-blocking).
    pub fn new(fd: OwnedFd) -> io::Result<Link> {
        let file = File::from(fd);
        nonblocking(&file)?;
        Ok(Link {
            file,
            buf: Vec::with_capacity(4096),
            bytes_out: 0,
            bytes_in: 0,
        })
    }

    /// The serial device at `path`, in raw mode (8N1, no flow control) at `baud`.
    pub fn serial(path: &Path, baud: u32) -> Result<Link, String> {
        if !BAUD_RATES.contains(&baud) {
            return Err(format!(
                "--baud {baud}: not a rate a serial port takes (one of {})",
                BAUD_RATES.map(|b| b.to_string()).join(", ")
            ));
        }
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .custom_flags(open_flags())
            .open(path)
            .map_err(|e| format!("--serial {}: cannot open it: {e}", path.display()))?;
        let raw = || -> rustix::io::Result<()> {
            let mut t = termios::tcgetattr(&file)?;
            t.make_raw();
            t.control_modes |= termios::ControlModes::CLOCAL | termios::ControlModes::CREAD;
            t.control_modes -= termios::ControlModes::CSTOPB | termios::ControlModes::PARENB;
            t.set_speed(baud)?;
            termios::tcsetattr(&file, termios::OptionalActions::Now, &t)
        };
        raw().map_err(|e| {
            format!(
                "--serial {}: not a serial port (cannot set it to raw {baud} baud: {e})",
                path.display()
            )
        })?;
        Link::new(file.into()).map_err(|e| {
            format!(
                "--serial {}: cannot make it non-blocking: {e}",
                path.display()
            )
        })
    }

    /// Writes `bytes`, all of them, waiting at most [`WRITE_TIMEOUT`] for the other end to
    /// take them.
    pub fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.send_by(bytes, Instant::now() + WRITE_TIMEOUT)
    }

    /// Writes `bytes`, all of them, by `deadline`: an error of kind `TimedOut` when the other
    /// end has not taken them by then (what it took stays sent).
    pub fn send_by(&mut self, mut bytes: &[u8], deadline: Instant) -> io::Result<()> {
        while !bytes.is_empty() {
            match self.file.write(bytes) {
                Ok(0) => return Err(io::ErrorKind::WriteZero.into()),
                Ok(n) => {
                    self.bytes_out += n as u64;
                    bytes = bytes.get(n..).unwrap_or(&[]);
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    let left = deadline.saturating_duration_since(Instant::now());
                    if left.is_zero() || !ready(&self.file, PollFlags::OUT, left)? {
                        return Err(io::Error::new(
                            io::ErrorKind::TimedOut,
                            "the firmware's end of the link takes no more bytes",
                        ));
                    }
                }
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    /// The next non-empty segment, waiting at most `timeout`; `None` when none came in time;
    /// an error when the other end closed the link.
    pub fn segment(&mut self, timeout: Duration) -> io::Result<Option<Vec<u8>>> {
        let deadline = Instant::now() + timeout;
        loop {
            while let Some(z) = self.buf.iter().position(|b| *b == 0) {
                let seg: Vec<u8> = self.buf.drain(..=z).take(z).collect();
                if !seg.is_empty() {
                    return Ok(Some(seg));
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            if !ready(&self.file, PollFlags::IN, left)? {
                continue;
            }
            let mut chunk = [0u8; 4096];
            let n = match self.file.read(&mut chunk) {
                Ok(n) => n,
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::Interrupted | io::ErrorKind::WouldBlock
                    ) =>
                {
                    continue
                }
                Err(e) => return Err(e),
            };
            if n == 0 {
                return Err(io::Error::new(
                    io::ErrorKind::UnexpectedEof,
                    "the firmware's end of the link closed",
                ));
            }
            self.bytes_in += n as u64;
            self.buf.extend_from_slice(chunk.get(..n).unwrap_or(&[]));
            // a segment begun: let the rest of it come before the next read (QEMU writes a
            // byte at a time, and a wakeup per byte costs more than the wait)
            if !chunk.get(..n).unwrap_or(&[]).contains(&0) || n == 1 {
                std::thread::sleep(Duration::from_micros(COALESCE_US));
            }
        }
    }
}
