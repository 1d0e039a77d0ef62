//! Helpers shared by the integration tests: the binary, the shipped configs, a config
//! builder that edits TOML by key (never by string replacement or line number), and CSV
//! reading.
#![allow(dead_code)] // each test crate uses a different subset

use assert_cmd::Command;
use std::path::{Path, PathBuf};

/// The crate's root folder.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A shipped config, by file stem: `config("lecture")` → configs/lecture.toml.
pub fn config(name: &str) -> PathBuf {
    root().join("configs").join(format!("{name}.toml"))
}

/// The lunacam binary, ready for arguments.
pub fn lunacam() -> Command {
    Command::cargo_bin("lunacam").unwrap()
}

/// `lunacam run CONFIG --out OUT --quiet` with `extra` arguments; panics unless it exits 0.
pub fn run(cfg: &Path, out: &Path, extra: &[&str]) {
    let o = lunacam()
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "lunacam run {}: {:?}\n{}",
        cfg.display(),
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A config built from a shipped one by setting and removing keys with `toml_edit`, so that
/// comments and layout survive and a test names keys, not lines or substrings.
#[derive(Clone)]
pub struct ConfigBuilder {
    doc: toml_edit::DocumentMut,
}

impl ConfigBuilder {
    /// Start from configs/<name>.toml.
    pub fn from_shipped(name: &str) -> Self {
        let text = std::fs::read_to_string(config(name)).unwrap();
        ConfigBuilder {
            doc: text.parse().unwrap(),
        }
    }

    /// Set the dotted `key` (e.g. "frames.count") to a TOML value written as text
    /// (`"400"`, `"\"log\""`, `"[101, 101]"`); the table is created if missing.
    pub fn set(mut self, key: &str, value: &str) -> Self {
        let (table, name) = self.table_mut(key);
        let v: toml_edit::Value = value
            .parse()
            .unwrap_or_else(|e| panic!("{key} = {value}: {e}"));
        table.insert(name, toml_edit::Item::Value(v));
        self
    }

    /// Remove the dotted `key` (a key or a whole table); panics if it is not there.
    pub fn remove(mut self, key: &str) -> Self {
        let (table, name) = self.table_mut(key);
        assert!(table.remove(name).is_some(), "no key {key} to remove");
        self
    }

    fn table_mut<'a>(&'a mut self, key: &'a str) -> (&'a mut toml_edit::Table, &'a str) {
        let mut parts: Vec<&str> = key.split('.').collect();
        let name = parts.pop().unwrap();
        let mut t = self.doc.as_table_mut();
        for p in parts {
            t = t
                .entry(p)
                .or_insert(toml_edit::table())
                .as_table_mut()
                .unwrap_or_else(|| panic!("{p} is not a table"));
        }
        (t, name)
    }

    /// The config's text.
    pub fn text(&self) -> String {
        self.doc.to_string()
    }

    /// The 1-based line on which the dotted `key` is set in [`Self::text`].
    pub fn line_of(&self, key: &str) -> usize {
        let mut parts: Vec<&str> = key.split('.').collect();
        let name = parts.pop().unwrap();
        let header = format!("[{}]", parts.join("."));
        let mut in_table = parts.is_empty();
        for (i, line) in self.text().lines().enumerate() {
            let l = line.trim();
            if l.starts_with('[') {
                in_table = l == header;
            } else if in_table
                && l.split('=').next().map(str::trim) == Some(name)
                && l.contains('=')
            {
                return i + 1;
            }
        }
        panic!("{key} is not set in the config");
    }

    /// Write the config as `dir/file_name` and return its path.
    pub fn write(&self, dir: &Path, file_name: &str) -> PathBuf {
        let p = dir.join(file_name);
        std::fs::write(&p, self.text()).unwrap();
        p
    }
}

/// A CSV file as its header and rows of cells.
pub fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// The numeric column `name` of a CSV read by [`read_csv`].
pub fn column(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}
