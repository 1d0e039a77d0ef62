//! Single files written whole or not at all: the bytes go to a temporary file beside the
//! target, are flushed to disk, and appear under the target's name in one step. Without
//! `force` an existing file is never replaced (the final step is a hard link, which fails if
//! the name exists, rather than a rename, which would replace it).

use super::OutputLocationError;
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` whole or not at all; refuse to replace an existing file unless
/// `force`.
pub fn write_whole(path: &Path, bytes: &[u8], force: bool) -> Result<(), OutputLocationError> {
    let fail = |what: String| OutputLocationError(what);
    if path.is_dir() {
        return Err(fail(format!(
            "{} is a directory; name a file",
            path.display()
        )));
    }
    if path.exists() && !force {
        return Err(fail(format!(
            "{} exists; lunacam never overwrites silently: pass --force to replace it, or name another file",
            path.display()
        )));
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".lunacam-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| fail(format!("cannot write in {}: {e}", dir.display())))?;
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(|e| fail(format!("writing {}: {e}", path.display())))?;
    let result = if force {
        tmp.persist(path).map(|_| ()).map_err(|e| e.error)
    } else {
        tmp.persist_noclobber(path).map(|_| ()).map_err(|e| e.error)
    };
    result.map_err(|e| fail(format!("writing {}: {e}", path.display())))
}
