//! All-or-nothing output: files are collected in memory, written into a staging folder inside the
//! output directory, then renamed into place. A failure before the commit leaves the directory as it
//! was; the renames themselves are atomic per file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// Files to be written, relative to the output directory.
#[derive(Debug, Default)]
pub struct Output {
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl Output {
    /// Queues a file.
    pub fn add(&mut self, relative: impl Into<PathBuf>, bytes: impl Into<Vec<u8>>) {
        self.files.push((relative.into(), bytes.into()));
    }

    /// The queued paths, in order.
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        self.files.iter().map(|(p, _)| p.as_path())
    }

    /// Writes everything into `dir` (created if missing).
    pub fn commit(self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating output directory {}", dir.display()))?;
        let staging = dir.join(format!(".burnish-staging-{}", std::process::id()));
        let result = (|| -> Result<()> {
            for (rel, bytes) in &self.files {
                let p = staging.join(rel);
                if let Some(parent) = p.parent() {
                    std::fs::create_dir_all(parent)
                        .with_context(|| format!("creating {}", parent.display()))?;
                }
                std::fs::write(&p, bytes).with_context(|| format!("writing {}", p.display()))?;
            }
            for (rel, _) in &self.files {
                let to = dir.join(rel);
                if let Some(parent) = to.parent() {
                    std::fs::create_dir_all(parent)
                        .with_context(|| format!("creating {}", parent.display()))?;
                }
                std::fs::rename(staging.join(rel), &to)
                    .with_context(|| format!("moving {} into place", to.display()))?;
            }
            Ok(())
        })();
        let _ = std::fs::remove_dir_all(&staging);
        result
    }
}
