//! Lecture-slide figures for the pixel-radiance simulation.
//!
//! Every figure is drawn as PNG bytes or as an SVG string from one shared,
//! backend-generic drawing routine:
//!
//! * the **curve figure** ([`curve_png`], [`curve_svg`]): the centre-pixel
//!   radiance on log-log axes, (a) against the distance to the body's centre
//!   in body radii `d / R` and (b) against time. Both panels shade the three
//!   regimes (plateau, transition, falloff) as light background bands, mark
//!   the regime boundaries with dashed vertical lines, draw a `∝ d⁻²` guide
//!   through the falloff part (anchored on the last frame), the simulated
//!   frames as a line with markers (at most about 90 markers per panel; the
//!   line goes through every frame) and, when given, the closed-form curve as
//!   a thin dashed line. An optional secondary y axis (for instance
//!   luminance) is drawn on the right of panel (a). Landscape figures put the
//!   panels side by side, portrait ones stack them.
//! * the **convergence figure** ([`convergence_png`], [`convergence_svg`]):
//!   one log-log panel per regime of relative error against wall time per
//!   frame, one coloured line with markers per method and optional dashed
//!   guide lines `relative error ∝ time^s`. Relative errors of exactly 0 are
//!   drawn at 1e-17 on a dashed "error = 0" line.
//! * the **comparison figure** ([`compare_png`], [`compare_svg`]): every surface
//!   model's curve against d/R, and a close-up of the plateau and transition.
//! * **Figure 8** ([`figure8`]): the demo's slide and its animation frames.
//!
//! Figures smaller than 240 x 180 px are refused with an error; degenerate
//! data (no frames, one frame, constant values, `t = 0`) still renders.
//!
//! All text uses DejaVu Sans embedded from the `dejavu` crate, registered
//! once with plotters' `ab_glyph` font table: no system fonts are needed.
//! Log axes are drawn in `log10` space with decade tick labels such as
//! `10⁻³⁰`, so 30 and more decades stay readable; non-positive and
//! non-finite values are skipped on log axes instead of failing.
//!
//! The toolkit, used by every figure: `text` (font, number labels, text boxes), `style`
//! (sizes, colours, markers, the regime style: a regime's band colour and label), `axes` (log
//! axes and ticks), `panel` (log-log panels, bands, boundary lines, layout), `geom`
//! (clipping), `legend`, `inset` (a linear-scale inset placed off the data). One file per
//! figure: `curve`, `compare`, `convergence`, `figure8`, `sensor` (whose DN panel curve.png
//! also draws below its radiance panel when the run has a sensor).

mod axes;
mod compare;
mod convergence;
mod curve;
pub mod figure8;
mod geom;
mod glyphs;
mod inset;
mod legend;
mod panel;
mod sensor;
pub(crate) mod style;
mod svg;
#[cfg(test)]
mod tests;
pub(crate) mod text;

pub use compare::{compare_png, compare_svg, ComparePlot, CompareSeries};
pub use convergence::{convergence_png, convergence_svg, ConvergencePanel, ConvergenceSeries};
pub use curve::{curve_band_words, curve_png, curve_svg, CurvePlot};
pub use sensor::{sensor_png, DnSeries, SensorPlot};

use std::io::Cursor;

use anyhow::{anyhow, bail, Result};
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use plotters::coord::Shift;
use plotters::prelude::*;

use glyphs::GlyphBitmap;
use style::Sty;
use svg::FastSvg;
use text::ensure_font;

/// Smallest figure accepted.
const MIN_SIZE: (u32, u32) = (240, 180);
const MAX_SIDE: u32 = 16_384;

fn check_size(width: u32, height: u32) -> Result<()> {
    if width < MIN_SIZE.0 || height < MIN_SIZE.1 {
        bail!(
            "figure size {width}x{height} is too small (minimum {}x{})",
            MIN_SIZE.0,
            MIN_SIZE.1
        );
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        bail!("figure size {width}x{height} is too large (maximum side {MAX_SIDE})");
    }
    Ok(())
}

/// Draws a `width × height` figure into an RGB buffer (3 bytes a pixel, white background);
/// text from cached glyphs ([`glyphs`]: the pixels plotters' bitmap backend draws).
fn render_rgb<F>(width: u32, height: u32, draw: F) -> Result<Vec<u8>>
where
    F: for<'b> FnOnce(&DrawingArea<GlyphBitmap<'b>, Shift>, &Sty) -> Result<()>,
{
    check_size(width, height)?;
    ensure_font()?;
    let st = Sty::new(width, height);
    // white already: `root.fill(&WHITE)` would write the 4.8 MB of a 1600 × 1000 figure again
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = GlyphBitmap::with_buffer(&mut buf, (width, height)).into_drawing_area();
        draw(&root, &st)?;
        root.present()?;
    }
    Ok(buf)
}

fn render_png<F>(width: u32, height: u32, draw: F) -> Result<Vec<u8>>
where
    F: for<'b> FnOnce(&DrawingArea<GlyphBitmap<'b>, Shift>, &Sty) -> Result<()>,
{
    let buf = render_rgb(width, height, draw)?;
    let img = image::RgbImage::from_raw(width, height, buf)
        .ok_or_else(|| anyhow!("bitmap buffer has the wrong size"))?;
    let mut out = Cursor::new(Vec::new());
    // Paeth on every row rather than image's default (adaptive: each row filtered all five
    // ways and the smallest kept), with the same fast deflate (fdeflate). Measured on curve.png
    // of configs/lander-camera.toml (1600 × 1000, with the DN panel), by callgrind: adaptive
    // 32 M instructions filtering + 13 M deflating, 400 169 bytes; Paeth 14 M + 13 M, 413 472
    // bytes (+3 %); Up 2 M + 20 M, 907 343 bytes; Sub 893 061 bytes; none 3.3 MB. (Adaptive
    // chose Paeth for 551 of its 1000 rows, Up for 384.) Paeth keeps the size and halves the
    // encoder's work. The decoded pixels are the drawn ones whatever the filter (a unit test
    // decodes them).
    img.write_with_encoder(PngEncoder::new_with_quality(
        &mut out,
        CompressionType::Fast,
        FilterType::Paeth,
    ))?;
    Ok(out.into_inner())
}

/// Draws a `width × height` figure as an SVG document ([`svg`]: the bytes plotters' SVG
/// backend writes).
fn render_svg<F>(width: u32, height: u32, draw: F) -> Result<String>
where
    F: for<'b> FnOnce(&DrawingArea<FastSvg<'b>, Shift>, &Sty) -> Result<()>,
{
    check_size(width, height)?;
    ensure_font()?;
    let st = Sty::new(width, height);
    let mut out = String::new();
    {
        let root = FastSvg::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root, &st)?;
        root.present()?;
    }
    // the font's fallbacks are already in: FastSvg writes them (what `svg_font_fallbacks`
    // makes of plotters' document)
    Ok(out)
}

/// A strip `width` wide with one line of `text` (dark on white), RGB bytes; the text is
/// shrunk to fit the width, at least 12 px.
pub(crate) fn caption_strip(width: u32, text: &str) -> Result<Vec<u8>> {
    ensure_font()?;
    let size = (f64::from(width) / 30.0).clamp(12.0, 28.0);
    let height = (size * 1.8).round() as u32;
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = GlyphBitmap::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut s = size;
        let style = loop {
            let st = style::Sty::new(width.max(MIN_SIZE.0), MIN_SIZE.1).font_c(s, style::INK);
            let (w, _) = root.estimate_text_size(text, &st)?;
            if w + 16 <= width || s <= 12.0 {
                break st;
            }
            s -= 1.0;
        };
        root.draw_text(text, &style, (8, (height as f64 * 0.2) as i32))?;
        root.present()?;
    }
    Ok(buf)
}

/// Name fallbacks after the embedded font, so a viewer without DejaVu Sans keeps the layout
/// close (the PNGs use the embedded font itself): what [`svg::FastSvg`] writes for plotters'
/// document (the tests compare the two).
#[cfg(test)]
fn svg_font_fallbacks(svg: String) -> String {
    svg.replace(
        &format!("font-family=\"{}\"", text::FONT),
        &format!("font-family=\"{}\"", text::SVG_FONT_FAMILY),
    )
}

/// Standard base64 (with padding), for pictures embedded in an SVG.
pub(crate) fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
