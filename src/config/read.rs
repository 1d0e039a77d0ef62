//! Reading a configuration file: only a regular file, refused at once otherwise (a FIFO, a
//! device such as /dev/zero, a directory), and read up to a cap counted in bytes actually
//! read (a size the file system reports, 0 for /proc files and devices, is not trusted).

use crate::error::ConfigError;
use std::io::Read;
use std::path::Path;

/// Largest config file read.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The text of the configuration file at `path`.
pub fn read_config(path: &Path) -> Result<String, ConfigError> {
    let fail = |message: String| ConfigError {
        file: path.to_path_buf(),
        line: None,
        key: String::new(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| {
        fail(format!(
            "cannot read the configuration file ({e}); give the path of a TOML file such as configs/lecture.toml"
        ))
    })?;
    let not_regular = |ft: std::fs::FileType| {
        fail(format!(
            "this is {}, not a configuration file; give a TOML file such as configs/lecture.toml",
            describe(ft)
        ))
    };
    if !meta.is_file() {
        return Err(not_regular(meta.file_type()));
    }
    if meta.len() > MAX_CONFIG_BYTES {
        return Err(fail(format!(
            "the file is {} bytes; a lunacam configuration is a small TOML file (at most {MAX_CONFIG_BYTES} bytes)",
            meta.len()
        )));
    }
    // opened without blocking (a FIFO swapped in after the check must not hang the open),
    // then checked again on the open handle
    let mut open = std::fs::OpenOptions::new();
    open.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        open.custom_flags(libc::O_NONBLOCK);
    }
    let file = open
        .open(path)
        .map_err(|e| fail(format!("cannot read the file: {e}")))?;
    let meta = file
        .metadata()
        .map_err(|e| fail(format!("cannot read the file: {e}")))?;
    if !meta.is_file() {
        return Err(not_regular(meta.file_type()));
    }
    let mut bytes = Vec::new();
    file.take(MAX_CONFIG_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > MAX_CONFIG_BYTES {
        return Err(fail(format!(
            "the file holds more than {MAX_CONFIG_BYTES} bytes (though it reported {} bytes); a lunacam configuration is a small TOML file (at most {MAX_CONFIG_BYTES} bytes)",
            meta.len()
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "the file is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

fn describe(ft: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if ft.is_char_device() || ft.is_block_device() {
            return "a device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    if ft.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}
