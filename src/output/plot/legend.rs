//! The legend strip under the titles.

use super::style::{draw_marker, regime_colour, regime_label, Sty, GREY, INK};
use super::text::{draw_titles, text_size};
use crate::camera::Regime;
use crate::pipeline::describe::BandWords;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

#[derive(Clone)]
pub(super) enum Swatch {
    Line {
        colour: RGBColor,
        width: u32,
        dashed: bool,
        marker: Option<usize>,
    },
    Wide(RGBColor),
    Band(RGBColor),
}

pub(super) struct LegendItem {
    pub(super) swatch: Swatch,
    pub(super) label: String,
}

/// Legend items per row, each with its width in pixels.
pub(super) type LegendRows<'i> = Vec<Vec<(&'i LegendItem, i32)>>;

/// Lays out the items in centred rows; returns (rows of (item, width), row height).
pub(super) fn legend_layout<'i, DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    items: &'i [LegendItem],
    avail: i32,
    st: &Sty,
) -> Result<(LegendRows<'i>, i32)>
where
    DB::ErrorType: 'static,
{
    let font = st.font(st.legend);
    let sw = (st.legend * 2.0) as i32;
    let gap = (st.legend * 0.4) as i32;
    let spacing = (st.legend * 1.3) as i32;
    let mut rows: LegendRows = vec![Vec::new()];
    let mut used = 0;
    for it in items {
        let (tw, _) = text_size(root, &it.label, &font)?;
        let w = sw + gap + tw;
        let need = if used == 0 { w } else { used + spacing + w };
        if need > avail && used > 0 {
            rows.push(Vec::new());
            used = w;
        } else {
            used = need;
        }
        if let Some(row) = rows.last_mut() {
            row.push((it, w));
        }
    }
    rows.retain(|r| !r.is_empty());
    Ok((rows, (st.legend * 1.55) as i32))
}

pub(super) fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[Vec<(&LegendItem, i32)>],
    row_h: i32,
    (left, top, width): (i32, i32, i32),
    st: &Sty,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let font = st.font_c(st.legend, INK);
    let sw = (st.legend * 2.0) as i32;
    let gap = (st.legend * 0.4) as i32;
    let spacing = (st.legend * 1.3) as i32;
    for (r, row) in rows.iter().enumerate() {
        let total: i32 =
            row.iter().map(|(_, w)| *w).sum::<i32>() + spacing * (row.len() as i32 - 1);
        let mut x = left + (width - total) / 2;
        let cy = top + r as i32 * row_h + row_h / 2;
        for (it, w) in row {
            let hh = (st.legend * 0.35) as i32;
            match &it.swatch {
                Swatch::Band(c) => {
                    root.draw(&Rectangle::new(
                        [(x, cy - hh), (x + sw, cy + hh)],
                        c.filled(),
                    ))?;
                    root.draw(&Rectangle::new(
                        [(x, cy - hh), (x + sw, cy + hh)],
                        GREY.mix(0.6).stroke_width(1),
                    ))?;
                }
                Swatch::Wide(c) => {
                    root.draw(&PathElement::new(
                        vec![(x, cy), (x + sw, cy)],
                        c.mix(0.35).stroke_width((st.line * 4).max(4)),
                    ))?;
                }
                Swatch::Line {
                    colour,
                    width,
                    dashed,
                    marker,
                } => {
                    let style = colour.stroke_width(*width);
                    if *dashed {
                        let d = (sw / 5).max(3);
                        let mut xx = x;
                        while xx < x + sw {
                            let e = (xx + d).min(x + sw);
                            root.draw(&PathElement::new(vec![(xx, cy), (e, cy)], style))?;
                            xx += 2 * d - d / 3;
                        }
                    } else {
                        root.draw(&PathElement::new(vec![(x, cy), (x + sw, cy)], style))?;
                    }
                    if let Some(k) = marker {
                        draw_marker(root, *k, (x + sw / 2, cy), st.marker + 1, *colour)?;
                    }
                }
            }
            root.draw_text(
                &it.label,
                &font.pos(Pos::new(HPos::Left, VPos::Center)),
                (x + sw + gap, cy),
            )?;
            x += w + spacing;
        }
    }
    Ok(())
}

/// Appends one legend item per regime among `bands`, in regime order, labelled with the
/// regime's name.
pub(super) fn push_regime_items<'b>(
    items: &mut Vec<LegendItem>,
    bands: impl Iterator<Item = &'b (f64, f64, Regime)>,
) {
    push_band_items(items, bands, &[]);
}

/// Appends one legend item per regime among `bands`, in regime order, labelled with what the
/// curve does there (`words`, from pipeline/describe.rs: "plateau: constant to 3×10⁻⁸",
/// "disk fills the pixel: rises by a factor 4.0×10⁶"); a regime without words (no frame in
/// it) keeps its name.
pub(super) fn push_band_items<'b>(
    items: &mut Vec<LegendItem>,
    bands: impl Iterator<Item = &'b (f64, f64, Regime)>,
    words: &[BandWords],
) {
    let mut shown: Vec<Regime> = bands.map(|b| b.2).collect();
    shown.sort();
    shown.dedup();
    for rg in shown {
        let label = words
            .iter()
            .find(|w| w.regime == rg)
            .map_or_else(|| regime_label(rg).to_string(), BandWords::legend);
        items.push(LegendItem {
            swatch: Swatch::Band(regime_colour(rg)),
            label,
        });
    }
}

/// Draws the titles and the legend `items` under them; returns the y below the header.
pub(super) fn draw_header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    items: &[LegendItem],
    st: &Sty,
) -> Result<i32>
where
    DB::ErrorType: 'static,
{
    let w = root.dim_in_pixel().0 as i32;
    let y = draw_titles(root, title, subtitle, st)?;
    let (rows, row_h) = legend_layout(root, items, w - 2 * st.pad, st)?;
    draw_legend(root, &rows, row_h, (st.pad, y, w - 2 * st.pad), st)?;
    Ok(y + rows.len() as i32 * row_h + st.pad / 2)
}
