//! The one place that touches the file system: [`OutputDir`] writes into a temporary folder
//! beside the target and renames it into place only when the run is complete.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// The file an interrupted run leaves in its staging folder, naming the config it ran.
pub const RESUME_FILE: &str = "resume.json";

/// A results folder in the making.
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    force: bool,
    finished: bool,
    /// Sub-folders this command writes as a whole: replaced, not merged, with --force.
    owned_folders: Vec<String>,
}

/// Problems with the output location are bad input (exit 2), detected before any work.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct OutputLocationError(pub String);

impl OutputDir {
    /// Validate the target before any work: refuse to replace any of the `files` this command
    /// writes unless `force`, and create the staging folder beside the target.
    pub fn prepare(
        target: &Path,
        force: bool,
        files: &[&str],
    ) -> std::result::Result<OutputDir, OutputLocationError> {
        let fail = |m: String| OutputLocationError(m);
        if target.exists() && !target.is_dir() {
            return Err(fail(format!(
                "the output location {} exists and is not a folder; choose another with --out DIR",
                target.display()
            )));
        }
        let parent = parent_of(target);
        std::fs::create_dir_all(&parent).map_err(|e| {
            fail(format!(
                "cannot create the output folder's parent {}: {e}",
                parent.display()
            ))
        })?;
        let staging = staging_of(target);
        if staging.exists() {
            if !force {
                return Err(fail(format!(
                    "an interrupted run left partial results in {}: continue it with --resume, or pass --force to discard them and start afresh",
                    staging.display()
                )));
            }
            std::fs::remove_dir_all(&staging).map_err(|e| {
                fail(format!(
                    "cannot remove the stale partial results {}: {e}",
                    staging.display()
                ))
            })?;
        }
        if target.is_dir() && !force {
            let existing: Vec<&str> = files
                .iter()
                .copied()
                .filter(|f| target.join(f).exists())
                .collect();
            if !existing.is_empty() {
                return Err(fail(format!(
                    "the output folder {} already holds {} from an earlier run; lunacam never overwrites silently: pass --force to replace the files it writes there (others are kept), or choose another folder with --out DIR",
                    target.display(),
                    existing.join(", ")
                )));
            }
        }
        std::fs::create_dir(&staging).map_err(|e| {
            fail(format!(
                "cannot write in {}: {e}; choose a writable folder with --out DIR",
                parent.display()
            ))
        })?;
        Ok(OutputDir {
            target: target.to_path_buf(),
            staging,
            force,
            finished: false,
            owned_folders: Vec::new(),
        })
    }

    /// Declare a sub-folder that this command writes as a whole (e.g. `frames`): with --force
    /// an existing one is replaced on commit, so no file of an earlier run is left among the
    /// new ones.
    pub fn owns_folder(&mut self, name: &str) {
        self.owned_folders.push(name.to_string());
    }

    /// Reopen the staging folder an interrupted run left beside `target`, to continue it.
    pub fn resume(
        target: &Path,
        force: bool,
    ) -> std::result::Result<OutputDir, OutputLocationError> {
        let staging = staging_of(target);
        if !staging.join(RESUME_FILE).is_file() {
            return Err(OutputLocationError(format!(
                "--resume: there is no interrupted run to continue for {} (no {}); run without --resume",
                target.display(),
                staging.join(RESUME_FILE).display()
            )));
        }
        Ok(OutputDir {
            target: target.to_path_buf(),
            staging,
            force,
            finished: false,
            owned_folders: Vec::new(),
        })
    }

    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Path of a file inside the staging folder.
    pub fn staged(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Write a whole file into the staging folder.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let p = self.staged(name);
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(&p, bytes).with_context(|| format!("writing {}", p.display()))
    }

    /// Move the finished results into place: a fresh target is one atomic rename; an
    /// existing one (with --force) receives each file by rename, keeping files lunacam did not
    /// write.
    pub fn commit(mut self) -> Result<PathBuf> {
        if !self.target.exists() {
            std::fs::rename(&self.staging, &self.target).with_context(|| {
                format!(
                    "moving {} to {}",
                    self.staging.display(),
                    self.target.display()
                )
            })?;
        } else {
            if !self.force {
                for e in std::fs::read_dir(&self.staging)? {
                    let name = e?.file_name();
                    if self.target.join(&name).exists() {
                        bail!(
                            "{} appeared in {} during the run; the new results are left in {}",
                            name.to_string_lossy(),
                            self.target.display(),
                            self.staging.display()
                        );
                    }
                }
            }
            for f in &self.owned_folders {
                let old = self.target.join(f);
                if self.staging.join(f).is_dir() && old.is_dir() {
                    std::fs::remove_dir_all(&old)
                        .with_context(|| format!("replacing {}", old.display()))?;
                }
            }
            move_into(&self.staging, &self.target)?;
            std::fs::remove_dir_all(&self.staging).ok();
        }
        self.finished = true;
        Ok(self.target.clone())
    }

    /// Leave the partial results where they are (an interrupted run) and say where.
    pub fn abandon(mut self) -> PathBuf {
        self.finished = true;
        self.staging.clone()
    }
}

/// The folder a target lives in ("." for a bare name).
fn parent_of(target: &Path) -> PathBuf {
    match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The staging folder beside a target: `.NAME.partial` (fixed, so `--resume` can find it).
fn staging_of(target: &Path) -> PathBuf {
    let leaf = target
        .file_name()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    parent_of(target).join(format!(".{leaf}.partial"))
}

fn move_into(from: &Path, to: &Path) -> Result<()> {
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let dest = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            std::fs::create_dir_all(&dest)?;
            move_into(&entry.path(), &dest)?;
        } else {
            std::fs::rename(entry.path(), &dest).with_context(|| {
                format!("moving {} into {}", entry.path().display(), to.display())
            })?;
        }
    }
    Ok(())
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.finished {
            // an error before completion: remove the staging folder (only lunacam wrote there)
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}
