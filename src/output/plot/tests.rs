//! Tests of the plot toolkit and its figures.

use super::axes::log_ticks;
use super::geom::clip_segment;
use super::text::{log_tick_label, slope_label, FONT};
use super::{convergence_png, convergence_svg, ConvergencePanel, ConvergenceSeries};
use super::{curve_png, curve_svg, CurvePlot};
use crate::camera::Regime;

const PNG_SIG: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
const R: f64 = 1.7374e6;

struct Synth {
    d: Vec<f64>,
    t: Vec<f64>,
    v: Vec<f64>,
    reg: Vec<Regime>,
    pe: f64,
    fs: f64,
}

fn synth(n: usize) -> Synth {
    let pe = R * 2f64.sqrt() * 2500.0;
    let fs = R * 5000.0;
    let (l0, l1) = ((R * (1.0 + 1e-3)).ln(), (R * 1e6).ln());
    let mut s = Synth {
        d: Vec::new(),
        t: Vec::new(),
        v: Vec::new(),
        reg: Vec::new(),
        pe,
        fs,
    };
    for i in 0..n {
        let f = if n > 1 {
            i as f64 / (n - 1) as f64
        } else {
            0.0
        };
        let d = (l0 + f * (l1 - l0)).exp();
        let fall = 100.0 * (fs / d).powi(2);
        let (v, r) = if d <= pe {
            (100.0, Regime::Plateau)
        } else if d >= fs {
            (fall, Regime::Falloff)
        } else {
            let u = (d.ln() - pe.ln()) / (fs.ln() - pe.ln());
            let w = u * u * (3.0 - 2.0 * u);
            (
                10f64.powf((1.0 - w) * 2.0 + w * fall.log10()),
                Regime::Transition,
            )
        };
        s.d.push(d);
        s.t.push((d - s.d[0]) / 1.0e4);
        s.v.push(v);
        s.reg.push(r);
    }
    s
}

fn plot<'a>(s: &'a Synth, exact: Option<&'a [f64]>) -> CurvePlot<'a> {
    CurvePlot {
        title: "lecture: uniform Moon, irradiance weighting".into(),
        subtitle: "f = 50 mm, pitch = 10 µm, R = 1737.4 km".into(),
        distance_m: &s.d,
        time_s: &s.t,
        value: &s.v,
        exact,
        regime: &s.reg,
        radius_m: R,
        plateau_end_distance_m: s.pe,
        falloff_start_distance_m: s.fs,
        value_label: "pixel radiance [W m⁻² sr⁻¹]".into(),
        secondary: Some(("luminance [cd m⁻²]".into(), 93.0)),
        altitude_axis: false,
        plateau_inset: false,
        sensor: None,
    }
}

fn both(p: &CurvePlot) {
    let png = curve_png(p, 800, 500).expect("png");
    assert_eq!(&png[..8], &PNG_SIG);
    let svg = curve_svg(p, 800, 500).expect("svg");
    assert!(svg.contains("<svg"));
}

#[test]
fn curve_full() {
    let s = synth(400);
    let exact = s.v.clone();
    let p = plot(&s, Some(&exact));
    let png = curve_png(&p, 1600, 1000).unwrap();
    assert_eq!(&png[..8], &PNG_SIG);
    let svg = curve_svg(&p, 1600, 1000).unwrap();
    assert!(svg.contains("<svg") && svg.contains(FONT));
    // the legend says what the curve does in each band (describe.rs), names only where true
    let words = super::curve_band_words(&p);
    assert_eq!(words.len(), 3);
    for w in &words {
        assert!(svg.contains(&w.legend()), "{}", w.legend());
    }
    assert!(svg.contains("plateau: constant") && svg.contains("falloff: falls as 1/d²"));
    assert!(
        !svg.contains(">transition<"),
        "a name where the curve's words belong"
    );
    // Portrait: the panels are stacked.
    let png = curve_png(&p, 700, 1000).unwrap();
    assert_eq!(&png[..8], &PNG_SIG);
}

#[test]
fn the_png_holds_the_drawn_pixels() {
    // the encoder's filter and compression change the bytes, never a pixel: curve.png decodes
    // to the bitmap drawn (on a white page: the bitmap starts white, nothing fills it again)
    let s = synth(400);
    let exact = s.v.clone();
    let p = plot(&s, Some(&exact));
    let png = curve_png(&p, 1600, 1000).unwrap();
    let drawn = super::render_rgb(1600, 1000, |root, st| {
        super::curve::draw_curve(root, &p, st)
    })
    .unwrap();
    let decoded = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    assert_eq!(decoded.dimensions(), (1600, 1000));
    assert!(
        decoded.as_raw() == &drawn,
        "curve.png is not the drawn bitmap"
    );
    assert_eq!(&drawn[..3], &[255, 255, 255], "the page is white");
    let inked = drawn.iter().filter(|&&b| b != 255).count();
    assert!(inked > 10_000, "{inked} bytes drawn: the figure is there");
}

/// A figure drawn on plotters' own bitmap backend, its text glyph by glyph (what
/// [`super::render_rgb`] draws with cached glyphs).
fn plotters_rgb<F>(width: u32, height: u32, draw: F) -> Vec<u8>
where
    F: for<'b> FnOnce(
        &plotters::prelude::DrawingArea<
            plotters::prelude::BitMapBackend<'b>,
            plotters::coord::Shift,
        >,
        &super::style::Sty,
    ) -> anyhow::Result<()>,
{
    use plotters::prelude::*;
    super::text::ensure_font().unwrap();
    let st = super::style::Sty::new(width, height);
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        draw(&root, &st).unwrap();
        root.present().unwrap();
    }
    buf
}

/// A DN curve of `n` frames falling from full scale to the bias, and its ±1σ (√DN).
fn dn_curve(n: usize) -> (Vec<f64>, Vec<f64>) {
    let dn: Vec<f64> = (0..n)
        .map(|i| (4095.0 - 9.0 * i as f64).max(100.0))
        .collect();
    let sigma = dn.iter().map(|d| d.sqrt()).collect();
    (dn, sigma)
}

/// The DN panel's series for `s` (saturation at frame 40, SNR = 1 at frame 300).
fn dn_series<'a>(s: &Synth, dn: &'a [f64], sigma: &'a [f64]) -> super::DnSeries<'a> {
    super::DnSeries {
        dn,
        dn_mean: dn,
        sigma_dn: sigma,
        full_scale_dn: 4095.0,
        noise_floor_dn: 104.0,
        saturation_distance_m: Some(s.d[40]),
        snr1_distance_m: Some(s.d[300]),
    }
}

#[test]
fn cached_glyphs_draw_the_pixels_plotters_draws() {
    // the curve figure (landscape with a secondary axis, portrait, with a DN panel: rotated
    // axis titles, bold titles, sizes fitted to the width, boxed labels) and the convergence
    // figure, each drawn twice: glyphs from the cache (one cold pass, then warm) and plotters'
    // own text; the bitmaps are the same byte for byte
    let s = synth(400);
    let exact = s.v.clone();
    let (dn, sigma) = dn_curve(400);
    let mut with_dn = plot(&s, Some(&exact));
    with_dn.sensor = Some(dn_series(&s, &dn, &sigma));
    let plain = plot(&s, None);
    for (p, w, h) in [
        (&with_dn, 1600, 1000),
        (&plain, 700, 1000),
        (&with_dn, 800, 500),
    ] {
        let want = plotters_rgb(w, h, |root, st| super::curve::draw_curve(root, p, st));
        for pass in 0..2 {
            let got =
                super::render_rgb(w, h, |root, st| super::curve::draw_curve(root, p, st)).unwrap();
            assert!(got == want, "curve {w}x{h}, pass {pass}: the text differs");
        }
    }
    let panels = conv_panels();
    let want = plotters_rgb(1600, 900, |root, st| {
        super::convergence::draw_convergence(root, "convergence", &panels, st)
    });
    let got = super::render_rgb(1600, 900, |root, st| {
        super::convergence::draw_convergence(root, "convergence", &panels, st)
    })
    .unwrap();
    assert!(got == want, "convergence: the text differs");
    let inked = want.iter().filter(|&&b| b != 255).count();
    assert!(inked > 10_000, "{inked} bytes drawn: the figure is there");
}

#[test]
fn curve_degenerate() {
    // One frame.
    let s = synth(1);
    both(&plot(&s, None));
    // No frames at all.
    let s0 = synth(0);
    both(&plot(&s0, None));
    // All frames in one regime, all values equal, t = 0 first.
    let mut s = synth(50);
    for i in 0..s.v.len() {
        s.v[i] = 42.0;
        s.reg[i] = Regime::Plateau;
    }
    both(&plot(&s, None));
    // All falloff, with a dark (zero) frame, negative and NaN values,
    // values down to 1e-30 and a secondary factor that is unusable.
    let mut s = synth(60);
    for i in 0..s.v.len() {
        s.reg[i] = Regime::Falloff;
        s.v[i] = 10f64.powf(3.0 - 33.0 * i as f64 / 59.0);
    }
    s.v[5] = 0.0;
    s.v[6] = -1.0;
    s.v[7] = f64::NAN;
    let mut p = plot(&s, None);
    p.secondary = Some(("x".into(), 0.0));
    both(&p);
    // Mismatched lengths, a zero radius and nonsense boundaries.
    let mut p = plot(&s, Some(&s.v[..3]));
    p.regime = &s.reg[..10];
    p.radius_m = 0.0;
    p.plateau_end_distance_m = f64::NAN;
    p.falloff_start_distance_m = -1.0;
    both(&p);
    // All times zero.
    let mut s = synth(10);
    s.t.iter_mut().for_each(|t| *t = 0.0);
    both(&plot(&s, None));
}

#[test]
fn curve_hostile_inputs() {
    // Extreme magnitudes, infinities, an approaching camera, negative
    // times and regimes that flip back and forth; smallest figure size.
    let mut s = synth(40);
    s.d.reverse();
    s.v[0] = 1e300;
    s.v[1] = 1e-300;
    s.v[2] = f64::INFINITY;
    s.t[3] = -5.0;
    s.t[4] = f64::NAN;
    for (i, r) in s.reg.iter_mut().enumerate() {
        *r = [Regime::Falloff, Regime::Plateau, Regime::Transition][i % 3];
    }
    let p = plot(&s, Some(&s.v));
    for (w, h) in [(240, 180), (2400, 1500)] {
        assert_eq!(&curve_png(&p, w, h).unwrap()[..8], &PNG_SIG);
        assert!(curve_svg(&p, w, h).unwrap().contains("<svg"));
    }
    let panels = vec![ConvergencePanel {
        regime: "falloff".into(),
        series: vec![ConvergenceSeries {
            method: "odd".into(),
            wall_s: vec![f64::NAN, -1.0, 0.0, 1e-9, 1e9],
            rel_error: vec![1.0, f64::INFINITY, -0.5, 0.0, 1e-300],
            guide_slope: Some(f64::NAN),
        }],
    }];
    assert_eq!(
        &convergence_png("x", &panels, 240, 180).unwrap()[..8],
        &PNG_SIG
    );
}

#[test]
fn too_small_is_an_error() {
    let s = synth(10);
    assert!(curve_png(&plot(&s, None), 10, 10).is_err());
    assert!(convergence_svg("x", &[], 0, 0).is_err());
}

fn conv_panels() -> Vec<ConvergencePanel> {
    let mk = |m: &str, t0: f64, e0: f64, s: f64, g: Option<f64>| {
        let wall: Vec<f64> = (0..8).map(|k| t0 * 2f64.powi(k)).collect();
        let err = wall.iter().map(|t| e0 * (t / t0).powf(s)).collect();
        ConvergenceSeries {
            method: m.into(),
            wall_s: wall,
            rel_error: err,
            guide_slope: g,
        }
    };
    ["plateau", "transition", "falloff"]
        .iter()
        .map(|r| ConvergencePanel {
            regime: r.to_string(),
            series: vec![
                mk("random", 1e-4, 1e-2, -0.5, Some(-0.5)),
                mk("sobol", 1e-4, 1e-2, -1.0, Some(-1.0)),
                ConvergenceSeries {
                    method: "closed form".into(),
                    wall_s: vec![2e-6, 3e-6],
                    rel_error: vec![0.0, 0.0],
                    guide_slope: None,
                },
            ],
        })
        .collect()
}

#[test]
fn convergence_full_and_degenerate() {
    let p = conv_panels();
    let png = convergence_png("convergence", &p, 1600, 900).unwrap();
    assert_eq!(&png[..8], &PNG_SIG);
    let svg = convergence_svg("convergence", &p, 1600, 900).unwrap();
    assert!(svg.contains("<svg") && svg.contains("error = 0"));
    // No panels, an empty panel, an empty series, a single point.
    for panels in [
        Vec::new(),
        vec![ConvergencePanel::default()],
        vec![ConvergencePanel {
            regime: "plateau".into(),
            series: vec![
                ConvergenceSeries::default(),
                ConvergenceSeries {
                    method: "one".into(),
                    wall_s: vec![1e-3],
                    rel_error: vec![1e-30],
                    guide_slope: Some(-0.5),
                },
            ],
        }],
    ] {
        let png = convergence_png("t", &panels, 800, 450).unwrap();
        assert_eq!(&png[..8], &PNG_SIG);
        assert!(convergence_svg("t", &panels, 800, 450)
            .unwrap()
            .contains("<svg"));
    }
}

#[test]
fn ticks_and_labels() {
    let t = log_ticks(-30.0, 3.0, 8);
    assert!(t.decades && t.major.len() >= 2 && t.major.len() <= 8);
    assert_eq!(log_tick_label(-30.0, true), "10⁻³⁰");
    assert_eq!(log_tick_label(3.0, true), "10³");
    assert_eq!(log_tick_label(2f64.log10() + 1.0, false), "20");
    assert_eq!(log_tick_label(2.0, false), "100");
    assert_eq!(log_tick_label(5f64.log10() - 7.0, false), "5×10⁻⁷");
    let t = log_ticks(1.5, 2.5, 8);
    assert!(!t.decades && t.major.len() >= 3);
    assert_eq!(slope_label(-0.5), "slope −1/2");
    assert_eq!(slope_label(-1.0), "slope −1");
    assert_eq!(slope_label(-0.75), "slope −3/4");
    let rect = (0.0, 1.0, 0.0, 1.0);
    assert!(clip_segment((-1.0, 0.5), (2.0, 0.5), rect).is_some());
    assert!(clip_segment((-1.0, 2.0), (2.0, 2.0), rect).is_none());
}

#[test]
fn altitude_keeps_every_digit_near_the_surface() {
    use super::curve::altitude_km;
    assert_eq!(altitude_km(R + 1.0, R), 1e-3);
    // k units in the last place of R above the surface (k·2.3×10⁻¹⁰ m): exact, where
    // (d/R − 1)·R would lose the low digits to cancellation
    let ulp = f64::from_bits(R.to_bits() + 1) - R;
    for k in [1u64, 7, 12345, 1 << 30] {
        let d = f64::from_bits(R.to_bits() + k);
        assert_eq!(altitude_km(d, R) * 1e3, k as f64 * ulp, "k = {k}");
        assert_ne!(
            (d / R - 1.0) * R,
            k as f64 * ulp,
            "k = {k}: d/R − 1 cancels"
        );
    }
    assert_eq!(altitude_km(3.0 * R, R), 2.0 * R / 1e3);
}

#[test]
fn the_inset_goes_where_it_covers_no_curve() {
    use super::geom::{box_hits, boxes_overlap};
    use super::inset::place_inset;
    let plot = [100, 50, 600, 500];
    // a plateau along the top and a fall down the right: the lower left is free
    let lines = vec![vec![(100.0, 80.0), (500.0, 80.0), (700.0, 550.0)]];
    let label = [300, 500, 150, 40];
    let b = place_inset(plot, &lines, &[label], 8, 0).expect("a free place");
    assert_eq!(box_hits(&b, &lines, 8), 0, "{b:?}");
    assert!(!boxes_overlap(&b, &label, 8), "{b:?} over the label");
    assert!(b[0] >= plot[0] && b[1] >= plot[1]);
    assert!(b[0] + b[2] <= plot[0] + plot[2] && b[1] + b[3] <= plot[1] + plot[3]);
    // a caption wider than the plot allows no inset; a plot crossed everywhere neither
    assert!(place_inset(plot, &lines, &[], 8, 700).is_none());
    let zigzag: Vec<Vec<(f64, f64)>> = (0..60)
        .map(|k| {
            let x = 100.0 + 10.0 * f64::from(k);
            vec![(x, 50.0), (x + 5.0, 550.0)]
        })
        .collect();
    assert!(place_inset(plot, &zigzag, &[], 8, 0).is_none());
}

/// A figure drawn on plotters' own SVG backend (what [`super::render_svg`] writes with
/// [`super::svg::FastSvg`]).
fn plotters_svg<F>(width: u32, height: u32, draw: F) -> String
where
    F: for<'b> FnOnce(
        &plotters::prelude::DrawingArea<plotters::prelude::SVGBackend<'b>, plotters::coord::Shift>,
        &super::style::Sty,
    ) -> anyhow::Result<()>,
{
    use plotters::prelude::*;
    super::text::ensure_font().unwrap();
    let st = super::style::Sty::new(width, height);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).unwrap();
        draw(&root, &st).unwrap();
        root.present().unwrap();
    }
    super::svg_font_fallbacks(out)
}

#[test]
fn the_svg_backend_writes_the_bytes_plotters_writes() {
    // the curve figure (with a DN panel, portrait, small) and the convergence figure, each
    // written by both backends: the documents are the same byte for byte
    let s = synth(400);
    let exact = s.v.clone();
    let (dn, sigma) = dn_curve(400);
    let mut with_dn = plot(&s, Some(&exact));
    with_dn.sensor = Some(dn_series(&s, &dn, &sigma));
    let mut plain = plot(&s, None);
    plain.secondary = Some(("luminance [cd m⁻²]".into(), 100.0));
    for (p, w, h) in [
        (&with_dn, 1600, 1000),
        (&plain, 700, 1000),
        (&with_dn, 800, 500),
    ] {
        let want = plotters_svg(w, h, |root, st| super::curve::draw_curve(root, p, st));
        let got =
            super::render_svg(w, h, |root, st| super::curve::draw_curve(root, p, st)).unwrap();
        assert!(got == want, "curve {w}x{h}: the SVG differs");
    }
    let panels = conv_panels();
    let title = "convergence <&\"'>";
    let want = plotters_svg(1600, 900, |root, st| {
        super::convergence::draw_convergence(root, title, &panels, st)
    });
    let got = super::render_svg(1600, 900, |root, st| {
        super::convergence::draw_convergence(root, title, &panels, st)
    })
    .unwrap();
    assert!(got == want, "convergence: the SVG differs");
    assert!(
        want.len() > 10_000,
        "{} bytes: the figure is there",
        want.len()
    );
}

#[test]
fn the_svg_backend_writes_every_element_as_plotters_does() {
    // every element kind, filled and not, negative and large coordinates, opacities that
    // change and come back, text with characters to escape in every style and rotation
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    use plotters_backend::{BackendColor, DrawingBackend, FontTransform};
    super::text::ensure_font().unwrap();
    fn draw<B: DrawingBackend>(b: &mut B) {
        let colours = [
            RGBAColor(0, 0, 0, 1.0),
            RGBAColor(255, 16, 171, 0.7),
            RGBAColor(1, 2, 3, 0.0),
            RGBAColor(200, 30, 30, 0.06),
            RGBAColor(0, 0, 0, 1.0),
        ];
        for (k, c) in colours.iter().enumerate() {
            let k = k as i32;
            let bc = BackendColor {
                alpha: c.3,
                rgb: (c.0, c.1, c.2),
            };
            b.draw_pixel((k - 3, -2_000_000_000 + k), bc).unwrap();
            b.draw_line(
                (k, -k),
                (i32::MAX - k, i32::MIN + k),
                &c.stroke_width(k as u32),
            )
            .unwrap();
            for fill in [false, true] {
                b.draw_rect((-k, k), (k * 7, -k * 9), c, fill).unwrap();
                b.draw_circle((k * 11, -k), (k * 5) as u32, c, fill)
                    .unwrap();
            }
            b.draw_path(
                [
                    (0, 0),
                    (-k, k),
                    (123_456, -7),
                    (i32::MIN, i32::MAX),
                    (9, -10),
                ],
                &c.stroke_width(2),
            )
            .unwrap();
            b.draw_path(std::iter::empty(), c).unwrap();
            b.fill_polygon([(1, -1), (k, 40), (-99, 0)], c).unwrap();
        }
        let font = (super::text::FONT, 17.5).into_font();
        for (i, (style, t)) in [
            (FontStyle::Normal, FontTransform::None),
            (FontStyle::Bold, FontTransform::Rotate90),
            (FontStyle::Italic, FontTransform::Rotate180),
            (FontStyle::Oblique, FontTransform::Rotate270),
        ]
        .into_iter()
        .enumerate()
        {
            for (h, v) in [
                (HPos::Left, VPos::Top),
                (HPos::Center, VPos::Center),
                (HPos::Right, VPos::Bottom),
            ] {
                let st = font
                    .clone()
                    .style(style)
                    .transform(t.clone())
                    .color(&RGBAColor(10, 20, 30, 0.5))
                    .pos(Pos::new(h, v));
                b.draw_text("a <b> & \"c\" 'd' ∝ d⁻²", &st, (i as i32 * 50, -7))
                    .unwrap();
            }
        }
        b.present().unwrap();
    }
    let mut want = String::new();
    draw(&mut SVGBackend::with_string(&mut want, (640, 480)));
    let want = super::svg_font_fallbacks(want);
    let mut got = String::new();
    draw(&mut super::svg::FastSvg::with_string(&mut got, (640, 480)));
    assert_eq!(got, want);
    assert!(want.contains("&lt;b&gt; &amp; &quot;c&quot; &apos;d&apos;"));
}

/// A noisy curve: `n` points over x ∈ [0, 1], a random walk in y ∈ [0, 1] (an LCG's).
fn walk(n: usize) -> Vec<(f64, f64)> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut y = 0.5f64;
    (0..n)
        .map(|i| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            y = (y + ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.05).clamp(0.0, 1.0);
            (i as f64 / (n - 1) as f64, y)
        })
        .collect()
}

#[test]
fn an_m4_thinned_line_draws_the_pixels_of_the_whole_line() {
    // 4000 points over a 600-pixel-wide chart: the thinned line (about 4 points a column)
    // draws the same pixels as all 4000, one pixel wide
    use super::geom::m4_thin;
    use plotters::prelude::*;
    let pts = walk(4000);
    let draw = |thin: bool| {
        plotters_rgb(640, 300, |root, _| {
            let mut chart = ChartBuilder::on(root)
                .margin(20)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
            let line = if thin {
                let columns: Vec<i32> = pts.iter().map(|p| chart.backend_coord(p).0).collect();
                let kept = m4_thin(&pts, &columns);
                assert!(
                    kept.len() < pts.len() / 2,
                    "{} of {} kept",
                    kept.len(),
                    pts.len()
                );
                kept
            } else {
                pts.clone()
            };
            chart.draw_series(std::iter::once(PathElement::new(
                line,
                BLACK.stroke_width(1),
            )))?;
            Ok(())
        })
    };
    let (all, thinned) = (draw(false), draw(true));
    let differ = all
        .chunks(3)
        .zip(thinned.chunks(3))
        .filter(|(a, b)| a != b)
        .count();
    let inked = all.chunks(3).filter(|p| p != &[255, 255, 255]).count();
    assert!(inked > 5000, "{inked} pixels drawn");
    assert_eq!(differ, 0, "pixels that differ");
}
