//! The SVG figures' backend: plotters' `SVGBackend` (plotters-svg 0.3.7, without its `image`
//! and `debug` features, as lunacam builds it), written again element for element, the same
//! bytes, with less formatting work.
//!
//! plotters-svg builds each attribute with `format!` (a `String` per number, per colour, per
//! opacity, per list of points, each then copied character by character through its XML
//! escape) before it writes the element. Measured by callgrind on configs/lander-camera.toml
//! with 2000 frames, curve.svg's DN panel alone (its ±1σ band, mean line and dots: a few
//! thousand points) was 11.8 M instructions, most of them in `core::fmt`. [`FastSvg`] writes
//! the same text straight into the document: integers by hand, a colour's six hex digits by
//! table, an opacity through `Display` once per distinct value (kept), and the XML escape
//! only for values that can hold a character it changes (text, the font family). The
//! embedded font's name is written with its fallbacks (`super::svg_font_fallbacks`, which
//! plotters' document needs afterwards). A unit test draws every figure with both backends
//! and compares the documents byte for byte.

use plotters_backend::{
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, FontTransform,
};
use std::fmt::Write as _;
use std::io::Error;

/// The tags plotters-svg writes (the ones left open are closed by [`FastSvg::present`]).
#[derive(Clone, Copy)]
enum Tag {
    Svg,
    Text,
}

impl Tag {
    fn name(self) -> &'static str {
        match self {
            Tag::Svg => "svg",
            Tag::Text => "text",
        }
    }
}

/// plotters' SVG backend over a `String`, byte for byte (see the module's text).
pub(crate) struct FastSvg<'a> {
    buf: &'a mut String,
    size: (u32, u32),
    tag_stack: Vec<Tag>,
    saved: bool,
    /// The last opacity written: its bits and its text (`format!("{}", alpha)`).
    opacity: (u64, String),
    /// A list of points' bytes, gathered before they are written.
    scratch: Vec<u8>,
}

/// XML escape of `value` into `buf`, as plotters-svg's `escape_and_push`.
fn escape_and_push(buf: &mut String, value: &str) {
    if !value
        .bytes()
        .any(|b| matches!(b, b'<' | b'>' | b'&' | b'"' | b'\''))
    {
        buf.push_str(value);
        return;
    }
    value.chars().for_each(|c| match c {
        '<' => buf.push_str("&lt;"),
        '>' => buf.push_str("&gt;"),
        '&' => buf.push_str("&amp;"),
        '"' => buf.push_str("&quot;"),
        '\'' => buf.push_str("&apos;"),
        other => buf.push(other),
    });
}

/// `format!("{}", v)` of an i32 appended to `buf`.
#[inline]
fn push_i32(buf: &mut String, v: i32) {
    let mut digits = [0u8; 11];
    let mut i = crate::numeric::fmt::digits_before(&mut digits, 11, u64::from(v.unsigned_abs()));
    if v < 0 {
        i -= 1;
        digits[i] = b'-';
    }
    // ASCII digits and a sign
    buf.push_str(std::str::from_utf8(&digits[i..]).unwrap_or_default());
}

/// `format!("{}", v)` of an i32 appended to `buf` as bytes, a digit at a time.
#[inline]
fn push_i32_bytes(buf: &mut Vec<u8>, v: i32) {
    if v < 0 {
        buf.push(b'-');
    }
    let n = v.unsigned_abs();
    let mut p = 1u32;
    while p <= n / 10 {
        p *= 10;
    }
    loop {
        buf.push(b'0' + (n / p % 10) as u8);
        if p == 1 {
            break;
        }
        p /= 10;
    }
}

/// `format!("{}", v)` of a u32 appended to `buf`.
#[inline]
fn push_u32(buf: &mut String, v: u32) {
    let mut digits = [0u8; 10];
    let i = crate::numeric::fmt::digits_before(&mut digits, 10, u64::from(v));
    buf.push_str(std::str::from_utf8(&digits[i..]).unwrap_or_default());
}

/// plotters-svg's `make_svg_color`: `#RRGGBB`, upper-case hex.
#[inline]
fn push_color(buf: &mut String, color: BackendColor) {
    const HEX: &[u8; 16] = b"0123456789ABCDEF";
    let (r, g, b) = color.rgb;
    let mut s = [b'#'; 7];
    for (k, c) in [r, g, b].into_iter().enumerate() {
        s[1 + 2 * k] = HEX[(c >> 4) as usize];
        s[2 + 2 * k] = HEX[(c & 15) as usize];
    }
    buf.push_str(std::str::from_utf8(&s).unwrap_or_default());
}

impl<'a> FastSvg<'a> {
    /// A document `size` px over `buf`, as `SVGBackend::with_string` (the `<svg>` tag written
    /// now).
    pub(crate) fn with_string(buf: &'a mut String, size: (u32, u32)) -> Self {
        let mut s = FastSvg {
            buf,
            size,
            tag_stack: Vec::new(),
            saved: false,
            opacity: (f64::NAN.to_bits(), String::new()),
            scratch: Vec::new(),
        };
        s.buf.push_str("<svg width=\"");
        push_u32(s.buf, size.0);
        s.buf.push_str("\" height=\"");
        push_u32(s.buf, size.1);
        s.buf.push_str("\" viewBox=\"0 0 ");
        push_u32(s.buf, size.0);
        s.buf.push(' ');
        push_u32(s.buf, size.1);
        s.buf.push_str("\" xmlns=\"http://www.w3.org/2000/svg\">\n");
        s.tag_stack.push(Tag::Svg);
        s
    }

    /// ` name="` … the attribute's opening.
    #[inline]
    fn attr(&mut self, name: &str) {
        self.buf.push(' ');
        self.buf.push_str(name);
        self.buf.push_str("=\"");
    }

    /// A shape's opacity, then its fill and stroke as plotters-svg writes them: the colour as
    /// fill and no stroke when `fill`, else no fill and the colour as stroke.
    #[inline]
    fn attr_paint(&mut self, color: BackendColor, fill: bool) {
        self.attr_opacity(color);
        if fill {
            self.attr_color("fill", color);
            self.attr_str("stroke", "none");
        } else {
            self.attr_str("fill", "none");
            self.attr_color("stroke", color);
        }
    }

    /// ` name="…"` with the value written by `value`.
    #[inline]
    fn attr_with(&mut self, name: &str, value: impl FnOnce(&mut String)) {
        self.attr(name);
        value(self.buf);
        self.buf.push('"');
    }

    #[inline]
    fn attr_i32(&mut self, name: &str, v: i32) {
        self.attr_with(name, |b| push_i32(b, v));
    }

    #[inline]
    fn attr_u32(&mut self, name: &str, v: u32) {
        self.attr_with(name, |b| push_u32(b, v));
    }

    #[inline]
    fn attr_str(&mut self, name: &str, v: &str) {
        self.attr_with(name, |b| b.push_str(v));
    }

    #[inline]
    fn attr_color(&mut self, name: &str, color: BackendColor) {
        self.attr_with(name, |b| push_color(b, color));
    }

    /// plotters-svg's `make_svg_opacity` (`format!("{}", alpha)`), the text kept for the next
    /// element of the same opacity.
    #[inline]
    fn attr_opacity(&mut self, color: BackendColor) {
        let bits = color.alpha.to_bits();
        if self.opacity.0 != bits {
            self.opacity.1.clear();
            let _ = write!(self.opacity.1, "{}", color.alpha);
            self.opacity.0 = bits;
        }
        self.attr("opacity");
        self.buf.push_str(&self.opacity.1);
        self.buf.push('"');
    }

    /// ` points="x,y x,y … "`: the list's bytes gathered first (digits one by one, no
    /// string per number), then checked as text once.
    #[inline]
    fn attr_points<I: IntoIterator<Item = BackendCoord>>(&mut self, path: I) {
        self.attr("points");
        let s = &mut self.scratch;
        s.clear();
        for (x, y) in path {
            push_i32_bytes(s, x);
            s.push(b',');
            push_i32_bytes(s, y);
            s.push(b' ');
        }
        // ASCII only: digits, signs, commas and spaces
        self.buf
            .push_str(std::str::from_utf8(s).unwrap_or_default());
        self.buf.push('"');
    }

    #[inline]
    fn open(&mut self, tag: &str) {
        self.buf.push('<');
        self.buf.push_str(tag);
    }

    /// An element closed in its tag.
    #[inline]
    fn close_empty(&mut self) {
        self.buf.push_str("/>\n");
    }

    fn close_tag(&mut self) -> bool {
        if let Some(tag) = self.tag_stack.pop() {
            self.buf.push_str("</");
            self.buf.push_str(tag.name());
            self.buf.push_str(">\n");
            return true;
        }
        false
    }
}

type Result2 = Result<(), DrawingErrorKind<Error>>;

impl DrawingBackend for FastSvg<'_> {
    type ErrorType = Error;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result2 {
        Ok(())
    }

    fn present(&mut self) -> Result2 {
        if !self.saved {
            while self.close_tag() {}
            self.saved = true;
        }
        Ok(())
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result2 {
        if color.alpha == 0.0 {
            return Ok(());
        }
        self.open("rect");
        self.attr_i32("x", point.0);
        self.attr_i32("y", point.1);
        self.attr_str("width", "1");
        self.attr_str("height", "1");
        self.attr_str("stroke", "none");
        self.attr_opacity(color);
        self.attr_color("fill", color);
        self.close_empty();
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result2 {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        self.open("line");
        self.attr_opacity(color);
        self.attr_color("stroke", color);
        self.attr_u32("stroke-width", style.stroke_width());
        self.attr_i32("x1", from.0);
        self.attr_i32("y1", from.1);
        self.attr_i32("x2", to.0);
        self.attr_i32("y2", to.1);
        self.close_empty();
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result2 {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        self.open("rect");
        self.attr_i32("x", upper_left.0);
        self.attr_i32("y", upper_left.1);
        self.attr_i32("width", bottom_right.0 - upper_left.0);
        self.attr_i32("height", bottom_right.1 - upper_left.1);
        self.attr_paint(color, fill);
        self.close_empty();
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result2 {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        self.open("polyline");
        self.attr_str("fill", "none");
        self.attr_opacity(color);
        self.attr_color("stroke", color);
        self.attr_u32("stroke-width", style.stroke_width());
        self.attr_points(path);
        self.close_empty();
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result2 {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        self.open("polygon");
        self.attr_opacity(color);
        self.attr_color("fill", color);
        self.attr_points(path);
        self.close_empty();
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result2 {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        self.open("circle");
        self.attr_i32("cx", center.0);
        self.attr_i32("cy", center.1);
        self.attr_u32("r", radius);
        self.attr_paint(color, fill);
        self.attr_u32("stroke-width", style.stroke_width());
        self.close_empty();
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result2 {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let (x0, y0) = pos;
        let text_anchor = match style.anchor().h_pos {
            HPos::Left => "start",
            HPos::Right => "end",
            HPos::Center => "middle",
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => "0.76em",
            VPos::Center => "0.5ex",
            VPos::Bottom => "-0.5ex",
        };
        self.open("text");
        self.attr_i32("x", x0);
        self.attr_i32("y", y0);
        self.attr_str("dy", dy);
        self.attr_str("text-anchor", text_anchor);
        self.attr("font-family");
        let family = style.family();
        if family.as_str() == super::text::FONT {
            // what `svg_font_fallbacks` made of the embedded font's name after plotters wrote
            // it (`font-family="<FONT>"` → `font-family="<SVG_FONT_FAMILY>"`), written at once:
            // no pass over the whole document
            self.buf.push_str(super::text::SVG_FONT_FAMILY);
        } else {
            escape_and_push(self.buf, family.as_str());
        }
        self.buf.push('"');
        self.attr("font-size");
        let _ = write!(self.buf, "{}", style.size() / 1.24);
        self.buf.push('"');
        self.attr_opacity(color);
        self.attr_color("fill", color);
        match style.style() {
            FontStyle::Normal => {}
            FontStyle::Bold => self.attr_str("font-weight", "bold"),
            other => {
                self.attr("font-style");
                escape_and_push(self.buf, other.as_str());
                self.buf.push('"');
            }
        }
        let angle = match style.transform() {
            FontTransform::Rotate90 => Some("90"),
            FontTransform::Rotate180 => Some("180"),
            FontTransform::Rotate270 => Some("270"),
            _ => None,
        };
        if let Some(a) = angle {
            self.attr("transform");
            self.buf.push_str("rotate(");
            self.buf.push_str(a);
            self.buf.push_str(", ");
            push_i32(self.buf, x0);
            self.buf.push_str(", ");
            push_i32(self.buf, y0);
            self.buf.push_str(")\"");
        }
        self.buf.push_str(">\n");
        self.tag_stack.push(Tag::Text);
        escape_and_push(self.buf, text);
        self.buf.push('\n');
        self.close_tag();
        Ok(())
    }
}

impl Drop for FastSvg<'_> {
    fn drop(&mut self) {
        if !self.saved {
            let _ = self.present();
        }
    }
}
