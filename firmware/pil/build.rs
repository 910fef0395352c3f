//! Gives each board's binary its own memory.x (boards/<board>/memory.x), where cortex-m-rt's
//! link.x finds it: a directory of its own on that binary's linker search path.
use std::{env, fs, path::PathBuf};

/// (binary, board directory)
const BOARDS: [(&str, &str); 2] = [
    ("skinbot-pil-musca-b1", "musca-b1"),
    ("skinbot-pil-netduinoplus2", "netduinoplus2"),
];

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    for (bin, board) in BOARDS {
        let dir = out.join(board);
        fs::create_dir_all(&dir).expect("OUT_DIR is writable");
        let src = PathBuf::from("boards").join(board).join("memory.x");
        fs::copy(&src, dir.join("memory.x")).expect("the board's memory.x exists");
        println!("cargo:rustc-link-arg-bin={bin}=-L{}", dir.display());
        println!("cargo:rerun-if-changed={}", src.display());
    }
}
