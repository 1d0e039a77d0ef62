//! The command line follows clap's conventions and its documentation is complete: every
//! option and positional has help text, the README's command table lists every option of
//! every command (read from clap's own definition, so a new option without a README entry
//! fails here), errors start with clap's lowercase `error:`, and a mistyped subcommand gets
//! clap's suggestion.

use clap::CommandFactory;
use lunacam::cli::Cli;

mod common;
use common::{lunacam, root};

/// The arguments a user types: everything but clap's own `--help` / `--version`.
fn user_args(cmd: &clap::Command) -> Vec<&clap::Arg> {
    cmd.get_arguments()
        .filter(|a| !matches!(a.get_id().as_str(), "help" | "version"))
        .collect()
}

/// How an argument is written on the command line: `--long` or the positional's VALUE.
fn spelling(a: &clap::Arg) -> String {
    match a.get_long() {
        Some(l) => format!("--{l}"),
        None => a
            .get_value_names()
            .and_then(|v| v.first().map(|s| s.to_string()))
            .unwrap_or_else(|| a.get_id().as_str().to_uppercase()),
    }
}

#[test]
fn every_option_and_positional_has_help_text() {
    let cli = Cli::command();
    let mut missing = Vec::new();
    for sub in cli.get_subcommands() {
        if sub
            .get_about()
            .is_none_or(|s| s.to_string().trim().is_empty())
        {
            missing.push(format!("{} (the command)", sub.get_name()));
        }
        for a in user_args(sub) {
            if a.get_help().is_none_or(|s| s.to_string().trim().is_empty()) {
                missing.push(format!("{} {}", sub.get_name(), spelling(a)));
            }
        }
    }
    assert!(missing.is_empty(), "no help text: {missing:?}");
}

#[test]
fn the_readme_command_table_lists_every_option_of_every_command() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let cli = Cli::command();
    let mut missing = Vec::new();
    for sub in cli.get_subcommands() {
        let name = sub.get_name();
        let prefix = format!("| `lunacam {name}");
        let Some(row) = readme
            .lines()
            .find(|l| l.starts_with(&prefix) && l[prefix.len()..].starts_with(['`', ' ']))
        else {
            missing.push(format!("{name}: no row starting with {prefix}"));
            continue;
        };
        for a in user_args(sub) {
            let s = spelling(a);
            if !["`", " ", "["]
                .iter()
                .any(|p| row.contains(&format!("{p}{s}")))
            {
                missing.push(format!("{name} {s}"));
            }
            if let Some(short) = a.get_short() {
                if !row.contains(&format!("-{short}")) {
                    missing.push(format!("{name} -{short}"));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "README.md's command table misses: {missing:?}"
    );
}

#[test]
fn a_mistyped_subcommand_gets_clap_suggestion_and_exit_two() {
    let out = lunacam().arg("convergance").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: "), "{err}");
    assert!(
        err.contains("similar subcommand exists: 'convergence'"),
        "{err}"
    );
}

#[test]
fn lunacam_errors_start_with_lowercase_error_as_clap_does() {
    let out = lunacam()
        .args(["check", "/nonexistent/lunacam.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: "), "{err}");
}

#[test]
fn quiet_is_accepted_by_every_command() {
    let cli = Cli::command();
    let without: Vec<&str> = cli
        .get_subcommands()
        .filter(|s| !s.get_arguments().any(|a| a.get_id() == "quiet"))
        .map(|s| s.get_name())
        .collect();
    assert!(without.is_empty(), "no -q/--quiet: {without:?}");
}

#[test]
fn bench_refuses_an_export_path_it_cannot_write_before_timing_anything() {
    // hyperfine's convention: output paths are validated before any work starts
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-folder/bench.json");
    let t0 = std::time::Instant::now();
    let out = lunacam()
        .args(["bench", "--export-json", missing.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: ") && err.contains("does not exist"),
        "{err}"
    );
    let existing = dir.path().join("bench.md");
    std::fs::write(&existing, "mine").unwrap();
    let out = lunacam()
        .args(["bench", "--export-markdown", existing.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&existing).unwrap(), "mine");
    // refused at once: the benchmark scenes take seconds
    assert!(t0.elapsed().as_secs_f64() < 5.0);
}

#[test]
fn the_summary_says_in_words_when_a_boundary_is_not_crossed_and_keeps_ratios_readable() {
    // Regression: full-moon-from-earth stays on the plateau, and the summary read "ends at not
    // reached by the frames"; half-moon's plateau rises 10⁶× and its note read "ratio
    // 3531793.8201".
    for name in ["full-moon-from-earth", "half-moon"] {
        let out = lunacam()
            .args(["check", common::config(name).to_str().unwrap()])
            .output()
            .unwrap();
        let s = String::from_utf8_lossy(&out.stdout);
        assert!(!s.contains("at not reached"), "{name}: {s}");
        for line in s.lines().filter(|l| l.contains("last/first")) {
            let ratio = line.split("last/first ").nth(1).unwrap();
            let number = ratio.split(')').next().unwrap();
            let integer_digits = number.split(['.', 'e']).next().unwrap().len();
            assert!(integer_digits <= 2, "{name}: {line}");
        }
    }
    let out = lunacam()
        .args([
            "check",
            common::config("full-moon-from-earth").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("it lasts past the last frame"));
}
