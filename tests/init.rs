//! `lunacam init` writes every shipped config as a template, lists them, and never overwrites
//! a file without --force.

mod common;
use common::lunacam;

#[test]
fn every_shipped_config_is_a_template_and_writes_a_config_that_checks() {
    let mut shipped: Vec<String> = std::fs::read_dir(common::root().join("configs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().to_string())
        .collect();
    shipped.sort();
    let mut templates: Vec<String> = lunacam::commands::init::TEMPLATES
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    templates.sort();
    assert_eq!(shipped, templates, "configs/ and the init templates agree");
    let list = lunacam().args(["init", "--list"]).output().unwrap();
    let list = String::from_utf8(list.stdout).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for name in &templates {
        assert!(list.contains(name.as_str()), "{name} listed: {list}");
        let p = dir.path().join(format!("{name}.toml"));
        lunacam()
            .args(["init", "--template", name, p.to_str().unwrap(), "-q"])
            .assert()
            .code(0);
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            std::fs::read_to_string(common::config(name)).unwrap()
        );
    }
    // one of them, run from outside the repository
    lunacam()
        .current_dir(dir.path())
        .args(["check", "lecture.toml", "-q"])
        .assert()
        .code(0);
}

#[test]
fn init_never_replaces_a_file_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mine.toml");
    std::fs::write(&p, "my notes").unwrap();
    let o = lunacam()
        .args(["init", p.to_str().unwrap()])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&o.get_output().stderr).to_string();
    assert!(
        err.contains("--force") && err.contains("mine.toml"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "my notes");
    lunacam()
        .args(["init", p.to_str().unwrap(), "--force", "-q"])
        .assert()
        .code(0);
    assert!(std::fs::read_to_string(&p)
        .unwrap()
        .contains("name = \"lecture\""));
    // nothing but the file is left in the folder
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn demo_without_a_config_uses_the_built_in_lecture_scene_from_any_folder() {
    let dir = tempfile::tempdir().unwrap();
    lunacam()
        .current_dir(dir.path())
        .args(["demo"])
        .assert()
        .code(0);
    for f in ["demo.gif", "figure8.png", "figure8.svg"] {
        assert!(dir.path().join("outputs/lecture").join(f).is_file(), "{f}");
    }
}
