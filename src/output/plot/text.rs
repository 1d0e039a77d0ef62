//! Text: the embedded font, number formatting for figures (superscripts, decade and tick
//! labels, short numbers, slopes), text measuring, boxed labels and titles.

use super::style::{Sty, GREY};
use crate::numeric::fmt::superscript;
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

pub(super) use super::style::FONT;
/// The font-family SVGs name: the embedded font, then close fallbacks.
pub(crate) const SVG_FONT_FAMILY: &str = "DejaVu Sans, Verdana, sans-serif";

pub(super) static FONT_ONCE: Once = Once::new();
pub(super) static FONT_OK: AtomicBool = AtomicBool::new(false);

/// Registers the embedded DejaVu Sans faces once per process.
pub(crate) fn ensure_font() -> Result<()> {
    FONT_ONCE.call_once(|| {
        let ok = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Italic, dejavu::sans::oblique())
                .is_ok()
            && plotters::style::register_font(FONT, FontStyle::Oblique, dejavu::sans::oblique())
                .is_ok();
        FONT_OK.store(ok, Ordering::SeqCst);
    });
    if FONT_OK.load(Ordering::SeqCst) {
        Ok(())
    } else {
        Err(anyhow!("could not register the embedded DejaVu Sans font"))
    }
}

/// Tick label for a position in log10 space: `10ⁿ` in decade mode, else a
/// plain number (or `m×10ⁿ` for very large or small magnitudes).
pub(super) fn log_tick_label(l: f64, decades: bool) -> String {
    let r = l.round();
    let e = (l + 1e-9).floor();
    let ei = e as i64;
    if (l - r).abs() < 1e-6 && (decades || !(-3..=4).contains(&ei)) {
        return format!("10{}", superscript(r as i64));
    }
    let m = (10f64.powf(l - e) * 10.0).round() / 10.0;
    if (-3..=4).contains(&ei) {
        trim_num(m * 10f64.powi(ei as i32), (1 - ei).max(0) as usize)
    } else {
        format!("{}×10{}", trim_num(m, 1), superscript(ei))
    }
}

pub(super) fn trim_num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A number for figure annotations: 3-4 significant digits, `m×10ⁿ` outside 0.01..1e5
/// (text on figures; [`crate::numeric::fmt::human`] is the plain-text form for terminals).
pub(super) fn short_number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 {
        "0".to_string()
    } else if (1e-2..1e5).contains(&a) {
        let dec = (3 - a.log10().floor() as i64).clamp(0, 4) as usize;
        trim_num(v, dec)
    } else {
        let e = a.log10().floor();
        let m = v / 10f64.powf(e);
        format!("{}×10{}", trim_num(m, 2), superscript(e as i64))
    }
}

/// Slope as a small fraction when it is one ("−1/2"), else a decimal.
pub(super) fn slope_label(s: f64) -> String {
    let sign = if s < 0.0 { "−" } else { "" };
    let a = s.abs();
    for den in 1..=8u32 {
        let num = a * f64::from(den);
        if (num - num.round()).abs() < 1e-6 {
            let num = num.round() as i64;
            return if den == 1 {
                format!("slope {sign}{num}")
            } else {
                format!("slope {sign}{num}/{den}")
            };
        }
    }
    format!("slope {sign}{}", trim_num(a, 2))
}

pub(super) fn text_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
) -> Result<(i32, i32)>
where
    DB::ErrorType: 'static,
{
    let (w, h) = root.estimate_text_size(text, style)?;
    Ok((w as i32, h as i32))
}

/// The box `[left, top, width, height]` of `text` anchored at `pos`.
pub(super) fn text_box<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    (x, y): (i32, i32),
    anchor: (HPos, VPos),
) -> Result<[i32; 4]>
where
    DB::ErrorType: 'static,
{
    let (w, h) = text_size(root, text, style)?;
    let left = match anchor.0 {
        HPos::Left => x,
        HPos::Center => x - w / 2,
        HPos::Right => x - w,
    };
    let top = match anchor.1 {
        VPos::Top => y,
        VPos::Center => y - h / 2,
        VPos::Bottom => y - h,
    };
    Ok([left, top, w, h])
}

/// Text whose box starts at (left, top), on a translucent white box.
pub(super) fn draw_boxed_at<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    left: i32,
    top: i32,
    h: i32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = text_size(root, text, style)?;
    let m = (h / 5).max(2);
    root.draw(&Rectangle::new(
        [(left - m, top - m), (left + w + m, top + h + m)],
        WHITE.mix(0.8).filled(),
    ))?;
    root.draw_text(
        text,
        &style.pos(Pos::new(HPos::Left, VPos::Top)),
        (left, top),
    )?;
    Ok(())
}

/// Text with a translucent white box behind it, anchored at `pos` by `anchor`.
pub(super) fn boxed_text<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    pos: (i32, i32),
    anchor: (HPos, VPos),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let b = text_box(root, text, style, pos, anchor)?;
    draw_boxed_at(root, text, style, b[0], b[1], b[3])
}

/// Draws title and subtitle centred at the top; returns the y below them.
pub(super) fn draw_titles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    st: &Sty,
) -> Result<i32>
where
    DB::ErrorType: 'static,
{
    let (w, _) = root.dim_in_pixel();
    let cx = w as i32 / 2;
    let avail = w as i32 - 2 * st.pad;
    let mut y = st.pad;
    if !title.is_empty() {
        let size = fit_size(root, title, st.title, FontStyle::Bold, avail)?;
        let f = TextStyle::from((FONT, size, FontStyle::Bold).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(title, &f, (cx, y))?;
        y += (st.title * 1.25) as i32;
    }
    if !subtitle.is_empty() {
        let size = fit_size(root, subtitle, st.subtitle, FontStyle::Normal, avail)?;
        let f = st.font_c(size, GREY).pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(subtitle, &f, (cx, y))?;
        y += (st.subtitle * 1.3) as i32;
    }
    Ok(y)
}

/// The font size at most `size` at which `text` is at most `max_w` wide.
pub(super) fn fit_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
    style: FontStyle,
    max_w: i32,
) -> Result<f64>
where
    DB::ErrorType: 'static,
{
    let f = TextStyle::from((FONT, size, style).into_font());
    let (tw, _) = text_size(root, text, &f)?;
    if tw <= max_w || tw <= 0 {
        return Ok(size);
    }
    Ok((size * f64::from(max_w.max(1)) / f64::from(tw))
        .floor()
        .max(8.0))
}
