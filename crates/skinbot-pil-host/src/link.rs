//! The byte link to the firmware: a Unix socket to QEMU's serial port, or a serial device
//! (a board's UART, or a pseudo-terminal) in raw mode at a baud rate. Reads wait with
//! `poll(2)` for at most a timeout; segments are the bytes between two zeros.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::os::fd::OwnedFd;
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;
use std::time::{Duration, Instant};

use rustix::event::{poll, PollFd, PollFlags, Timespec};
use rustix::termios;

/// `O_NOCTTY`: opening a terminal does not make it the process's controlling terminal.
fn libc_o_noctty() -> i32 {
    rustix::fs::OFlags::NOCTTY.bits() as i32
}

/// The baud rates a serial port can be set to (termios' own).
pub const BAUD_RATES: [u32; 16] = [
    9_600, 19_200, 38_400, 57_600, 115_200, 230_400, 460_800, 500_000, 576_000, 921_600, 1_000_000,
    1_152_000, 1_500_000, 2_000_000, 3_000_000, 4_000_000,
];

/// How long a read waits for more of a segment it has begun, µs.
const COALESCE_US: u64 = 100;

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
    /// A link over an open socket or device.
    pub fn new(fd: OwnedFd) -> Link {
        Link {
            file: File::from(fd),
            buf: Vec::with_capacity(4096),
            bytes_out: 0,
            bytes_in: 0,
        }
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
            .custom_flags(libc_o_noctty())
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
        Ok(Link {
            file,
            buf: Vec::with_capacity(4096),
            bytes_out: 0,
            bytes_in: 0,
        })
    }

    /// Writes `bytes`, all of them.
    pub fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.file.write_all(bytes)?;
        self.bytes_out += bytes.len() as u64;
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
            let ts = Timespec {
                tv_sec: i64::try_from(left.as_secs()).unwrap_or(i64::MAX),
                tv_nsec: i64::from(left.subsec_nanos()),
            };
            let mut fds = [PollFd::new(&self.file, PollFlags::IN)];
            match poll(&mut fds, Some(&ts)) {
                Ok(0) => continue,
                Ok(_) => {}
                Err(rustix::io::Errno::INTR) => continue,
                Err(e) => return Err(e.into()),
            }
            let mut chunk = [0u8; 4096];
            let n = match self.file.read(&mut chunk) {
                Ok(n) => n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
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
