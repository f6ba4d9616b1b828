//! Helpers shared by the CLI's integration tests: the binary under test and temporary directories.
//! Each test file includes this module and uses part of it, hence the `dead_code` allowance.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `burnish` binary that cargo built for this test run.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_burnish"))
}

/// A fresh temporary directory, removed when the test passes (kept for inspection when it fails):
/// the suite writes about 2 GB of plans and reports, which filled the disk when left behind.
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// An empty directory `burnish-{suite}-{name}-{pid}` under the system's temporary folder: the
/// suite and the process id keep test files (and parallel runs) from sharing one.
pub fn tempdir(suite: &str, name: &str) -> TempDir {
    let dir = std::env::temp_dir().join(format!("burnish-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    TempDir(dir)
}

/// Runs the binary with `args` in `dir`, capturing its output.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin().current_dir(dir).args(args).output().unwrap()
}
