//! The docs stay true: the deterministic figures of the measured tables in docs/ (frame
//! counts, radiance evaluations, pixel counts) are what the code produces now, and every
//! Markdown table renders (no blank line inside one).
//!
//! The measured tables are found by their HTML comment markers (`<!-- lunacam:bench -->`,
//! `<!-- lunacam:bench-frames -->`) and their columns by header name, so a change to the
//! integrators only has to regenerate the table under the marker (the command is named
//! above it) for this test to pass again. Timings are not compared: they are measurements.

use lunacam::commands::bench;
use lunacam::config::parse_plan;
use std::path::Path;

mod common;
use common::root;

/// The table under `marker` in `doc`: its header cells and its rows of cells.
fn marked_table(doc: &str, marker: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(root().join(doc)).unwrap();
    let tag = format!("<!-- {marker} -->");
    let at = text
        .find(&tag)
        .unwrap_or_else(|| panic!("{doc} has no {tag} marker above its table"));
    let cells = |l: &str| -> Vec<String> {
        l.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect()
    };
    let mut lines = text[at + tag.len()..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'));
    let header = cells(lines.next().expect("a table under the marker"));
    let rows = lines.skip(1).map(cells).collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name:?} in {header:?}"))
}

#[test]
fn the_sequence_benchmark_table_states_the_evaluations_the_code_spends() {
    let (header, rows) = marked_table("docs/performance.md", "lunacam:bench");
    let (scene, frames, evals) = (
        col(&header, "scene"),
        col(&header, "frames"),
        col(&header, "radiance evaluations/frame"),
    );
    let cases = bench::cases();
    assert!(!rows.is_empty());
    let mut checked = std::collections::BTreeMap::new();
    for row in &rows {
        let case = cases
            .iter()
            .find(|c| c.name == row[scene])
            .unwrap_or_else(|| panic!("{:?} is not a benchmark scene", row[scene]));
        let want = checked.entry(case.name).or_insert_with(|| {
            let plan = parse_plan(&case.toml, Path::new("<bench>")).unwrap();
            let stats = lunacam::pipeline::sequence::run_frames::<
                lunacam::trajectory::TrajectoryError,
            >(&plan, &Default::default(), |_| Ok(()))
            .unwrap();
            (
                plan.frames.count.to_string(),
                format!("{:.0}", stats.evaluations as f64 / plan.frames.count as f64),
            )
        });
        assert_eq!(
            (&row[frames], &row[evals]),
            (&want.0, &want.1),
            "docs/performance.md, {}: regenerate the table with `lunacam bench --export-markdown FILE`",
            row[scene]
        );
    }
}

#[test]
fn the_frame_benchmark_table_states_the_pixel_counts_the_code_produces() {
    let (header, rows) = marked_table("docs/performance.md", "lunacam:bench-frames");
    let (scene, pixels, threads) = (
        col(&header, "scene"),
        col(&header, "pixels"),
        col(&header, "threads"),
    );
    let (quad, smooth, evals) = (
        col(&header, "quadrature pixels (share)"),
        col(&header, "smooth-rule pixels"),
        col(&header, "radiance evaluations/frame"),
    );
    let cases = bench::frame_cases();
    let mut compared = 0;
    for row in &rows {
        let n: u32 = row[pixels].trim_end_matches('²').parse().unwrap();
        // the small frames are cheap to render here; the counts of the larger ones follow the
        // same code
        if n > 201 || row[threads] != "1" {
            continue;
        }
        let case = cases
            .iter()
            .find(|c| c.name == row[scene])
            .unwrap_or_else(|| panic!("{:?} is not a frame benchmark scene", row[scene]));
        let (plan, d) = bench::frame_plan(case, n);
        let s = lunacam::pipeline::render::FrameRenderer::new(&plan)
            .frame(d)
            .stats;
        let px = s.pixels as f64;
        let want = (
            format!(
                "{} ({:.2}%)",
                s.quadrature,
                100.0 * s.quadrature as f64 / px
            ),
            s.smooth_rule.to_string(),
            format!("{:.3e}", s.evaluations as f64),
        );
        assert_eq!(
            (&row[quad], &row[smooth], &row[evals]),
            (&want.0, &want.1, &want.2),
            "docs/performance.md, {} at {n}²: regenerate the table with `lunacam bench --frames --export-markdown FILE`",
            row[scene]
        );
        compared += 1;
    }
    assert!(compared >= 5, "only {compared} rows compared");
}

#[test]
fn every_markdown_table_in_the_docs_renders() {
    // a table row after a blank line starts a new table without a header: it renders as text
    let mut broken = Vec::new();
    let mut docs: Vec<_> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.push(root().join("README.md"));
    for p in docs {
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let mut in_code = false;
        for i in 0..lines.len() {
            if lines[i].starts_with("```") {
                in_code = !in_code;
            }
            let row = |l: &str| l.starts_with('|');
            let starts_table = row(lines[i]) && (i == 0 || !row(lines[i - 1])) && !in_code;
            if starts_table {
                let sep = lines
                    .get(i + 1)
                    .is_some_and(|l| l.starts_with('|') && l.chars().all(|c| "|-: ".contains(c)));
                if !sep {
                    broken.push(format!("{}:{}", p.display(), i + 1));
                }
            }
        }
    }
    assert!(
        broken.is_empty(),
        "tables without a header row (a blank line inside a table?): {broken:?}"
    );
}
