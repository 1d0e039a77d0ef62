//! PNG frames: an 8-bit sRGB view of a frame's grey levels (radiance over the radiance drawn
//! white, or the sensor's DN over its range), each camera pixel drawn as a block of screen
//! pixels, the centre pixel outlined in orange. A pure serialiser: bytes out, no file system.

use crate::pipeline::render::FrameImage;
use anyhow::Result;
use std::io::Cursor;

/// sRGB encoding of a linear value in [0, 1] to 8 bits.
pub fn srgb8(linear: f64) -> u8 {
    let v = linear.clamp(0.0, 1.0);
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// Screen pixels per camera pixel in the PNG view: at least 600 screen pixels across, at most
/// 16 per camera pixel.
pub fn png_scale(width: u32, height: u32) -> u32 {
    600u32.div_ceil(width.max(height)).clamp(1, 16)
}

/// Colour of the centre pixel's outline.
pub const OUTLINE: [u8; 3] = [255, 140, 0];

/// The PNG view of a frame: radiance `white_w_m2_sr` is drawn white; with `caption`, a strip
/// of text under the picture.
pub fn png_bytes(img: &FrameImage, white_w_m2_sr: f64, caption: Option<&str>) -> Result<Vec<u8>> {
    let grey: Vec<f64> = img.radiance.iter().map(|v| v / white_w_m2_sr).collect();
    png_bytes_grey(img.width, img.height, &grey, caption)
}

/// The PNG view of a `width`×`height` frame of linear grey levels (row-major, 0 black, 1 white,
/// clipped outside), sRGB-encoded; with `caption`, a strip of text under the picture.
pub fn png_bytes_grey(
    width: u32,
    height: u32,
    grey: &[f64],
    caption: Option<&str>,
) -> Result<Vec<u8>> {
    png_bytes_grey_scaled(width, height, grey, png_scale(width, height), caption)
}

/// [`png_bytes_grey`] with each camera pixel drawn as `scale`×`scale` screen pixels.
pub fn png_bytes_grey_scaled(
    width: u32,
    height: u32,
    grey: &[f64],
    scale: u32,
    caption: Option<&str>,
) -> Result<Vec<u8>> {
    anyhow::ensure!(scale >= 1, "the scale is at least 1");
    anyhow::ensure!(
        grey.len() == (width as usize) * (height as usize),
        "a {width}×{height} frame needs {} grey levels, got {}",
        width as usize * height as usize,
        grey.len()
    );
    let s = scale;
    let (w, h) = (width * s, height * s);
    let mut buf = image::RgbImage::new(w, h);
    for j in 0..height {
        for i in 0..width {
            let g = srgb8(grey[(j * width + i) as usize]);
            for dy in 0..s {
                for dx in 0..s {
                    buf.put_pixel(i * s + dx, j * s + dy, image::Rgb([g, g, g]));
                }
            }
        }
    }
    // the outline: a ring just outside the centre pixel's block
    let t = (s / 4).max(1) as i64;
    let (ci, cj) = (((width - 1) / 2 * s) as i64, ((height - 1) / 2 * s) as i64);
    let s = s as i64;
    for y in cj - t..cj + s + t {
        for x in ci - t..ci + s + t {
            let inside = x >= ci && x < ci + s && y >= cj && y < cj + s;
            if !inside && x >= 0 && y >= 0 && x < w as i64 && y < h as i64 {
                buf.put_pixel(x as u32, y as u32, image::Rgb(OUTLINE));
            }
        }
    }
    if let Some(text) = caption {
        let strip = crate::output::plot::caption_strip(w, text)?;
        let sh = strip.len() as u32 / (3 * w);
        let mut full = image::RgbImage::new(w, h + sh);
        image::imageops::replace(&mut full, &buf, 0, 0);
        let strip = image::RgbImage::from_raw(w, sh, strip)
            .ok_or_else(|| anyhow::anyhow!("caption strip has the wrong size"))?;
        image::imageops::replace(&mut full, &strip, 0, i64::from(h));
        buf = full;
    }
    let mut out = Cursor::new(Vec::new());
    buf.write_to(&mut out, image::ImageFormat::Png)?;
    Ok(with_srgb_chunk(out.into_inner()))
}

/// CRC-32 (ISO 3309, as PNG chunks use it).
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// Inserts an `sRGB` chunk (rendering intent perceptual) after IHDR, so viewers know the
/// grey levels are sRGB-encoded. Bytes that are not a PNG with IHDR first pass unchanged.
pub fn with_srgb_chunk(png: Vec<u8>) -> Vec<u8> {
    const IHDR_END: usize = 8 + 4 + 4 + 13 + 4;
    if png.len() < IHDR_END || &png[12..16] != b"IHDR" {
        return png;
    }
    let mut chunk = Vec::with_capacity(13);
    chunk.extend_from_slice(&1u32.to_be_bytes());
    chunk.extend_from_slice(b"sRGB\0");
    chunk.extend_from_slice(&crc32(b"sRGB\0").to_be_bytes());
    let mut out = Vec::with_capacity(png.len() + chunk.len());
    out.extend_from_slice(&png[..IHDR_END]);
    out.extend_from_slice(&chunk);
    out.extend_from_slice(&png[IHDR_END..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::exr::tests::image;

    #[test]
    fn png_outlines_the_centre_pixel_and_keeps_one_exposure() {
        let img = image();
        let bytes = png_bytes(&img, 1000.0, None).unwrap();
        let captioned = png_bytes(&img, 1000.0, Some("t = 1 s")).unwrap();
        let c = image::load_from_memory(&captioned).unwrap().to_rgb8();
        assert!(c.height() > 5 * png_scale(7, 5) && c.width() == 7 * png_scale(7, 5));
        let png = image::load_from_memory(&bytes).unwrap().to_rgb8();
        let s = png_scale(7, 5);
        assert_eq!(png.dimensions(), (7 * s, 5 * s));
        // centre pixel (3, 2): its block is grey, the ring around it orange
        let (cx, cy) = (3 * s, 2 * s);
        let g = srgb8(img.at(3, 2) / 1000.0);
        assert_eq!(png.get_pixel(cx + s / 2, cy + s / 2).0, [g, g, g]);
        assert_eq!(png.get_pixel(cx - 1, cy + s / 2).0, OUTLINE);
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(7.0), 255);
        // the sRGB chunk right after IHDR, with a valid CRC (the decoder above checked it)
        assert_eq!(&bytes[37..41], b"sRGB");
        assert_eq!(crc32(b"IEND"), 0xAE42_6082);
    }
}
