//! Helpers shared by the integration tests: the binary (one-shot, expected exit codes, and
//! interrupted by SIGTERM), the shipped configs, a config builder that edits TOML by key
//! (never by string replacement or line number), and CSV and JSON reading.
#![allow(dead_code)] // each test crate uses a different subset

use assert_cmd::Command;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

/// The crate's root folder.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A shipped config, by file stem: `config("lecture")` → configs/lecture.toml.
pub fn config(name: &str) -> PathBuf {
    root().join("configs").join(format!("{name}.toml"))
}

/// Every shipped config, configs/*.toml, sorted by file name.
pub fn shipped_configs() -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(root().join("configs"))
        .expect("configs/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// The lunacam binary, ready for arguments.
pub fn lunacam() -> Command {
    Command::cargo_bin("lunacam").unwrap()
}

/// `lunacam run CONFIG --out OUT --quiet`, ready for more arguments or an environment.
pub fn run_command(cfg: &Path, out: &Path) -> Command {
    let mut c = lunacam();
    c.args([
        "run",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    c
}

/// `lunacam run CONFIG --out OUT --quiet` with `extra` arguments; panics unless it exits 0.
pub fn run(cfg: &Path, out: &Path, extra: &[&str]) {
    expect_exit(run_command(cfg, out).args(extra), 0);
}

/// [`run`] with `RAYON_NUM_THREADS` set to `threads`.
pub fn run_on_threads(cfg: &Path, out: &Path, threads: &str) {
    expect_exit(run_command(cfg, out).env("RAYON_NUM_THREADS", threads), 0);
}

/// Run `cmd` to its end; panics (showing stdout and stderr) unless it exits with `code`.
/// Returns (stdout, stderr).
pub fn expect_exit(cmd: &mut Command, code: i32) -> (String, String) {
    let o = cmd.output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert_eq!(
        o.status.code(),
        Some(code),
        "{cmd:?}\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );
    (stdout, stderr)
}

/// Start `lunacam ARGS`, send SIGTERM after `after`, and return (exit code, stderr, seconds
/// from the signal to the exit). Panics if the run has not stopped 60 s after the signal.
pub fn interrupt(args: &[&str], after: Duration) -> (Option<i32>, String, f64) {
    interrupt_env(args, after, &[])
}

/// [`interrupt`] with environment variables `envs` set for the run.
pub fn interrupt_env(
    args: &[&str],
    after: Duration,
    envs: &[(&str, &str)],
) -> (Option<i32>, String, f64) {
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("lunacam"))
        .args(args)
        .envs(envs.iter().copied())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let sent = Instant::now();
    std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    // hang guard only: the run must stop by itself at its next chunk of frames
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if sent.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("the run did not stop after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let waited = sent.elapsed().as_secs_f64();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        waited,
    )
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

    /// Every dotted key set to a value (not a table), in document order: `name`,
    /// `body.radius_m`, … (arrays count as values).
    pub fn keys(&self) -> Vec<String> {
        fn walk(t: &toml_edit::Table, prefix: &str, out: &mut Vec<String>) {
            for (k, item) in t.iter() {
                let key = format!("{prefix}{k}");
                match item {
                    toml_edit::Item::Table(sub) => walk(sub, &format!("{key}."), out),
                    toml_edit::Item::None => {}
                    _ => out.push(key),
                }
            }
        }
        let mut out = Vec::new();
        walk(self.doc.as_table(), "", &mut out);
        out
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

/// A CSV file as its header and rows of cells (read with the csv crate: quoted cells may
/// hold commas).
pub fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn column_index(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// The numeric column `name` of a CSV read by [`read_csv`].
pub fn column(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let i = column_index(header, name);
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}

/// The numeric cell in column `name` of one `row` of a CSV read by [`read_csv`].
pub fn cell(header: &[String], row: &[String], name: &str) -> f64 {
    row[column_index(header, name)].parse().unwrap()
}

/// A JSON file (run.json, compare.json) as a value.
pub fn read_json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap()
}
