//! Style: sizes scaled to the figure, the one colour set, marker shapes and the regime style
//! (each [`Regime`]'s band colour and label).

use crate::camera::Regime;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Font family name under which DejaVu Sans is registered.
pub(super) const FONT: &str = "DejaVu Sans";

/// Sizes scaled to the figure (reference: 1600 x 1000 px).
pub(super) struct Sty {
    pub(super) title: f64,
    pub(super) subtitle: f64,
    pub(super) axis: f64,
    pub(super) tick: f64,
    pub(super) legend: f64,
    pub(super) note: f64,
    pub(super) caption: f64,
    pub(super) line: u32,
    pub(super) thin: u32,
    pub(super) marker: i32,
    pub(super) pad: i32,
}

impl Sty {
    pub(super) fn new(width: u32, height: u32) -> Self {
        let s = (f64::from(width) / 1600.0)
            .min(f64::from(height) / 1000.0)
            .clamp(0.2, 8.0);
        let px = |v: f64, min: f64| (v * s).max(min).round();
        Sty {
            title: px(44.0, 14.0),
            subtitle: px(30.0, 11.0),
            axis: px(30.0, 11.0),
            tick: px(28.0, 10.0),
            legend: px(28.0, 10.0),
            note: px(26.0, 10.0),
            caption: px(32.0, 11.0),
            line: px(3.0, 1.0) as u32,
            thin: px(2.0, 1.0) as u32,
            marker: px(5.0, 2.0) as i32,
            pad: px(16.0, 4.0) as i32,
        }
    }

    pub(super) fn font(&self, size: f64) -> TextStyle<'static> {
        TextStyle::from((FONT, size).into_font())
    }

    pub(super) fn font_c(&self, size: f64, colour: RGBColor) -> TextStyle<'static> {
        let f = TextStyle::from((FONT, size).into_font());
        TextStyle {
            color: colour.to_backend_color(),
            ..f
        }
    }
}

pub(super) const INK: RGBColor = RGBColor(0x1A, 0x1A, 0x1A);
pub(super) const GREY: RGBColor = RGBColor(0x55, 0x55, 0x55);
pub(super) const DATA: RGBColor = RGBColor(0x1B, 0x3A, 0x6B);
pub(super) const EXACT: RGBColor = RGBColor(0xE0, 0x4A, 0x1F);
pub(super) const GUIDE: RGBColor = RGBColor(0x8E, 0x44, 0xAD);

/// The current frame's marker in the demo animation.
pub(super) const NOW: RGBColor = PALETTE[1];

/// Distinct colours for the convergence methods.
pub(super) const PALETTE: [RGBColor; 10] = [
    RGBColor(0x1F, 0x77, 0xB4),
    RGBColor(0xD6, 0x27, 0x28),
    RGBColor(0x2C, 0xA0, 0x2C),
    RGBColor(0xFF, 0x7F, 0x0E),
    RGBColor(0x94, 0x67, 0xBD),
    RGBColor(0x8C, 0x56, 0x4B),
    RGBColor(0xE3, 0x77, 0xC2),
    RGBColor(0x17, 0xBE, 0xCF),
    RGBColor(0x7F, 0x7F, 0x7F),
    RGBColor(0xBC, 0xBD, 0x22),
];

/// Each integrator method's colour and marker, the same in every figure (by the method's
/// config name; a legend name may add a suffix such as " (reference)"). Methods not in the
/// table take the remaining palette colours in order of `fallback`.
pub(super) const METHOD_STYLE: [(&str, RGBColor, usize); 8] = [
    ("exact", PALETTE[0], 0),
    ("adaptive", PALETTE[1], 1),
    ("gauss-legendre", PALETTE[2], 2),
    ("grid", PALETTE[3], 3),
    ("random", PALETTE[4], 4),
    ("stratified", PALETTE[5], 5),
    ("sobol", PALETTE[6], 0),
    ("auto", PALETTE[7], 1),
];

/// A method's colour and marker kind from [`METHOD_STYLE`] (by the longest table name the
/// legend name starts with); otherwise palette entry `fallback` beyond the table's.
pub(super) fn method_style(name: &str, fallback: usize) -> (RGBColor, usize) {
    METHOD_STYLE
        .iter()
        .filter(|(m, _, _)| name.starts_with(m))
        .max_by_key(|(m, _, _)| m.len())
        .map_or(
            (PALETTE[(8 + fallback) % PALETTE.len()], fallback),
            |(_, c, k)| (*c, *k),
        )
}

pub(super) fn draw_marker<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    kind: usize,
    (x, y): (i32, i32),
    r: i32,
    colour: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let fill = colour.filled();
    let edge = WHITE.stroke_width(1);
    match kind % 6 {
        0 => {
            root.draw(&Circle::new((x, y), r, fill))?;
            root.draw(&Circle::new((x, y), r, edge))?;
        }
        1 => {
            let q = (f64::from(r) * 0.9).round() as i32;
            root.draw(&Rectangle::new([(x - q, y - q), (x + q, y + q)], fill))?;
        }
        2 => {
            let q = (f64::from(r) * 1.25).round() as i32;
            root.draw(&Polygon::new(
                vec![(x, y - q), (x + q, y + q * 3 / 4), (x - q, y + q * 3 / 4)],
                fill,
            ))?;
        }
        3 => {
            let q = (f64::from(r) * 1.3).round() as i32;
            root.draw(&Polygon::new(
                vec![(x, y - q), (x + q, y), (x, y + q), (x - q, y)],
                fill,
            ))?;
        }
        4 => {
            let q = (f64::from(r) * 1.25).round() as i32;
            root.draw(&Polygon::new(
                vec![(x, y + q), (x + q, y - q * 3 / 4), (x - q, y - q * 3 / 4)],
                fill,
            ))?;
        }
        _ => {
            root.draw(&Circle::new((x, y), r, colour.stroke_width(2)))?;
        }
    }
    Ok(())
}

/// The regime style: a regime's background-band colour.
pub(crate) fn regime_colour(r: Regime) -> RGBColor {
    match r {
        Regime::Plateau => RGBColor(0xD4, 0xE5, 0xF7),
        Regime::Transition => RGBColor(0xFD, 0xE8, 0xB4),
        Regime::Falloff => RGBColor(0xD9, 0xEF, 0xD3),
    }
}

/// The regime style: a regime's name in legends and on figures.
pub(crate) fn regime_label(r: Regime) -> &'static str {
    r.as_str()
}
