//! `lunacam init`: write a commented starting config from one of the shipped configs, so a
//! new user needs no checkout of the repository.

use crate::output::file::write_whole;
use anyhow::Result;
use std::path::PathBuf;

/// The templates: every config shipped in configs/, embedded at build time (a test checks
/// that this list and the folder agree).
pub const TEMPLATES: [(&str, &str); 8] = [
    ("lecture", include_str!("../../configs/lecture.toml")),
    (
        "full-moon-lambert",
        include_str!("../../configs/full-moon-lambert.toml"),
    ),
    ("half-moon", include_str!("../../configs/half-moon.toml")),
    (
        "full-moon-from-earth",
        include_str!("../../configs/full-moon-from-earth.toml"),
    ),
    (
        "ascent-escape",
        include_str!("../../configs/ascent-escape.toml"),
    ),
    (
        "sunlit-frames",
        include_str!("../../configs/sunlit-frames.toml"),
    ),
    (
        "lander-camera",
        include_str!("../../configs/lander-camera.toml"),
    ),
    (
        "lander-camera-auto",
        include_str!("../../configs/lander-camera-auto.toml"),
    ),
];

/// The text of the template `name`.
pub fn template(name: &str) -> Option<&'static str> {
    TEMPLATES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The first sentence of a template's opening comment: what it shows.
pub fn summary(text: &str) -> String {
    let comment: Vec<&str> = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim())
        .collect();
    let joined = comment.join(" ");
    match joined.find(". ") {
        Some(i) => joined[..=i].to_string(),
        None => joined,
    }
}

/// Write a commented starting config (a copy of a shipped one).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Where to write the config
    #[arg(default_value = "lunacam.toml")]
    pub path: PathBuf,
    /// Which shipped config to start from (see --list)
    #[arg(long, default_value = "lecture",
          value_parser = clap::builder::PossibleValuesParser::new(TEMPLATES.map(|(n, _)| n)))]
    pub template: String,
    /// List the templates and what each shows, and write nothing
    #[arg(long)]
    pub list: bool,
    /// Replace an existing file
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
}

/// Run the command; the exit code on success (0).
pub fn execute(args: Args) -> Result<i32> {
    if args.list {
        let list: String = TEMPLATES
            .iter()
            .map(|(name, text)| format!("{name:<22} {}\n", summary(text)))
            .collect();
        crate::output::term::print(&list)?;
        return Ok(0);
    }
    let text = template(&args.template).expect("clap allows only known templates");
    write_whole(&args.path, text.as_bytes(), args.force)?;
    if !args.quiet {
        crate::output::term::print(&format!(
            "wrote {} (template {}): run it with `lunacam run {}`\n",
            args.path.display(),
            args.template,
            args.path.display()
        ))?;
    }
    Ok(0)
}
