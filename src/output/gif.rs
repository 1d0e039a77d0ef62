//! GIF: a pure serialiser. RGB frames in, the bytes of a looping animation out, every frame
//! indexed into one global palette (greys first, then the caller's colours and their blends).

use anyhow::{bail, Result};

/// One animation frame: `width × height` RGB pixels, row-major, and how long it shows.
pub struct GifFrame {
    /// RGB bytes, 3 per pixel.
    pub rgb: Vec<u8>,
    /// Display time in 1/100 s.
    pub delay_cs: u16,
}

/// A global palette of at most 256 colours: 192 greys, then the caller's colours (for
/// instance its line and band colours and their anti-aliased blends) in order.
pub struct Palette {
    rgb: Vec<[u8; 3]>,
    /// Nearest palette index for each 5-bit-per-channel colour.
    lut: Vec<u8>,
}

/// Number of greys at the start of every palette.
const GREYS: u32 = 192;

impl Palette {
    /// The greys and then `colours`; colours beyond the 256th are dropped.
    pub fn new(colours: &[[u8; 3]]) -> Palette {
        let mut rgb: Vec<[u8; 3]> = (0..GREYS)
            .map(|k| {
                let g = ((k * 255 + (GREYS - 1) / 2) / (GREYS - 1)) as u8;
                [g, g, g]
            })
            .collect();
        rgb.extend_from_slice(colours);
        rgb.truncate(256);
        let mut lut = vec![0u8; 32 * 32 * 32];
        for (k, slot) in lut.iter_mut().enumerate() {
            let q = |s: usize| ((s & 31) * 255 / 31) as i32;
            let (r, g, b) = (q(k >> 10), q(k >> 5), q(k));
            let mut best = (i32::MAX, 0);
            for (idx, p) in rgb.iter().enumerate() {
                let d =
                    (r - p[0] as i32).pow(2) + (g - p[1] as i32).pow(2) + (b - p[2] as i32).pow(2);
                if d < best.0 {
                    best = (d, idx);
                }
            }
            *slot = best.1 as u8;
        }
        Palette { rgb, lut }
    }

    fn index(&self, p: [u8; 3]) -> u8 {
        if p[0] == p[1] && p[1] == p[2] {
            return ((p[0] as u32 * (GREYS - 1) + 127) / 255) as u8;
        }
        let k = ((p[0] as usize >> 3) << 10) | ((p[1] as usize >> 3) << 5) | (p[2] as usize >> 3);
        self.lut[k]
    }
}

/// Encodes `frames` (each `width × height`) as an endlessly looping GIF with `palette`.
/// Frames are taken one at a time, so an animation need not be held in memory as RGB.
pub fn encode(
    width: u16,
    height: u16,
    palette: &Palette,
    frames: impl IntoIterator<Item = Result<GifFrame>>,
) -> Result<Vec<u8>> {
    let flat: Vec<u8> = palette.rgb.iter().flatten().copied().collect();
    let mut enc = gif::Encoder::new(Vec::new(), width, height, &flat)?;
    enc.set_repeat(gif::Repeat::Infinite)?;
    let n = usize::from(width) * usize::from(height);
    for frame in frames {
        let frame = frame?;
        if frame.rgb.len() != 3 * n {
            bail!(
                "GIF frame has {} bytes, expected {} ({width}x{height} RGB)",
                frame.rgb.len(),
                3 * n
            );
        }
        let idx: Vec<u8> = frame
            .rgb
            .chunks_exact(3)
            .map(|p| palette.index([p[0], p[1], p[2]]))
            .collect();
        let mut f = gif::Frame::from_indexed_pixels(width, height, idx, None);
        f.delay = frame.delay_cs;
        enc.write_frame(&f)?;
    }
    Ok(enc.into_inner()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_in_bytes_out() {
        let p = Palette::new(&[[0xD6, 0x27, 0x28], [0xD4, 0xE5, 0xF7]]);
        let frame = |c: u8| {
            Ok(GifFrame {
                rgb: vec![c; 4 * 3 * 3],
                delay_cs: 10,
            })
        };
        let bytes = encode(4, 3, &p, [frame(0), frame(255)]).unwrap();
        assert_eq!(&bytes[..6], b"GIF89a");
        assert!(encode(
            4,
            3,
            &p,
            [Ok(GifFrame {
                rgb: vec![0; 5],
                delay_cs: 1
            })]
        )
        .is_err());
        // greys map onto the grey ramp exactly at its ends
        assert_eq!(p.index([0, 0, 0]), 0);
        assert_eq!(p.index([255, 255, 255]), 191);
    }
}
