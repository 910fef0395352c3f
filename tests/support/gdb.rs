//! A client of QEMU's gdbstub, the GDB remote serial protocol: just enough to halt the image
//! right after it writes a device register (write watchpoints), step, and let it go. QEMU's
//! device models go on taking bytes from their sockets while the image is halted, so a test can
//! put bytes into a UART at any point of the image's program.

use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::time::Duration;

/// A connection to QEMU's gdbstub (`-gdb unix:PATH`, QEMU connecting to the test's listener).
pub struct Gdb {
    stream: UnixStream,
    buf: Vec<u8>,
}

impl Gdb {
    /// Takes QEMU's connection on `listener`.
    pub fn accept(listener: &UnixListener) -> Gdb {
        let (stream, _) = listener.accept().expect("QEMU's gdbstub connects");
        stream
            .set_read_timeout(Some(Duration::from_secs(20)))
            .unwrap();
        Gdb {
            stream,
            buf: Vec::new(),
        }
    }

    /// Sends the packet `body` and returns QEMU's reply to it.
    fn ask(&mut self, body: &str) -> String {
        let sum = body.bytes().fold(0u8, u8::wrapping_add);
        self.stream
            .write_all(format!("${body}#{sum:02x}").as_bytes())
            .unwrap();
        self.reply()
    }

    /// The next packet from QEMU (acknowledged), its acknowledgements of ours skipped.
    fn reply(&mut self) -> String {
        loop {
            if let Some(start) = self.buf.iter().position(|&b| b == b'$') {
                if let Some(hash) = self.buf[start..].iter().position(|&b| b == b'#') {
                    let end = start + hash + 3;
                    if self.buf.len() >= end {
                        let body = String::from_utf8_lossy(&self.buf[start + 1..start + hash])
                            .into_owned();
                        self.buf.drain(..end);
                        self.stream.write_all(b"+").unwrap();
                        return body;
                    }
                }
            }
            let mut chunk = [0u8; 512];
            let n = self
                .stream
                .read(&mut chunk)
                .expect("QEMU's gdbstub answers");
            assert!(n > 0, "QEMU's gdbstub closed the connection");
            self.buf.extend_from_slice(&chunk[..n]);
        }
    }

    /// Halts the image after each write to `len` bytes from `addr`.
    pub fn watch_writes(&mut self, addr: u32, len: u32) {
        let r = self.ask(&format!("Z2,{addr:x},{len:x}"));
        assert_eq!(r, "OK", "watchpoint at {addr:#x}");
    }

    /// Removes that watchpoint.
    pub fn unwatch(&mut self, addr: u32, len: u32) {
        let r = self.ask(&format!("z2,{addr:x},{len:x}"));
        assert_eq!(r, "OK", "watchpoint at {addr:#x}");
    }

    /// Runs the image to the next watchpoint, and returns the address it watches. (QEMU halts
    /// the image before the write: [`Gdb::step`] without the watchpoint makes it.)
    pub fn cont(&mut self) -> u32 {
        let r = self.ask("c");
        let addr = r
            .split(';')
            .find_map(|kv| kv.strip_prefix("watch:"))
            .unwrap_or_else(|| panic!("the image stopped otherwise than at a watchpoint: {r}"));
        u32::from_str_radix(addr, 16).unwrap()
    }

    /// Runs one instruction.
    pub fn step(&mut self) {
        let r = self.ask("s");
        assert!(r.starts_with('T') || r.starts_with('S'), "{r}");
    }

    /// Asks QEMU why the image is halted: a pass of its main loop, where its devices take what
    /// waits on their sockets.
    pub fn poke(&mut self) {
        self.ask("?");
    }

    /// Lets the image run on, without the debugger.
    pub fn detach(mut self) {
        let r = self.ask("D");
        assert_eq!(r, "OK");
    }
}
