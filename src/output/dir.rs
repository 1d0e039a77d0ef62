//! The one place that touches the file system for results: [`OutputDir`] locks the output
//! folder, writes into a staging folder inside it and moves the files into place only when
//! the run is complete, rolling back if the move fails.
//!
//! Layout of a results folder `DIR/`:
//!
//! ```text
//! DIR/curve.csv, DIR/frames/…            the results (and any files of the user's)
//! DIR/.lunacam/ABOUT.txt                 marks the folder as lunacam's bookkeeping
//! DIR/.lunacam/lock                      flock-ed by the run writing here; holds its pid
//! DIR/.lunacam/staging-<command>/        the run in progress (or interrupted: `run --resume`)
//! DIR/.lunacam/manifest-<command>.txt    the files the last complete <command> put in DIR
//! DIR/.lunacam/backup-<command>/         during a commit: the files being replaced
//! ```
//!
//! * The lock is an OS lock ([`fs4`], flock): the kernel drops it when its holder dies, so a
//!   killed run never blocks the next; a second run on the same folder is refused at once,
//!   naming the pid of the first.
//! * The staging folder lives inside `DIR/.lunacam/`: no run name or `--out` can make a folder
//!   there (run names are plain folder names beside other results), the final renames never
//!   cross a file system, and a `.lunacam/` folder lunacam did not make (no `ABOUT.txt`) is
//!   refused, never touched.
//! * The commit moves the files being replaced into `backup-<command>/`, writes the marker
//!   `committing-<command>`, moves the new files in, writes the manifest and only then
//!   deletes the backup. A failure rolls back; a process killed mid-commit is completed (marker
//!   present) or rolled back (marker absent) by the next lunacam that takes the lock.
//! * Files are removed only if lunacam wrote them: the staging folder's contents, and with
//!   `--force` the files the same command's previous complete run recorded in its manifest
//!   (stale frames of an earlier run are removed, not left beside the new ones). Files of the
//!   user's, also inside `frames/`, are kept.

use anyhow::{bail, Context, Result};
use std::collections::BTreeSet;
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Component, Path, PathBuf};

/// The file an interrupted run leaves in its staging folder, naming the config it ran.
pub const RESUME_FILE: &str = "resume.json";
/// lunacam's bookkeeping folder inside a results folder.
pub const CONTROL_DIR: &str = ".lunacam";
const ABOUT: &str = "ABOUT.txt";
const ABOUT_TEXT: &str = "This folder is lunacam's bookkeeping for the results folder around it:\n\
lock (held by the run writing here), staging-<command>/ (a run in progress, or an interrupted\n\
`lunacam run` to continue with --resume), manifest-<command>.txt (the files lunacam wrote).\n\
It may be deleted when no lunacam run is writing here; an interrupted run is then lost.\n";
const LOCK: &str = "lock";

/// Problems with the output location are bad input (exit 2), detected before any work.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct OutputLocationError(pub String);

/// A results folder in the making.
pub struct OutputDir {
    /// The target as the user gave it (for messages).
    target: PathBuf,
    /// The target with symbolic links resolved.
    root: PathBuf,
    control: PathBuf,
    staging: PathBuf,
    command: String,
    force: bool,
    /// An interrupted or failed run keeps its staging folder (`run --resume`).
    resumable: bool,
    finished: bool,
    /// The target did not exist before this run.
    created_target: bool,
    /// Whether opening the folder completed a commit of this command that a killed lunacam
    /// had left half done (its results are then complete: said in the refusals below).
    completed_commit: bool,
    _lock: File,
}

fn fail(m: String) -> OutputLocationError {
    OutputLocationError(m)
}

impl OutputDir {
    /// Check and lock the target before any work: refuse to replace any of the `files` this
    /// command writes unless `force`, and create the staging folder. `resumable` commands
    /// (`run`) keep their staging folder when interrupted or failing, for `--resume`.
    pub fn prepare(
        target: &Path,
        command: &str,
        force: bool,
        resumable: bool,
        files: &[&str],
    ) -> std::result::Result<OutputDir, OutputLocationError> {
        let mut dir = OutputDir::open(target, command, force, resumable)?;
        if dir.staging.exists() {
            if resumable && dir.staging.join(RESUME_FILE).is_file() && !force {
                return Err(fail(format!(
                    "an interrupted run left partial results in {}: continue it with the same command and --resume, or pass --force to discard them and start afresh",
                    dir.staging.display()
                )));
            }
            // a staging folder of ours that no process holds (the lock is ours): left by a
            // killed run that cannot be continued, or discarded with --force
            std::fs::remove_dir_all(&dir.staging).map_err(|e| {
                fail(format!(
                    "cannot remove the stale partial results {}: {e}",
                    dir.staging.display()
                ))
            })?;
        }
        if !force {
            let existing: Vec<&str> = files
                .iter()
                .copied()
                .filter(|f| dir.root.join(f).symlink_metadata().is_ok())
                .collect();
            if !existing.is_empty() && dir.completed_commit {
                return Err(fail(format!(
                    "the output folder {} holds {}: an earlier `lunacam {command}` was stopped while moving its finished results in, and that move has just been completed (the results are whole); pass --force to compute them again, or choose another folder with --out DIR",
                    target.display(),
                    existing.join(", ")
                )));
            }
            if !existing.is_empty() {
                return Err(fail(format!(
                    "the output folder {} already holds {} from an earlier run; lunacam never overwrites silently: pass --force to replace the files it writes there (others are kept), or choose another folder with --out DIR",
                    target.display(),
                    existing.join(", ")
                )));
            }
        }
        // every existing folder a result is renamed into must be on the staging's file system
        let dev = device(&dir.control);
        for f in files {
            let p = dir.root.join(f);
            if p.is_dir() && device(&p) != dev {
                return Err(fail(format!(
                    "{} is on another file system than {} (a mount point?): lunacam moves its results there by rename; choose another folder with --out DIR",
                    p.display(),
                    dir.root.display()
                )));
            }
        }
        std::fs::create_dir(&dir.staging).map_err(|e| {
            fail(format!(
                "cannot write in {}: {e}; choose a writable folder with --out DIR",
                dir.control.display()
            ))
        })?;
        dir.finished = false;
        Ok(dir)
    }

    /// Reopen the staging folder an interrupted run left in `target`, to continue it.
    pub fn resume(
        target: &Path,
        command: &str,
        force: bool,
    ) -> std::result::Result<OutputDir, OutputLocationError> {
        if !target.is_dir() {
            return Err(fail(format!(
                "--resume: there is no interrupted run to continue in {} (no such folder); run without --resume",
                target.display()
            )));
        }
        let mut dir = OutputDir::open(target, command, force, true)?;
        if !dir.staging.join(RESUME_FILE).is_file() && dir.completed_commit {
            return Err(fail(format!(
                "--resume: the interrupted run in {} had finished computing and was stopped while moving its results in; that move has just been completed, so there is nothing left to continue (its results are whole)",
                target.display()
            )));
        }
        if !dir.staging.join(RESUME_FILE).is_file() {
            return Err(fail(format!(
                "--resume: there is no interrupted run to continue for {} (no {}); run without --resume",
                target.display(),
                dir.staging.join(RESUME_FILE).display()
            )));
        }
        dir.finished = false;
        Ok(dir)
    }

    /// Resolve, create and lock the target; recover an interrupted commit. `finished` is true
    /// until the caller has a staging folder (so dropping it removes nothing).
    fn open(
        target: &Path,
        command: &str,
        force: bool,
        resumable: bool,
    ) -> std::result::Result<OutputDir, OutputLocationError> {
        let (root, created_target) = resolve(target)?;
        let control = root.join(CONTROL_DIR);
        match control.symlink_metadata() {
            Ok(m) if m.is_dir() && control.join(ABOUT).is_file() => {}
            Ok(_) => {
                return Err(fail(format!(
                    "{} exists but was not made by lunacam (no {ABOUT} in it); lunacam keeps its bookkeeping there and touches nothing it did not write: move it away or choose another folder with --out DIR",
                    control.display()
                )))
            }
            Err(_) => {
                std::fs::create_dir(&control)
                    .and_then(|_| std::fs::write(control.join(ABOUT), ABOUT_TEXT))
                    .map_err(|e| {
                        fail(format!(
                            "cannot write in {}: {e}; choose a writable folder with --out DIR",
                            root.display()
                        ))
                    })?;
            }
        }
        let lock = take_lock(&control, target, command)?;
        let mut dir = OutputDir {
            target: target.to_path_buf(),
            staging: control.join(format!("staging-{command}")),
            control,
            root,
            command: command.to_string(),
            force,
            resumable,
            finished: true,
            created_target,
            completed_commit: false,
            _lock: lock,
        };
        dir.recover_commits().map_err(|e| {
            fail(format!(
                "an earlier lunacam was stopped while moving its results into {} and its move cannot be finished: {e:#}",
                target.display()
            ))
        })?;
        Ok(dir)
    }

    /// The output folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Whether files of an earlier run may be replaced (`--force`, or a resumed `--force`).
    pub fn force(&self) -> bool {
        self.force
    }

    /// Allows (or forbids) replacing files of an earlier run.
    pub fn set_force(&mut self, force: bool) {
        self.force = force;
    }

    /// The staging folder (where an interrupted run's frames are kept).
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Path of a file inside the staging folder.
    pub fn staged(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Write a whole file into the staging folder.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let p = self.staged(name);
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        std::fs::write(&p, bytes).with_context(|| format!("writing {}", p.display()))
    }

    /// Write a file into the staging folder under a temporary name and rename it: the file is
    /// whole or absent whenever the process stops.
    pub fn write_atomic(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let tmp = format!("{name}.part");
        self.write(&tmp, bytes)?;
        std::fs::rename(self.staged(&tmp), self.staged(name))
            .with_context(|| format!("renaming {}", self.staged(&tmp).display()))
    }

    /// Remove the half-written `*.part` files an interruption left in the staging folder.
    pub fn remove_partial_files(&self) -> Result<()> {
        for rel in list_files(&self.staging)? {
            if rel.extension().is_some_and(|e| e == "part") {
                std::fs::remove_file(self.staging.join(&rel))?;
            }
        }
        Ok(())
    }

    fn manifest_path(&self) -> PathBuf {
        self.control.join(format!("manifest-{}.txt", self.command))
    }

    fn backup_path(&self) -> PathBuf {
        self.control.join(format!("backup-{}", self.command))
    }

    fn marker_path(&self) -> PathBuf {
        self.control.join(format!("committing-{}", self.command))
    }

    /// The command's summary (`run.json` for `run`): moved in last, after the staging folder
    /// is gone, so that a folder showing it is a finished one.
    fn summary(&self) -> PathBuf {
        PathBuf::from(format!("{}.json", self.command))
    }

    /// Where the summary waits between leaving the staging folder and entering the results.
    fn pending_summary_path(&self) -> PathBuf {
        self.control.join(format!("summary-{}.json", self.command))
    }

    /// The files the same command's last complete run recorded (those still present).
    fn manifest(&self) -> BTreeSet<PathBuf> {
        let text = std::fs::read_to_string(self.manifest_path()).unwrap_or_default();
        text.lines()
            .map(PathBuf::from)
            .filter(|p| is_plain_relative(p) && self.root.join(p).is_file())
            .collect()
    }

    /// Move the finished results into place. Files lunacam did not write are kept; with
    /// --force the files this command wrote in an earlier run (its manifest) are replaced or,
    /// when this run does not write them, removed. Atomic or rolled back.
    pub fn commit(mut self) -> Result<PathBuf> {
        let new: Vec<PathBuf> = list_files(&self.staging)?
            .into_iter()
            .filter(|p| p != Path::new(RESUME_FILE) && p.extension().is_none_or(|e| e != "part"))
            .collect();
        let old = self.manifest();
        // check everything before moving anything
        for p in &new {
            let mut at = self.root.clone();
            let comps: Vec<_> = p.components().collect();
            for (i, c) in comps.iter().enumerate() {
                at.push(c);
                let last = i + 1 == comps.len();
                match at.symlink_metadata() {
                    Err(_) => break,
                    Ok(m) if !last && !m.is_dir() => bail!(
                        "cannot move the results into {}: {} is not a folder; move it away and run again (the new results are kept in {})",
                        self.target.display(),
                        at.display(),
                        self.staging.display()
                    ),
                    Ok(m) if last && !m.is_file() => bail!(
                        "cannot move the results into {}: {} is in the way and is not a file lunacam wrote; move it away and run again (the new results are kept in {})",
                        self.target.display(),
                        at.display(),
                        self.staging.display()
                    ),
                    Ok(_) if last && !self.force && !old.contains(p) => bail!(
                        "{} appeared in {} during the run; pass --force to replace it (the new results are kept in {})",
                        p.display(),
                        self.target.display(),
                        self.staging.display()
                    ),
                    Ok(_) => {}
                }
            }
        }
        let mut displaced: BTreeSet<PathBuf> = new
            .iter()
            .filter(|p| self.root.join(p).is_file())
            .cloned()
            .collect();
        let mut kept_stale = Vec::new();
        for p in &old {
            if self.force {
                displaced.insert(p.clone());
            } else if !displaced.contains(p) {
                kept_stale.push(p.clone());
            }
        }
        let backup = self.backup_path();
        if backup.exists() {
            std::fs::remove_dir_all(&backup)?;
        }
        std::fs::create_dir(&backup).with_context(|| format!("creating {}", backup.display()))?;
        // phase 1: the files being replaced go to the backup
        let mut moved_out = Vec::new();
        for p in &displaced {
            if let Err(e) = move_file(&self.root, &backup, p) {
                let _ = self.roll_back(&moved_out, &[]);
                return Err(e.context(format!(
                    "moving the earlier results out of the way (rolled back; the new results are kept in {})",
                    self.staging.display()
                )));
            }
            moved_out.push(p.clone());
        }
        crate::fault::commit_checkpoint(1);
        // the manifest: the new files, and the stale ones kept (without --force)
        let mut listed: Vec<String> = new.iter().map(|p| p.display().to_string()).collect();
        listed.extend(kept_stale.iter().map(|p| p.display().to_string()));
        listed.sort();
        let listed = listed.join("\n") + "\n";
        // phase 2: the new files go in; past this marker (which lists the manifest) a killed
        // commit is completed by the next lunacam on this folder
        if let Err(e) = std::fs::write(self.marker_path(), &listed) {
            let _ = self.roll_back(&moved_out, &[]);
            return Err(anyhow::Error::from(e).context("writing the commit marker (rolled back)"));
        }
        crate::fault::commit_checkpoint(2);
        let mut moved_in = Vec::new();
        let summary = self.summary();
        let rolled_back = |e: anyhow::Error, this: &Self, moved_in: &[PathBuf]| {
            let _ = this.roll_back(&moved_out, moved_in);
            e.context(format!(
                "moving the new results into {} (rolled back: the earlier results are in place; the new ones are kept in {})",
                this.target.display(),
                this.staging.display()
            ))
        };
        for p in new.iter().filter(|p| **p != summary) {
            if let Err(e) = move_file(&self.staging, &self.root, p) {
                return Err(rolled_back(e, &self, &moved_in));
            }
            moved_in.push(p.clone());
        }
        crate::fault::commit_checkpoint(3);
        // the summary last, and the staging folder (now only the resume state) removed before
        // it: a folder that shows run.json is finished, whenever the process is killed (before
        // the summary is in, the marker has the next lunacam on this folder finish the commit)
        if new.contains(&summary) {
            let pending = self.pending_summary_path();
            if let Err(e) = std::fs::rename(self.staging.join(&summary), &pending) {
                return Err(rolled_back(e.into(), &self, &moved_in));
            }
            crate::fault::commit_checkpoint(4);
            let _ = std::fs::remove_dir_all(&self.staging);
            crate::fault::commit_checkpoint(5);
            if let Err(e) = std::fs::rename(&pending, self.root.join(&summary)) {
                let _ = std::fs::create_dir_all(&self.staging);
                let _ = std::fs::rename(&pending, self.staging.join(&summary));
                return Err(rolled_back(e.into(), &self, &moved_in));
            }
            moved_in.push(summary.clone());
        }
        crate::fault::commit_checkpoint(6);
        let tmp = self.control.join("manifest.part");
        std::fs::write(&tmp, &listed)?;
        std::fs::rename(&tmp, self.manifest_path())?;
        std::fs::remove_file(self.marker_path())?;
        crate::fault::commit_checkpoint(7);
        // past this point the new results are in place: the rest only tidies up
        self.finished = true;
        let _ = std::fs::remove_dir_all(&backup);
        let _ = std::fs::remove_dir_all(&self.staging);
        for p in &displaced {
            if !new.contains(p) {
                remove_empty_parents(&self.root, p);
            }
        }
        if !kept_stale.is_empty() {
            crate::output::term::warn(&format!(
                "note: {} still holds {} file(s) of an earlier `{}` that this one did not write (e.g. {}); they are kept (--force removes them)",
                self.target.display(),
                kept_stale.len(),
                self.command,
                kept_stale[0].display()
            ));
        }
        Ok(self.target.clone())
    }

    /// Undo a failed commit: the new files back into staging, the old ones back into place.
    fn roll_back(&self, moved_out: &[PathBuf], moved_in: &[PathBuf]) -> Result<()> {
        for p in moved_in {
            move_file(&self.root, &self.staging, p)?;
        }
        for p in moved_out {
            move_file(&self.backup_path(), &self.root, p)?;
        }
        let _ = std::fs::remove_file(self.marker_path());
        let _ = std::fs::remove_dir_all(self.backup_path());
        Ok(())
    }

    /// A commit that a killed process left half done (any command's: we hold the lock).
    fn recover_commits(&mut self) -> Result<()> {
        for entry in std::fs::read_dir(&self.control)? {
            let name = entry?.file_name().to_string_lossy().to_string();
            let Some(cmd) = name.strip_prefix("backup-") else {
                continue;
            };
            let backup = self.control.join(&name);
            let staging = self.control.join(format!("staging-{cmd}"));
            let marker = self.control.join(format!("committing-{cmd}"));
            if marker.exists() {
                // the new results were complete: finish moving them in; the marker lists them
                for p in list_files(&staging).unwrap_or_default() {
                    if p != Path::new(RESUME_FILE) && p.extension().is_none_or(|e| e != "part") {
                        move_file(&staging, &self.root, &p)?;
                    }
                }
                // the summary, if it was on its way in (see `commit`)
                let pending = self.control.join(format!("summary-{cmd}.json"));
                if pending.is_file() {
                    std::fs::rename(&pending, self.root.join(format!("{cmd}.json")))?;
                }
                let listed = std::fs::read_to_string(&marker)?;
                std::fs::write(self.control.join(format!("manifest-{cmd}.txt")), listed)?;
                std::fs::remove_file(&marker)?;
                self.completed_commit |= cmd == self.command;
                let _ = std::fs::remove_dir_all(&staging);
            } else {
                // not yet past phase 1: put the earlier results back
                for p in list_files(&backup)? {
                    if self.root.join(&p).symlink_metadata().is_err() {
                        move_file(&backup, &self.root, &p)?;
                    }
                }
            }
            std::fs::remove_dir_all(&backup)?;
        }
        Ok(())
    }

    /// Leave the partial results where they are (an interrupted run) and say where.
    pub fn abandon(mut self) -> PathBuf {
        self.finished = true;
        if !self.resumable {
            self.remove_staging();
        }
        self.staging.clone()
    }

    fn remove_staging(&self) {
        let _ = std::fs::remove_dir_all(&self.staging);
        if self.created_target {
            // nothing of the user's can be in a folder this run created and left empty
            let _ = std::fs::remove_file(self.control.join(ABOUT));
            let _ = std::fs::remove_file(self.control.join(LOCK));
            let _ = std::fs::remove_dir(&self.control);
            let _ = std::fs::remove_dir(&self.root);
        }
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.finished {
            return;
        }
        // an error before completion: a resumable run keeps what it computed (the error
        // message says so); any other command's staging folder holds only lunacam's files
        if !(self.resumable && self.staging.join(RESUME_FILE).is_file()) {
            self.remove_staging();
        }
    }
}

/// The target with symbolic links resolved, created if absent; and whether it was created.
fn resolve(target: &Path) -> std::result::Result<(PathBuf, bool), OutputLocationError> {
    if target.as_os_str().is_empty() {
        return Err(fail(
            "the output location is empty; give a folder with --out DIR".into(),
        ));
    }
    if let Ok(m) = target.symlink_metadata() {
        if m.file_type().is_symlink() && !target.exists() {
            let to = std::fs::read_link(target).unwrap_or_default();
            return Err(fail(format!(
                "the output location {} is a symbolic link to {}, which does not exist; create that folder or choose another with --out DIR",
                target.display(),
                to.display()
            )));
        }
    }
    if target.exists() && !target.is_dir() {
        return Err(fail(format!(
            "the output location {} exists and is not a folder; choose another with --out DIR",
            target.display()
        )));
    }
    let created = !target.exists();
    if created {
        std::fs::create_dir_all(target).map_err(|e| {
            fail(format!(
                "cannot create the output folder {}: {e}; choose a writable location with --out DIR",
                target.display()
            ))
        })?;
    }
    let root = target.canonicalize().map_err(|e| {
        fail(format!(
            "cannot resolve the output folder {}: {e}",
            target.display()
        ))
    })?;
    if root
        .parent()
        .and_then(|p| p.file_name())
        .is_some_and(|n| n == CONTROL_DIR)
    {
        if created {
            let _ = std::fs::remove_dir(&root);
        }
        return Err(fail(format!(
            "the output location {} is inside a `{CONTROL_DIR}` folder, lunacam's bookkeeping of another results folder; choose another with --out DIR",
            target.display()
        )));
    }
    Ok((root, created))
}

/// Take the folder's lock, or say which process holds it.
fn take_lock(
    control: &Path,
    target: &Path,
    command: &str,
) -> std::result::Result<File, OutputLocationError> {
    let path = control.join(LOCK);
    let cannot = |e: std::io::Error| {
        fail(format!(
            "cannot write in {}: {e}; choose a writable folder with --out DIR",
            control.display()
        ))
    };
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(cannot)?;
    match <File as fs4::FileExt>::try_lock(&file) {
        Ok(()) => {}
        Err(fs4::TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            let holder = holder.trim();
            let who = if holder.is_empty() {
                "another lunacam process".to_string()
            } else {
                format!("another lunacam process ({holder})")
            };
            return Err(fail(format!(
                "{who} is writing to {} right now; wait for it to finish or stop it, or choose another folder with --out DIR",
                target.display()
            )));
        }
        Err(fs4::TryLockError::Error(e)) => {
            return Err(fail(format!(
                "cannot lock the output folder ({}): {e}",
                path.display()
            )))
        }
    }
    // the lock file may have been removed (and made anew by another run) between our open
    // and our lock: then the lock we hold guards nothing
    if !same_file(&file, &path) {
        return Err(fail(format!(
            "another lunacam process changed {} while this one was taking its lock; run again",
            target.display()
        )));
    }
    file.set_len(0).map_err(cannot)?;
    writeln!(file, "pid {}, lunacam {command}", std::process::id()).map_err(cannot)?;
    Ok(file)
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.is_file()
}

#[cfg(unix)]
fn device(p: &Path) -> Option<u64> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(p).ok().map(|m| m.dev())
}

#[cfg(not(unix))]
fn device(_: &Path) -> Option<u64> {
    None
}

/// A relative path with only normal components (a manifest line lunacam could have written).
fn is_plain_relative(p: &Path) -> bool {
    !p.as_os_str().is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)))
}

/// Every file under `dir`, as paths relative to it, sorted.
fn list_files(dir: &Path) -> Result<Vec<PathBuf>> {
    fn walk(base: &Path, rel: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
        let here = base.join(rel);
        for entry in
            std::fs::read_dir(&here).with_context(|| format!("reading {}", here.display()))?
        {
            let entry = entry?;
            let r = rel.join(entry.file_name());
            if entry.file_type()?.is_dir() {
                walk(base, &r, out)?;
            } else {
                out.push(r);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    if dir.is_dir() {
        walk(dir, Path::new(""), &mut out)?;
    }
    out.sort();
    Ok(out)
}

/// Rename `from/rel` to `to/rel`, creating the folders on the way.
fn move_file(from: &Path, to: &Path, rel: &Path) -> Result<()> {
    let dest = to.join(rel);
    if let Some(d) = dest.parent() {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    std::fs::rename(from.join(rel), &dest)
        .with_context(|| format!("moving {} to {}", from.join(rel).display(), dest.display()))
}

/// Remove the folders of `rel` under `root` that are left empty (never a non-empty one).
fn remove_empty_parents(root: &Path, rel: &Path) {
    let mut p = rel.parent();
    while let Some(d) = p {
        if d.as_os_str().is_empty() || std::fs::remove_dir(root.join(d)).is_err() {
            break;
        }
        p = d.parent();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A results folder with lunacam's bookkeeping folder and `files` (path, content).
    fn folder(files: &[(&str, &str)]) -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        let control = d.path().join(CONTROL_DIR);
        std::fs::create_dir(&control).unwrap();
        std::fs::write(control.join(ABOUT), ABOUT_TEXT).unwrap();
        for (p, text) in files {
            let p = d.path().join(p);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        }
        d
    }

    fn read(d: &tempfile::TempDir, p: &str) -> String {
        std::fs::read_to_string(d.path().join(p)).unwrap_or_else(|e| format!("({e})"))
    }

    #[test]
    fn a_commit_killed_before_its_marker_is_rolled_back_by_the_next_run() {
        // killed in phase 1: the old curve is in the backup, the new one still staged
        let d = folder(&[
            (".lunacam/backup-run/curve.csv", "old"),
            (".lunacam/staging-run/curve.csv", "new"),
            ("mine.txt", "mine"),
        ]);
        let dir = OutputDir::open(d.path(), "run", false, true).unwrap();
        assert_eq!(read(&d, "curve.csv"), "old");
        assert_eq!(read(&d, "mine.txt"), "mine");
        assert!(!d.path().join(".lunacam/backup-run").exists());
        drop(dir);
    }

    #[test]
    fn a_commit_killed_after_its_marker_is_completed_by_the_next_run() {
        // killed in phase 2: curve.csv already moved in, run.json still staged
        let d = folder(&[
            (".lunacam/backup-run/curve.csv", "old"),
            (".lunacam/committing-run", "curve.csv\nrun.json\n"),
            (".lunacam/staging-run/run.json", "new"),
            (".lunacam/staging-run/resume.json", "{}"),
            ("curve.csv", "new"),
        ]);
        let dir = OutputDir::open(d.path(), "compare", false, false).unwrap();
        assert_eq!(read(&d, "curve.csv"), "new");
        assert_eq!(read(&d, "run.json"), "new");
        assert!(!d.path().join("resume.json").exists());
        assert_eq!(
            read(&d, ".lunacam/manifest-run.txt"),
            "curve.csv\nrun.json\n"
        );
        for gone in ["backup-run", "staging-run", "committing-run"] {
            assert!(!d.path().join(CONTROL_DIR).join(gone).exists(), "{gone}");
        }
        drop(dir);
    }

    #[test]
    fn a_commit_killed_with_its_summary_on_the_way_in_is_completed_by_the_next_run() {
        // killed between the staging folder's removal and the summary's last move
        let d = folder(&[
            (".lunacam/backup-run/curve.csv", "old"),
            (".lunacam/committing-run", "curve.csv\nrun.json\n"),
            (".lunacam/summary-run.json", "new"),
            ("curve.csv", "new"),
        ]);
        let dir = OutputDir::open(d.path(), "demo", false, false).unwrap();
        assert_eq!(read(&d, "run.json"), "new");
        assert_eq!(read(&d, "curve.csv"), "new");
        for gone in ["backup-run", "committing-run", "summary-run.json"] {
            assert!(!d.path().join(CONTROL_DIR).join(gone).exists(), "{gone}");
        }
        drop(dir);
    }

    #[test]
    fn a_finished_commit_shows_its_summary_only_without_a_staging_folder() {
        // the order of `commit`: whoever sees run.json sees no staging folder (a run killed
        // just after it would otherwise look interrupted: `--resume` asked for a finished run)
        let d = folder(&[]);
        let mut dir = OutputDir::open(d.path(), "run", false, true).unwrap();
        std::fs::create_dir_all(&dir.staging).unwrap();
        std::fs::write(dir.staging.join("curve.csv"), "c").unwrap();
        std::fs::write(dir.staging.join("run.json"), "r").unwrap();
        std::fs::write(dir.staging.join(RESUME_FILE), "{}").unwrap();
        dir.force = false;
        dir.commit().unwrap();
        assert_eq!(read(&d, "run.json"), "r");
        assert!(!d.path().join(CONTROL_DIR).join("staging-run").exists());
        assert!(!d.path().join(CONTROL_DIR).join("summary-run.json").exists());
    }

    #[test]
    fn a_held_lock_names_its_holder_and_a_foreign_control_folder_is_refused() {
        let d = folder(&[]);
        let first = OutputDir::open(d.path(), "run", false, true).unwrap();
        let err = OutputDir::open(d.path(), "demo", false, false)
            .err()
            .unwrap()
            .0;
        assert!(
            err.contains(&format!("pid {}, lunacam run", std::process::id())),
            "{err}"
        );
        drop(first);
        assert!(OutputDir::open(d.path(), "demo", false, false).is_ok());
        let foreign = tempfile::tempdir().unwrap();
        std::fs::create_dir(foreign.path().join(CONTROL_DIR)).unwrap();
        let err = OutputDir::open(foreign.path(), "run", false, true)
            .err()
            .unwrap()
            .0;
        assert!(err.contains("not made by lunacam"), "{err}");
    }
}
