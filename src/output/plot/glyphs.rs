//! The bitmap figures' text from a cache of rasterised glyphs.
//!
//! plotters draws text with ab_glyph glyph by glyph: every glyph of every label is outlined
//! and rasterised again (`OutlinedGlyph::draw`), and every pixel of its box is handed to the
//! backend, covered or not. Measured by callgrind on configs/lander-camera.toml (400 frames,
//! with the DN panel), text was 34.6 M of the run's 118.7 M instructions, most of curve.png's
//! drawing. [`GlyphBitmap`] wraps plotters' [`BitMapBackend`] and draws text the way plotters
//! does (`DrawingBackend::draw_text` with `FontDataInternal::draw` of plotters' ab_glyph
//! font table), step for step, except that a glyph's coverage at a size is rasterised once per
//! thread and kept: its covered pixels (coverage > 0) and their coverage, the glyph's box top,
//! id and advance. A glyph is rasterised at the origin and placed at whole pixels (plotters
//! truncates its offsets), so its coverage does not depend on where it is drawn, and the
//! pixels are blended in the same order with the same colour and coverage: the bitmap is the
//! one plotters draws, byte for byte (a unit test draws every figure both ways and compares).
//! Three more calls are drawn the bitmap backend's way with less work, the same pixels: a
//! filled opaque circle from a stamp of what plotters' rasteriser writes about (0, 0)
//! ([`Stamp`]), a polygon without the vertices that repeat the one before, and a wide path
//! polygonised and filled through that polygon. Everything else, and text of another font
//! family, goes to the bitmap backend unchanged.

use ab_glyph::{Font, FontRef, GlyphId, ScaleFont};
use plotters::prelude::BitMapBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, FontTransform,
};
use std::cell::RefCell;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::OnceLock;

use super::text::FONT;

/// A covered pixel of a glyph: x, y within its box, its coverage, and the coverage as the
/// bitmap backend quantises it for an opaque colour ([`quantised`]).
type Covered = (i32, i32, f32, u16);
/// A rasterised glyph: the top of its pixel box, its covered pixels, and their extent
/// (smallest x, y, largest x, y).
type Coverage = (f32, Vec<Covered>, [i32; 4]);

/// A glyph at one size: what plotters computes for it each time it is drawn.
struct Glyph {
    id: GlyphId,
    /// Horizontal advance \[px\].
    advance: f32,
    /// Its coverage; none for a glyph without an outline (a space).
    outline: Option<Coverage>,
}

/// The cache's key: face (0 regular, 1 bold, 2 oblique), size's bits, character.
type Key = (u8, u32, char);

/// Glyphs kept per thread at most (a new figure size adds a few hundred); past it the cache
/// starts again.
const MAX_GLYPHS: usize = 16_384;

thread_local! {
    static GLYPHS: RefCell<HashMap<Key, Glyph, BuildHasherDefault<FastHasher>>> =
        RefCell::new(HashMap::default());
}

/// A hash of small keys (a glyph's face, size and character; a pixel's coordinates): one
/// multiplication per word, Fx-style, where the default SipHash costs about a hundred
/// instructions a key. What a map holds, and so what is drawn, does not depend on the hash.
#[derive(Default)]
pub(super) struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u8(&mut self, v: u8) {
        self.write_u64(u64::from(v));
    }

    fn write_u32(&mut self, v: u32) {
        self.write_u64(u64::from(v));
    }

    fn write_i32(&mut self, v: i32) {
        self.write_u64(u64::from(v as u32));
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// The faces [`super::text::ensure_font`] registers, parsed from the same bytes: regular,
/// bold, oblique (`None` if one does not parse; plotters draws the text then).
fn faces() -> Option<&'static [FontRef<'static>; 3]> {
    static FACES: OnceLock<Option<[FontRef<'static>; 3]>> = OnceLock::new();
    FACES
        .get_or_init(|| {
            Some([
                FontRef::try_from_slice(dejavu::sans::regular()).ok()?,
                FontRef::try_from_slice(dejavu::sans::bold()).ok()?,
                FontRef::try_from_slice(dejavu::sans::oblique()).ok()?,
            ])
        })
        .as_ref()
}

/// The face plotters' font table gives for `style` of [`FONT`] (as registered by
/// `ensure_font`: italic and oblique are both the oblique face).
fn face_index(style: FontStyle) -> u8 {
    match style {
        FontStyle::Normal => 0,
        FontStyle::Bold => 1,
        FontStyle::Italic | FontStyle::Oblique => 2,
    }
}

fn rasterise<F: Font>(font: &F, size: f32, c: char) -> Glyph {
    let scaled = font.as_scaled(size);
    let glyph = scaled.scaled_glyph(c);
    let id = glyph.id;
    let advance = scaled.h_advance(id);
    let outline = scaled.outline_glyph(glyph).map(|q| {
        let top = q.px_bounds().min.y;
        let mut px = Vec::new();
        // an uncovered pixel is blended with alpha 0, which the bitmap backend skips
        q.draw(|x, y, a| {
            if a > 0.0 {
                px.push((x as i32, y as i32, a, quantised(f64::from(a))));
            }
        });
        let extent = px.iter().fold(
            [i32::MAX, i32::MAX, i32::MIN, i32::MIN],
            |[x0, y0, x1, y1], &(x, y, _, _)| [x0.min(x), y0.min(y), x1.max(x), y1.max(y)],
        );
        (top, px, extent)
    });
    Glyph {
        id,
        advance,
        outline,
    }
}

/// The bitmap backend's blend weight for `alpha` (`RGBPixel::draw_pixel`): [`OPAQUE`] where it
/// writes the colour, else ⌊256·alpha⌋ (0 where it leaves the pixel).
fn quantised(alpha: f64) -> u16 {
    if alpha >= 1.0 - 1.0 / 256.0 {
        OPAQUE
    } else if alpha <= 0.0 {
        0
    } else {
        (alpha * 256.0).floor() as u16
    }
}

/// [`quantised`]'s "write the colour".
const OPAQUE: u16 = 257;

/// `plotters_bitmap`'s blend of one channel, weight `a` of 256.
fn blend(prev: &mut u8, new: u8, a: u64) {
    if new > *prev {
        *prev += (u64::from(new - *prev) * a / 256) as u8
    } else {
        *prev -= (u64::from(*prev - new) * a / 256) as u8
    }
}

/// plotters' bitmap backend with cached glyphs (see the module's text): the RGB buffer, and a
/// bitmap backend over it for each drawing call but text.
pub(crate) struct GlyphBitmap<'a> {
    buf: &'a mut [u8],
    size: (u32, u32),
    /// Filled opaque circles as plotters draws them about (0, 0), per radius and colour
    /// ([`Stamp`]; None: drawn by the bitmap backend).
    stamps: Vec<StampKey>,
}

/// One backend call of plotters' circle rasteriser, about the centre.
#[derive(Clone, Copy)]
enum StampOp {
    Line(BackendCoord, BackendCoord, BackendColor),
    Pixel(BackendCoord, BackendColor),
}

/// A filled opaque circle centred at (0, 0), as the pixels plotters draws it: in the order of
/// the rasteriser's calls (`plotters_backend::rasterizer::draw_circle` only adds the centre to
/// the offsets it computes, so a circle anywhere is the same calls shifted), each call's
/// pixels with their [`quantised`] weight ([`OPAQUE`] for a line's: an opaque line writes
/// the colour). Its `sqrt`s and roundings, and the bitmap backend's calls, once per radius.
type Stamp = Vec<(i32, i32, u16)>;

/// A radius, a colour and its [`Stamp`] (None: drawn by the bitmap backend).
type StampKey = (u32, (u8, u8, u8), Option<Stamp>);

/// The [`Stamp`] of a filled circle of `radius` in `rgb` (opaque), or None if the rasteriser
/// drew something other than pixels and axis-parallel lines (it does not).
fn stamp(radius: u32, rgb: (u8, u8, u8)) -> Option<Stamp> {
    let color = BackendColor { alpha: 1.0, rgb };
    let mut rec = Recorder(Vec::new());
    // a Recorder's calls cannot fail
    let _ = plotters_backend::rasterizer::draw_circle(&mut rec, (0, 0), radius, &color, true);
    let mut out = Vec::new();
    for op in rec.0 {
        match op {
            StampOp::Pixel((x, y), c) => out.push((x, y, quantised(c.alpha))),
            // `BitMapBackend::draw_line` of an opaque colour, stroke 1, parallel to an axis:
            // a horizontal one is `fill_rect_fast(from, (to.0 + 1, to.1 + 1))` (x from the
            // smaller to before the larger of from.0 and to.0 + 1), a vertical one
            // `fill_vertical_line_fast` (y from the smaller to the larger, both included)
            StampOp::Line((x0, y0), (x1, y1), c) => {
                if c.alpha < 1.0 || c.rgb != rgb {
                    return None;
                }
                if y0 == y1 {
                    for x in x0.min(x1 + 1)..x0.max(x1 + 1) {
                        out.push((x, y0, OPAQUE));
                    }
                } else if x0 == x1 {
                    for y in y0.min(y1)..=y0.max(y1) {
                        out.push((x0, y, OPAQUE));
                    }
                } else {
                    return None;
                }
            }
        }
    }
    Some(out)
}

/// A backend that records the calls made to it (only lines and pixels: what the circle
/// rasteriser calls).
struct Recorder(Vec<StampOp>);

impl DrawingBackend for Recorder {
    type ErrorType = std::convert::Infallible;

    fn get_size(&self) -> (u32, u32) {
        (u32::MAX, u32::MAX)
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.push(StampOp::Pixel(point, color));
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        // the rasteriser passes `&style.color()`: a colour, whose stroke is 1
        self.0.push(StampOp::Line(from, to, style.color()));
        Ok(())
    }
}

impl<'a> GlyphBitmap<'a> {
    /// An RGB bitmap over `buf` (3 bytes a pixel), as [`BitMapBackend::with_buffer`] (which
    /// panics if `buf` is too small: checked here too).
    pub(crate) fn with_buffer(buf: &'a mut [u8], size: (u32, u32)) -> Self {
        drop(BitMapBackend::with_buffer(buf, size));
        GlyphBitmap {
            buf,
            size,
            stamps: Vec::new(),
        }
    }

    /// plotters' bitmap backend over the buffer (holding no state of its own between calls).
    fn inner(&mut self) -> BitMapBackend<'_> {
        BitMapBackend::with_buffer(self.buf, self.size)
    }

    /// `RGBPixel::draw_pixel` of `rgb` at (x, y) inside the bitmap, weight `q` ([`quantised`]).
    #[inline]
    fn blend_pixel(&mut self, (x, y): (i32, i32), (r, g, b): (u8, u8, u8), q: u16) {
        let base = (y as usize * self.size.0 as usize + x as usize) * 3;
        let Some(px) = self.buf.get_mut(base..base + 3) else {
            return;
        };
        match q {
            OPAQUE => px.copy_from_slice(&[r, g, b]),
            0 => {}
            q => {
                let q = u64::from(q);
                blend(&mut px[0], r, q);
                blend(&mut px[1], g, q);
                blend(&mut px[2], b, q);
            }
        }
    }
}

type Error<'a> = DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

impl<'a> DrawingBackend for GlyphBitmap<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), Error<'a>> {
        self.inner().ensure_prepared()
    }

    fn present(&mut self) -> Result<(), Error<'a>> {
        self.inner().present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result<(), Error<'a>> {
        self.inner().draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.inner().draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        self.inner()
            .draw_rect(upper_left, bottom_right, style, fill)
    }

    /// `DrawingBackend::draw_path` (the bitmap backend's): a wide path is polygonised and
    /// filled, through [`GlyphBitmap::fill_polygon`].
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        if style.color().alpha == 0.0 || style.stroke_width() == 1 {
            return self.inner().draw_path(path, style);
        }
        let p: Vec<_> = path.into_iter().collect();
        let v = plotters_backend::rasterizer::polygonize(&p[..], style.stroke_width());
        self.fill_polygon(v, &style.color())
    }

    /// A filled opaque circle: the pixels of its [`Stamp`] about `center`, blended as the
    /// bitmap backend blends them; anything else as the bitmap backend draws it.
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        let color = style.color();
        if !fill || color.alpha != 1.0 {
            return self.inner().draw_circle(center, radius, style, fill);
        }
        let k = match self
            .stamps
            .iter()
            .position(|(r, rgb, _)| *r == radius && *rgb == color.rgb)
        {
            Some(k) => k,
            None => {
                self.stamps
                    .push((radius, color.rgb, stamp(radius, color.rgb)));
                self.stamps.len() - 1
            }
        };
        let Some(stamp) = self.stamps[k].2.take() else {
            return self.inner().draw_circle(center, radius, style, fill);
        };
        let (cx, cy) = center;
        let (w, h) = (self.size.0 as i32, self.size.1 as i32);
        for &(dx, dy, q) in &stamp {
            let (x, y) = (cx + dx, cy + dy);
            if x >= 0 && x < w && y >= 0 && y < h {
                self.blend_pixel((x, y), color.rgb, q);
            }
        }
        self.stamps[k].2 = Some(stamp);
        Ok(())
    }

    /// `DrawingBackend::fill_polygon` (the bitmap backend's), a vertex equal to the one before
    /// it left out: plotters' polygon rasteriser gives the edge between two equal vertices no
    /// sweep (`Edge::horizontal_sweep` of a zero-length edge is None) and keeps the other
    /// edges in their order (a stable sort), and the vertices' extent, first and last are the
    /// same, so the pixels are (a long run's band has a vertex per frame, most of them on a
    /// pixel already taken).
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        let mut v: Vec<BackendCoord> = vert.into_iter().collect();
        v.dedup();
        plotters_backend::rasterizer::fill_polygon(&mut self.inner(), &v[..], style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), Error<'a>> {
        self.inner().blit_bitmap(pos, size, src)
    }

    /// `DrawingBackend::draw_text` as plotters has it, the glyphs from the cache.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), Error<'a>> {
        let faces = match faces() {
            Some(f) if style.family().as_str() == FONT => f,
            _ => return self.inner().draw_text(text, style, pos),
        };
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let ((min_x, min_y), (max_x, max_y)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let trans = style.transform();
        let (w, h) = self.get_size();
        // FontDataInternal::draw: the glyphs of `text` at `size as f32`, kerned, each placed at
        // whole pixels
        let size = style.size();
        let face_no = face_index(style.style());
        let face = &faces[face_no as usize];
        let scaled = face.as_scaled(size as f32);
        let opaque = color.alpha == 1.0;
        let upright = matches!(trans, FontTransform::None);
        GLYPHS.with(|cache| {
            let mut cache = cache.borrow_mut();
            if cache.len() > MAX_GLYPHS {
                cache.clear();
            }
            let mut x_shift = 0f32;
            let mut prev: Option<GlyphId> = None;
            for c in text.chars() {
                let g = cache
                    .entry((face_no, (size as f32).to_bits(), c))
                    .or_insert_with(|| rasterise(face, size as f32, c));
                if let Some(p) = prev {
                    x_shift += scaled.kern(p, g.id);
                }
                prev = Some(g.id);
                if let Some((top, px, [x0, y0, x1, y1])) = &g.outline {
                    let y_shift = ((size as f32) / 2.0 + top) as i32;
                    let x_shift = x_shift as i32;
                    // upright opaque text whose glyph lies wholly inside the bitmap (nearly
                    // all of it): the same pixels and weights, placed by one offset, without
                    // a transform and a bounds check per pixel
                    let (ox, oy) = (pos.0 + x_shift + dx - min_x, pos.1 + y_shift + dy - min_y);
                    if upright
                        && opaque
                        && ox + x0 >= 0
                        && ox + x1 < w as i32
                        && oy + y0 >= 0
                        && oy + y1 < h as i32
                    {
                        for &(x, y, _, q) in px {
                            self.blend_pixel((ox + x, oy + y), color.rgb, q);
                        }
                    } else {
                        self.blend_glyph(
                            px,
                            &trans,
                            (x_shift + dx - min_x, y_shift + dy - min_y),
                            pos,
                            color,
                            opaque,
                        );
                    }
                }
                x_shift += g.advance;
            }
            Ok(())
        })
    }
}

impl GlyphBitmap<'_> {
    /// A glyph's covered pixels `px` at `shift` in the text's box, transformed and placed at
    /// `pos`, those inside the bitmap blended as the bitmap backend blends them.
    fn blend_glyph(
        &mut self,
        px: &[Covered],
        trans: &FontTransform,
        (sx, sy): (i32, i32),
        pos: BackendCoord,
        color: BackendColor,
        opaque: bool,
    ) {
        let (w, h) = self.size;
        for &(x, y, a, q) in px {
            let (x, y) = trans.transform(x + sx, y + sy);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                // the colour mixed with the coverage (`BackendColor::mix`), as the bitmap
                // backend blends it; an opaque colour's weight is cached
                let q = if opaque {
                    q
                } else {
                    quantised(color.mix(f64::from(a)).alpha)
                };
                self.blend_pixel((x, y), color.rgb, q);
            }
        }
    }
}
