//! Geometry in data and pixel space: clipping segments and polylines to the plot, visible
//! points, label-box overlap tests.

use super::axes::LogChart;
use plotters::prelude::*;

/// Clips the segment a-b to the rectangle (Liang-Barsky); None when outside.
pub(super) fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Splits a sequence of optional points into visible polylines clipped to `rect`.
pub(super) fn polylines(
    pts: impl IntoIterator<Item = Option<(f64, f64)>>,
    rect: (f64, f64, f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let flush = |cur: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
        if !cur.is_empty() {
            out.push(std::mem::take(cur));
        }
    };
    for p in pts {
        match (prev, p) {
            (Some(a), Some(b)) => match clip_segment(a, b, rect) {
                Some((ca, cb)) => {
                    let joined = cur
                        .last()
                        .is_some_and(|l| (l.0 - ca.0).abs() < 1e-12 && (l.1 - ca.1).abs() < 1e-12);
                    if !joined {
                        flush(&mut cur, &mut out);
                        cur.push(ca);
                    }
                    cur.push(cb);
                }
                None => flush(&mut cur, &mut out),
            },
            (None, Some(b)) => {
                flush(&mut cur, &mut out);
                let (x0, x1, y0, y1) = rect;
                if b.0 >= x0 && b.0 <= x1 && b.1 >= y0 && b.1 <= y1 {
                    cur.push(b);
                }
            }
            (_, None) => flush(&mut cur, &mut out),
        }
        prev = p;
    }
    flush(&mut cur, &mut out);
    // Drop points that are within a fraction of a pixel of the last one kept,
    // so that very long runs stay cheap to draw (and SVGs stay small).
    let (x0, x1, y0, y1) = rect;
    let (tx, ty) = ((x1 - x0).abs() / 4000.0, (y1 - y0).abs() / 4000.0);
    for line in &mut out {
        if line.len() > 2 {
            let last = line[line.len() - 1];
            let mut kept = vec![line[0]];
            for q in &line[1..line.len() - 1] {
                let k = kept[kept.len() - 1];
                if (q.0 - k.0).abs() > tx || (q.1 - k.1).abs() > ty {
                    kept.push(*q);
                }
            }
            kept.push(last);
            *line = kept;
        }
    }
    out
}

pub(super) fn in_rect(p: (f64, f64), (x0, x1, y0, y1): (f64, f64, f64, f64)) -> bool {
    p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1
}

/// The points of `pts` inside `rect`, in order.
pub(super) fn visible_points(
    pts: &[Option<(f64, f64)>],
    rect: (f64, f64, f64, f64),
) -> Vec<(f64, f64)> {
    pts.iter()
        .flatten()
        .copied()
        .filter(|q| in_rect(*q, rect))
        .collect()
}

/// A polyline in backend pixels.
pub(super) fn to_pixels<DB: DrawingBackend>(
    chart: &LogChart<DB>,
    line: &[(f64, f64)],
) -> Vec<(f64, f64)> {
    line.iter()
        .map(|q| {
            let c = chart.backend_coord(q);
            (f64::from(c.0), f64::from(c.1))
        })
        .collect()
}

pub(super) fn boxes_overlap(a: &[i32; 4], b: &[i32; 4], gap: i32) -> bool {
    a[0] < b[0] + b[2] + gap
        && b[0] < a[0] + a[2] + gap
        && a[1] < b[1] + b[3] + gap
        && b[1] < a[1] + a[3] + gap
}

/// How many segments of `lines` (pixels) cross the box grown by `grow`.
pub(super) fn box_hits(b: &[i32; 4], lines: &[Vec<(f64, f64)>], grow: i32) -> usize {
    let r = (
        f64::from(b[0] - grow),
        f64::from(b[0] + b[2] + grow),
        f64::from(b[1] - grow),
        f64::from(b[1] + b[3] + grow),
    );
    lines
        .iter()
        .map(|l| {
            if l.len() == 1 {
                usize::from(in_rect(l[0], r))
            } else {
                l.windows(2)
                    .filter(|w| clip_segment(w[0], w[1], r).is_some())
                    .count()
            }
        })
        .sum()
}

/// The points of the polyline `line` that a rasteriser needs, by the M4 rule (Jugel et al.,
/// "M4: A Visualization-Oriented Time Series Data Aggregation", VLDB 2014): of each run of
/// consecutive points that fall in one pixel column (`columns[i]`, the column of `line[i]`),
/// its first, last, lowest and highest, in their order. What is dropped lies inside its
/// column's vertical span between points that are kept, so a one-pixel line drawn through the
/// rest covers the same pixels (a test draws both); a run of 4000 frames over a panel 600
/// pixels wide keeps about 2 points a column where it is monotone instead of 6 or more. The
/// points kept are not moved.
pub(super) fn m4_thin(line: &[(f64, f64)], columns: &[i32]) -> Vec<(f64, f64)> {
    assert_eq!(line.len(), columns.len(), "a column per point");
    let mut out = Vec::with_capacity(line.len().min(4 * 4096));
    let mut i = 0;
    while i < line.len() {
        let c = columns[i];
        let mut j = i + 1;
        let (mut lo, mut hi) = (i, i);
        while j < line.len() && columns[j] == c {
            if line[j].1 < line[lo].1 {
                lo = j;
            }
            if line[j].1 > line[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        // i ≤ a ≤ b ≤ j − 1: each index once, in order
        let mut prev = i;
        out.push(line[i]);
        for k in [a, b, j - 1] {
            if k > prev {
                out.push(line[k]);
                prev = k;
            }
        }
        i = j;
    }
    out
}
