//! EXR frames: single-part scan-line OpenEXR, ZIP-compressed (lossless), 32-bit float channels
//! `Y` (pixel value = weighted mean radiance, W m⁻² sr⁻¹), `Y_residual` (the f64 value minus
//! `Y`, so that Y + Y_residual summed in f64 recovers the computed value to 4e-15),
//! `error_estimate` (W m⁻² sr⁻¹) and a 32-bit unsigned `evaluations` (radiance
//! evaluations spent on the pixel: 0 off the disk and on a uniform disk). The header holds
//! the scene, the frame's time and distance and the camera (see [`FrameMeta`]). A pure
//! serialiser: bytes out, no file system.

use crate::pipeline::render::FrameImage;
use anyhow::{anyhow, bail, Result};
use exr::prelude::*;
use std::io::Cursor;
/// What the EXR header says about the frame.
#[derive(Debug, Clone)]
pub struct FrameMeta {
    /// The run's name.
    pub scene: String,
    /// Index of the frame in the sequence.
    pub frame: u64,
    /// Time of the frame along the trajectory \[s\].
    pub time_s: f64,
    /// Distance from the body's centre to the pinhole \[m\].
    pub distance_m: f64,
    /// Radius of the body \[m\].
    pub radius_m: f64,
    /// Angular radius α of the body seen from the pinhole \[rad\].
    pub angular_radius_rad: f64,
    /// The centre pixel's regime ([`crate::camera::Regime::as_str`]).
    pub regime: String,
    /// Focal length \[m\].
    pub focal_length_m: f64,
    /// Pixel pitch \[m\].
    pub pixel_pitch_m: f64,
    /// The pixel weighting's configuration name.
    pub weighting: String,
    /// The surface (and Sun, if any) as JSON.
    pub surface: String,
    /// Label of the integrator that computed the pixels.
    pub integrator: String,
    /// The configuration file's text.
    pub config_toml: String,
}

/// UTF-8 text as an EXR text attribute (OpenEXR stores std::string bytes; the exr crate's
/// `Text::from` accepts Latin-1 only, and would panic on the config's µ and ≤).
fn text(s: &str) -> Text {
    Text::from_bytes_unchecked(SmallVec::from_slice(s.as_bytes()))
}

/// The EXR file of a frame.
pub fn exr_bytes(img: &FrameImage, meta: &FrameMeta) -> Result<Vec<u8>> {
    exr_bytes_with_sensor(img, meta, None)
}

/// What the sensor recorded over a frame, for the EXR channels `signal_e` (expected
/// photo-electrons after the PSF, f32) and `DN` (one noisy, quantised sample, u32).
pub struct SensorChannels<'a> {
    /// Expected photo-electrons per pixel after the PSF \[e⁻\].
    pub signal_e: &'a [f64],
    /// One noisy, quantised sample per pixel \[DN\].
    pub dn: &'a [f64],
    /// The frame's exposure time \[s\].
    pub exposure_s: f64,
}

/// The EXR file of a frame, with the sensor's channels when there is a sensor.
pub fn exr_bytes_with_sensor(
    img: &FrameImage,
    meta: &FrameMeta,
    sensor: Option<&SensorChannels>,
) -> Result<Vec<u8>> {
    let (w, h) = (img.width as usize, img.height as usize);
    let y: Vec<f32> = img.radiance.iter().map(|&v| v as f32).collect();
    let residual: Vec<f32> = img
        .radiance
        .iter()
        .zip(&y)
        .map(|(&v, &f)| (v - f as f64) as f32)
        .collect();
    let error: Vec<f32> = img.error.iter().map(|&e| e as f32).collect();
    let mut list = vec![
        AnyChannel::new("Y", FlatSamples::F32(y)),
        AnyChannel::new("Y_residual", FlatSamples::F32(residual)),
        AnyChannel::new("error_estimate", FlatSamples::F32(error)),
        AnyChannel::new("evaluations", FlatSamples::U32(img.evaluations.clone())),
    ];
    if let Some(s) = sensor {
        list.push(AnyChannel::new(
            "signal_e",
            FlatSamples::F32(s.signal_e.iter().map(|&v| v as f32).collect()),
        ));
        list.push(AnyChannel::new(
            "DN",
            FlatSamples::U32(s.dn.iter().map(|&v| v as u32).collect()),
        ));
    }
    let channels = AnyChannels::sort(SmallVec::from_vec(list));
    let layer_attributes = LayerAttributes {
        software_name: Some(text(&format!("lunacam {}", env!("CARGO_PKG_VERSION")))),
        comments: Some(text(&format!(
            "Y: pixel value (weighted mean radiance, {} weighting) in W m^-2 sr^-1; Y_residual: the computed f64 value minus Y; error_estimate: estimated absolute error, W m^-2 sr^-1; evaluations: radiance evaluations spent on the pixel. Scene {}, frame {}, t = {} s, camera {} m from the body's centre.",
            meta.weighting, meta.scene, meta.frame, meta.time_s, meta.distance_m
        ))),
        ..LayerAttributes::default()
    };
    let layer = Layer::new(
        (w, h),
        layer_attributes,
        Encoding {
            compression: Compression::ZIP16,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        },
        channels,
    );
    let mut image = Image::from_layer(layer);
    let other = &mut image.attributes.other;
    let mut put = |k: &str, v: AttributeValue| {
        other.insert(text(k), v);
    };
    put("scene", AttributeValue::Text(text(&meta.scene)));
    put(
        "frame",
        AttributeValue::I32(i32::try_from(meta.frame).unwrap_or(i32::MAX)),
    );
    put("time_s", AttributeValue::F64(meta.time_s));
    put("distance_m", AttributeValue::F64(meta.distance_m));
    put("radius_m", AttributeValue::F64(meta.radius_m));
    put(
        "angular_radius_rad",
        AttributeValue::F64(meta.angular_radius_rad),
    );
    put("regime", AttributeValue::Text(text(&meta.regime)));
    put("focal_length_m", AttributeValue::F64(meta.focal_length_m));
    put("pixel_pitch_m", AttributeValue::F64(meta.pixel_pitch_m));
    put("weighting", AttributeValue::Text(text(&meta.weighting)));
    put("surface", AttributeValue::Text(text(&meta.surface)));
    put("integrator", AttributeValue::Text(text(&meta.integrator)));
    put(
        "units",
        AttributeValue::Text(text(
            "Y, Y_residual, error_estimate: W m^-2 sr^-1 (radiance); evaluations: count",
        )),
    );
    if let Some(s) = sensor {
        put("exposure_s", AttributeValue::F64(s.exposure_s));
        put(
            "sensor_units",
            AttributeValue::Text(text(
                "signal_e: expected photo-electrons after the PSF (e-); DN: one noisy, quantised, clipped sample (digital numbers)",
            )),
        );
    }
    put("config_toml", AttributeValue::Text(text(&meta.config_toml)));
    let mut out = Cursor::new(Vec::new());
    image
        .write()
        .non_parallel()
        .to_buffered(&mut out)
        .map_err(|e| anyhow!("encoding the EXR frame: {e}"))?;
    let mut bytes = out.into_inner();
    canonical_attribute_order(&mut bytes)?;
    Ok(bytes)
}

/// Sort the header's attributes by name, in place. The exr crate keeps custom attributes in a
/// HashMap whose iteration order is random per process; sorting makes the file's bytes depend
/// on its content only. The header's length does not change, so the offset table after it
/// stays valid. Single-part files only (the kind written here).
fn canonical_attribute_order(bytes: &mut [u8]) -> Result<()> {
    if bytes.len() < 8 || bytes[0..4] != [0x76, 0x2f, 0x31, 0x01] {
        bail!("not an OpenEXR file");
    }
    if bytes[5] & 0x10 != 0 {
        bail!("multi-part EXR: attribute order left alone");
    }
    let start = 8;
    let mut pos = start;
    let mut attrs: Vec<(Vec<u8>, Vec<u8>)> = Vec::new();
    let cstr = |b: &[u8], p: usize| -> Result<usize> {
        b[p..]
            .iter()
            .position(|&c| c == 0)
            .map(|n| p + n)
            .ok_or_else(|| anyhow!("truncated EXR header"))
    };
    while bytes.get(pos).is_some_and(|&c| c != 0) {
        let name_end = cstr(bytes, pos)?;
        let type_end = cstr(bytes, name_end + 1)?;
        let size_at = type_end + 1;
        let size = i32::from_le_bytes(
            bytes
                .get(size_at..size_at + 4)
                .ok_or_else(|| anyhow!("truncated EXR header"))?
                .try_into()?,
        );
        let end = size_at + 4 + usize::try_from(size)?;
        if end > bytes.len() {
            bail!("truncated EXR header");
        }
        attrs.push((bytes[pos..name_end].to_vec(), bytes[pos..end].to_vec()));
        pos = end;
    }
    attrs.sort();
    let mut p = start;
    for (_, raw) in &attrs {
        bytes[p..p + raw.len()].copy_from_slice(raw);
        p += raw.len();
    }
    debug_assert_eq!(p, pos);
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::pipeline::render::FrameStats;

    pub(crate) fn image() -> FrameImage {
        let (w, h) = (7u32, 5u32);
        let n = (w * h) as usize;
        FrameImage {
            width: w,
            height: h,
            radiance: (0..n).map(|k| 100.0 / 3.0 * k as f64 + 1e-9).collect(),
            error: (0..n).map(|k| k as f64 * 1e-12).collect(),
            evaluations: (0..n as u32).collect(),
            stats: FrameStats::default(),
        }
    }

    fn meta() -> FrameMeta {
        FrameMeta {
            scene: "t".into(),
            frame: 12,
            time_s: 1234.5,
            distance_m: 2.5e9,
            radius_m: 1737.4e3,
            angular_radius_rad: 1e-3,
            regime: "plateau".into(),
            focal_length_m: 0.05,
            pixel_pitch_m: 1e-5,
            weighting: "irradiance".into(),
            surface: "uniform".into(),
            integrator: "exact".into(),
            config_toml: "# 10 µm, d ≤ 1e10 m\nname = \"t\"\n".into(),
        }
    }

    #[test]
    fn exr_reads_back_bit_exact_with_its_header() {
        let img = image();
        let bytes = exr_bytes(&img, &meta()).unwrap();
        let read = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(Cursor::new(&bytes))
            .unwrap();
        let layer = &read.layer_data[0];
        assert_eq!(layer.size, Vec2(7, 5));
        let ch = |name: &str| {
            layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name == *name)
                .unwrap_or_else(|| panic!("channel {name}"))
        };
        let FlatSamples::F32(y) = &ch("Y").sample_data else {
            panic!("Y is f32")
        };
        let FlatSamples::F32(res) = &ch("Y_residual").sample_data else {
            panic!("Y_residual is f32")
        };
        let FlatSamples::U32(ev) = &ch("evaluations").sample_data else {
            panic!("evaluations is u32")
        };
        for k in 0..img.radiance.len() {
            assert_eq!(y[k].to_bits(), (img.radiance[k] as f32).to_bits());
            let back = y[k] as f64 + res[k] as f64;
            assert!(
                (back - img.radiance[k]).abs() <= 4e-15 * img.radiance[k],
                "{k}"
            );
            assert_eq!(ev[k], img.evaluations[k]);
        }
        // a reader may file custom attributes under the image or the layer
        let get = |k: &str| {
            read.attributes
                .other
                .get(&text(k))
                .or_else(|| layer.attributes.other.get(&text(k)))
                .unwrap_or_else(|| panic!("attribute {k}"))
        };
        assert_eq!(get("time_s"), &AttributeValue::F64(1234.5));
        assert_eq!(get("distance_m"), &AttributeValue::F64(2.5e9));
        assert_eq!(get("frame"), &AttributeValue::I32(12));
        assert_eq!(get("scene"), &AttributeValue::Text(text("t")));
        let AttributeValue::Text(cfg) = get("config_toml") else {
            panic!("config_toml is text")
        };
        assert_eq!(
            std::str::from_utf8(cfg.bytes()).unwrap(),
            meta().config_toml
        );
        // the same image gives the same bytes (attribute order is canonical)
        assert_eq!(bytes, exr_bytes(&img, &meta()).unwrap());
    }
}
