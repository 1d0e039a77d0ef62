//! The sensor in the sequence: for each frame, the centre pixel's expected electrons, DN and
//! exposure ([`SensorEvaluator::record`]), and for run.json the distances where the signal
//! saturates or sinks into the noise ([`SensorEvaluator::report`]). The physics is
//! [`crate::camera::sensor`]; this module only feeds it the frame's pixel values.

use crate::camera::regime::{falloff_start_distance, plateau_end_distance, Regime};
use crate::camera::sensor::exposure::{self, Limits};
use crate::camera::sensor::noise::{noiseless_dn, Sampler};
use crate::camera::sensor::psf::{
    airy_centre_fraction, centre_stencil, convolve_frame, gaussian_disk_fraction, Kernel,
};
use crate::camera::sensor::{
    blur, Expected, ExposureConstants, Psf, SensorPlan, PLANCK_J_S, SPEED_OF_LIGHT_M_S,
};
use crate::camera::{Camera, Weighting};
use crate::config::Plan;
use crate::pipeline::evaluator::PixelEvaluator;
use crate::pipeline::render::{FrameImage, FrameRenderer, Grid};
use crate::trajectory::TrajectoryPlan;
use serde::Serialize;
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// A number per [`SensorEvaluator`] made, for the per-thread reuse of [`SensorEvaluator::record`].
static EVALUATORS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// Per worker thread, the last frame of the fixed-exposure path whose DN needed no draw
    /// ([`LastCertain`]). The next frame with a bit-identical pixel value (a saturated
    /// plateau's) reuses the record: the same arithmetic on the same value, and a DN that did
    /// not depend on the frame's draws.
    static LAST_CERTAIN: LastCertain = const {
        LastCertain {
            key: Cell::new((NO_EVALUATOR, 0)),
            record: Cell::new(SensorRecord::ZEROS),
        }
    };
}

/// A thread's last record that needed no draw, and its key: (evaluator, pixel value's bits).
/// One thread-local, so that the comparison and the copy find both from one address; the key
/// apart from the record, so that it is compared without copying the record.
struct LastCertain {
    key: Cell<(u64, u64)>,
    record: Cell<SensorRecord>,
}

/// What the sensor recorded in one frame (the centre pixel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorRecord {
    /// The expected (noise-free) electrons and DN.
    pub expected: Expected,
    /// One noisy sample (or, with `noise = false`, the noise-free quantised value) \[DN\].
    pub dn: f64,
}

/// The evaluator number no [`SensorEvaluator`] has (`LAST_CERTAIN` before any record).
const NO_EVALUATOR: u64 = u64::MAX;

/// The reuse key of an evaluator that reuses no record (not the fixed-exposure path): no
/// evaluator's number and not [`NO_EVALUATOR`], so no key in `LAST_CERTAIN` matches it.
const NO_REUSE: u64 = u64::MAX - 1;

impl SensorRecord {
    /// A record of zeros: what `LAST_CERTAIN` holds before a frame is recorded (never read,
    /// its key is [`NO_EVALUATOR`]), and the record curve.csv's sensor block starts from.
    pub const ZEROS: SensorRecord = SensorRecord {
        expected: Expected {
            signal_e: 0.0,
            dark_e: 0.0,
            noise_e: 0.0,
            snr: 0.0,
            dn_mean: 0.0,
            saturated: false,
            exposure_s: 0.0,
        },
        dn: 0.0,
    };
}

/// Largest Airy kernel radius \[pixels\]: its 1/r tail is cut here and the lost energy reported.
pub const AIRY_MAX_RADIUS: usize = 16;

/// The sensor of a plan, with what it needs precomputed.
pub struct SensorEvaluator<'a> {
    plan: &'a Plan,
    /// The plan's sensor.
    pub sensor: SensorPlan,
    /// Its draws, with their constants computed once.
    sampler: Sampler,
    /// Photo-electrons per second per W m⁻² sr⁻¹ of the centre pixel's value.
    pub rate_per_radiance: f64,
    /// G_pix of the centre pixel \[sr\].
    pub g_pix: f64,
    /// The centre pixel's index in a full frame (row-major): the `pixel` of its draws.
    pub centre_index: u32,
    /// The PSF kernel (None without a PSF).
    pub kernel: Option<Kernel>,
    /// Airy: the centre pixel's share of a point source at its centre.
    airy_centre: f64,
    renderer: Option<FrameRenderer<'a>>,
    /// The per-run constants of the common case (fixed exposure, no PSF, no motion blur),
    /// computed once: each frame is then a few multiplications, one square root and (with
    /// noise) its draws.
    fixed: Option<ExposureConstants>,
    /// This evaluator's number ([`EVALUATORS`]): a thread's reused record is its own.
    id: u64,
    /// The key `record` looks for in `LAST_CERTAIN`: `id` on the fixed-exposure path, else
    /// [`NO_REUSE`] (one comparison tells both whether a record may be reused and whether it
    /// is this one).
    reuse_id: u64,
}

impl<'a> SensorEvaluator<'a> {
    /// The sensor of a plan, or None when the plan has no `[sensor]` table.
    pub fn new(plan: &'a Plan) -> Option<SensorEvaluator<'a>> {
        let sensor = plan.sensor?;
        let cam = &plan.camera;
        let g_pix = Weighting::Irradiance.centre_pixel_integral(cam.half_pitch());
        let [w, h] = cam.resolution;
        let centre_index = ((h - 1) / 2) * w + (w - 1) / 2;
        let tol = plan.integrator.tolerance.max(1e-15);
        let kernel = match sensor.psf {
            Psf::None => None,
            Psf::Gaussian { sigma_px } => Some(Kernel::gaussian(sigma_px, tol)),
            Psf::Airy => Some(Kernel::airy(
                sensor.f_number,
                sensor.wavelength_m,
                cam.pixel_pitch_m,
                tol,
                AIRY_MAX_RADIUS,
            )),
        };
        let airy_centre = match sensor.psf {
            Psf::Airy => {
                airy_centre_fraction(sensor.f_number, sensor.wavelength_m, cam.pixel_pitch_m)
            }
            _ => 1.0,
        };
        let fixed = match sensor.exposure {
            crate::camera::sensor::Exposure::Fixed { exposure_s }
                if kernel.is_none() && !sensor.motion_blur =>
            {
                Some(ExposureConstants::new(&sensor, exposure_s))
            }
            _ => None,
        };
        let id = EVALUATORS.fetch_add(1, Ordering::Relaxed);
        Some(SensorEvaluator {
            id,
            reuse_id: if fixed.is_some() { id } else { NO_REUSE },
            fixed,
            plan,
            sensor,
            sampler: Sampler::new(&sensor),
            rate_per_radiance: sensor.electrons_per_s_per_radiance(cam.focal_length_m, g_pix),
            g_pix,
            centre_index,
            renderer: kernel.as_ref().map(|_| FrameRenderer::new(plan)),
            kernel,
            airy_centre,
        })
    }

    /// The centre pixel's value as the sensor collects it at distance d, given the pixel value
    /// there: L̄ itself without PSF; with a PSF the power the centre pixel receives, divided by
    /// G_pix. In the falloff the Moon lies inside the centre pixel and the exact form is used
    /// (Gaussian: L̄·⟨w⟩ over the disk; Airy: L̄ times the share of a point source at the
    /// centre); elsewhere the stencil Σ c(m, n)·L̄(m, n)·G(m, n)/G_pix over a rendered window.
    pub fn collected(&self, eval: &PixelEvaluator, distance_m: f64, pixel_value: f64) -> f64 {
        let Some(kernel) = &self.kernel else {
            return pixel_value;
        };
        let cam = &self.plan.camera;
        let u = cam.half_pitch();
        let view = eval.view(distance_m);
        if Regime::classify(view.tan_alpha, u) == Regime::Falloff {
            return match self.sensor.psf {
                Psf::Gaussian { sigma_px } => {
                    // ρ in pixels: tan α·f/p = tan α/(2u).
                    let rho_px = view.tan_alpha / (2.0 * u);
                    pixel_value * gaussian_disk_fraction(0.0, 0.0, rho_px, sigma_px)
                }
                _ => pixel_value * self.airy_centre,
            };
        }
        let r = kernel.radius as u32;
        let side = 2 * r + 1;
        let window_cam = Camera {
            resolution: [side, side],
            ..*cam
        };
        let grid = Grid::camera_window(&window_cam, 0, 0, side, side);
        let img = self
            .renderer
            .as_ref()
            .expect("a renderer with a kernel")
            .grid(distance_m, &grid);
        let ri = r as i64;
        let power = centre_stencil(kernel, |m, n| {
            let (i, j) = ((ri + m) as u32, (ri - n) as u32);
            let v = if i == r && j == r {
                pixel_value
            } else {
                img.at(i, j)
            };
            v * Weighting::Irradiance.rect_integral(&grid.rect(i, j))
        });
        power / self.g_pix
    }

    /// A full frame as the sensor records it, with the exposure the curve chose for the
    /// frame: expected photo-electrons per pixel (each pixel's own G_pix), the PSF's
    /// energy-conserving convolution (light spread off the sensor is lost and returned), and one
    /// DN per pixel keyed by (seed, frame, pixel index). No motion blur on frames.
    pub fn frame(&self, img: &FrameImage, frame: u64, record: &SensorRecord) -> SensorFrame {
        let cam = &self.plan.camera;
        let t = record.expected.exposure_s;
        let (w, h) = (img.width, img.height);
        let (ci, cj) = ((w - 1) / 2, (h - 1) / 2);
        let mut signal: Vec<f64> = Vec::with_capacity((w * h) as usize);
        for j in 0..h {
            for i in 0..w {
                let ratio = if (i, j) == (ci, cj) {
                    1.0
                } else {
                    Weighting::Irradiance.rect_integral(&cam.pixel_rect(i, j)) / self.g_pix
                };
                signal.push(self.rate_per_radiance * ratio * img.at(i, j) * t);
            }
        }
        let mut off_sensor_e = 0.0;
        if let Some(k) = &self.kernel {
            let c = convolve_frame(w as usize, h as usize, &signal, k);
            signal = c.values;
            off_sensor_e = c.off_sensor;
        }
        let dark = self.sensor.dark_current_e_s * t;
        let dn = signal
            .iter()
            .enumerate()
            .map(|(p, &s)| {
                if self.sensor.noise {
                    self.sampler.sample_dn(s, dark, frame as u32, p as u32)
                } else {
                    noiseless_dn(&self.sensor, s, dark)
                }
            })
            .collect();
        SensorFrame {
            signal_e: signal,
            dn,
            exposure_s: t,
            off_sensor_e,
        }
    }

    /// The sensor's record of a frame at (time, distance) whose centre pixel value is given.
    ///
    /// Inlined into the frame loop: the common case (a fixed exposure, no PSF, no blur, and
    /// the frame's pixel value the same as the one this thread recorded last with a DN that
    /// needed no draw: a saturated plateau's) is a comparison and a copy; every other frame
    /// goes through [`SensorEvaluator::record_computed`].
    #[inline]
    pub fn record(
        &self,
        eval: &PixelEvaluator,
        frame: u64,
        time_s: f64,
        distance_m: f64,
        pixel_value: f64,
    ) -> SensorRecord {
        let key = (self.reuse_id, pixel_value.to_bits());
        let reused = LAST_CERTAIN.with(|last| (last.key.get() == key).then(|| last.record.get()));
        if let Some(r) = reused {
            return r;
        }
        self.record_computed(eval, frame, time_s, distance_m, pixel_value)
    }

    /// [`SensorEvaluator::record`] of a frame whose record is not the one reused.
    #[inline(never)]
    fn record_computed(
        &self,
        eval: &PixelEvaluator,
        frame: u64,
        time_s: f64,
        distance_m: f64,
        pixel_value: f64,
    ) -> SensorRecord {
        if let Some(f) = &self.fixed {
            return self.record_fixed(f, frame, pixel_value);
        }
        let expected = self.record_expected(eval, time_s, distance_m, pixel_value);
        let dn = if self.sensor.noise {
            self.draw(&expected, frame)
        } else {
            noiseless_dn(&self.sensor, expected.signal_e, expected.dark_e)
        };
        SensorRecord { expected, dn }
    }

    /// One noisy sample of the centre pixel's DN for `expected`, keyed by (seed, frame, pixel).
    fn draw(&self, expected: &Expected, frame: u64) -> f64 {
        let (signal, dark) = (expected.signal_e, expected.dark_e);
        self.sampler
            .sample_dn(signal, dark, frame as u32, self.centre_index)
    }

    /// [`SensorEvaluator::record`] with a fixed exposure, no PSF and no blur: a frame whose
    /// pixel value is bit for bit the last one this thread recorded with a DN that needed no
    /// draw (noiseless, or full scale for certain) gets that record again ([`record`], before
    /// this is called), which is what the arithmetic would give (the `sensor_cli` and
    /// `reproducible` tests compare runs on any number of threads and resumed ones, byte for
    /// byte); other frames are computed here and drawn.
    ///
    /// [`record`]: SensorEvaluator::record
    fn record_fixed(&self, f: &ExposureConstants, frame: u64, pixel_value: f64) -> SensorRecord {
        let bits = pixel_value.to_bits();
        // The same arithmetic as `record_expected` with the run's constants (bit for bit: the
        // `sensor_cli` tests compare both paths).
        let signal_e = self.rate_per_radiance * pixel_value * f.exposure_s;
        // the DN, and whether it needed no draw (noiseless, or full scale for certain,
        // decided once inside `draw_or_certain`); drawn before the
        // expected values are worked out, which then need not be kept across the draw's call
        let (dn, certain) = if self.sensor.noise {
            self.sampler
                .draw_or_certain(signal_e, f.dark_e, frame as u32, self.centre_index)
        } else {
            (noiseless_dn(&self.sensor, signal_e, f.dark_e), true)
        };
        let expected = Expected::with_constants(&self.sensor, signal_e, f);
        let r = SensorRecord { expected, dn };
        if certain {
            LAST_CERTAIN.with(|last| {
                last.key.set((self.id, bits));
                last.record.set(r);
            });
        }
        r
    }

    /// The collected value averaged over [t − T/2, t + T/2] along a linear trajectory (the plan
    /// refuses motion blur otherwise), split where the regime changes.
    fn blurred(&self, eval: &PixelEvaluator, time_s: f64, exposure_s: f64) -> f64 {
        let TrajectoryPlan::Linear {
            start_distance_m,
            speed_m_s,
        } = self.plan.trajectory
        else {
            unreachable!("motion blur is validated to need a linear trajectory");
        };
        let d = |s: f64| start_distance_m + speed_m_s * s;
        let (t0, t1) = (time_s - 0.5 * exposure_s, time_s + 0.5 * exposure_s);
        let u = self.plan.camera.half_pitch();
        let r = self.plan.radius_m;
        let splits = blur::crossing_times(
            d,
            t0,
            t1,
            &[plateau_end_distance(r, u), falloff_start_distance(r, u)],
        );
        let tol = self.plan.integrator.tolerance.max(1e-14);
        blur::mean_over(
            |s| {
                let dist = d(s).max(r * (1.0 + 1e-15));
                let v = eval.pixel(&eval.view(dist)).value;
                self.collected(eval, dist, v)
            },
            t0,
            t1,
            &splits,
            tol,
        )
        .value
    }

    /// The expected photo- and dark electrons at distance d (for the limits), with the run's
    /// exposure rule, PSF and blur.
    fn electrons_at(&self, eval: &PixelEvaluator, d: f64) -> (f64, f64) {
        let v = eval.pixel(&eval.view(d)).value;
        let time = match self.plan.trajectory {
            TrajectoryPlan::Linear {
                start_distance_m,
                speed_m_s,
            } if speed_m_s != 0.0 => (d - start_distance_m) / speed_m_s,
            _ => 0.0,
        };
        let r = self.record_expected(eval, time, d, v);
        (r.signal_e, r.dark_e)
    }

    fn record_expected(
        &self,
        eval: &PixelEvaluator,
        time_s: f64,
        distance_m: f64,
        v: f64,
    ) -> Expected {
        let now = self.collected(eval, distance_m, v);
        let t = exposure::exposure_s(&self.sensor, self.rate_per_radiance * now);
        let value = if self.sensor.motion_blur {
            self.blurred(eval, time_s, t)
        } else {
            now
        };
        Expected::new(&self.sensor, self.rate_per_radiance * value * t, t)
    }

    /// run.json's `sensor` section, for a run whose frames span distances [d_min, d_max].
    pub fn report(&self, eval: &PixelEvaluator, d_min: f64, d_max: f64) -> SensorReport {
        let s = &self.sensor;
        let cam = &self.plan.camera;
        let u = cam.half_pitch();
        let d_fall = falloff_start_distance(self.plan.radius_m, u);
        let closed = matches!(s.exposure, crate::camera::sensor::Exposure::Fixed { .. })
            && s.psf == Psf::None
            && !s.motion_blur
            && self.plan.surface.uniform_radiance().is_some();
        let limits = if closed {
            let t = exposure::exposure_s(s, 0.0);
            let d_ref = 2.0 * d_fall;
            let l = eval
                .exact(&eval.view(d_ref))
                .expect("a uniform surface has a closed form");
            let s_ref = self.rate_per_radiance * l * t;
            let mut lim = exposure::limits_inverse_square(s, t, d_ref, s_ref, d_fall);
            // A limit inside the plateau or transition: root-find it over the run's range.
            if lim.saturation_distance_m.is_none()
                || lim.snr10_distance_m.is_none()
                || lim.snr1_distance_m.is_none()
            {
                let found = exposure::limits_by_root_finding(
                    s,
                    |d| self.electrons_at(eval, d),
                    d_min,
                    d_max,
                );
                if lim.saturation_distance_m.is_none() && found.saturation_distance_m.is_some() {
                    lim.saturation_distance_m = found.saturation_distance_m;
                    lim.method = "closed-form (falloff) and root-finding";
                }
                if lim.snr10_distance_m.is_none() && found.snr10_distance_m.is_some() {
                    lim.snr10_distance_m = found.snr10_distance_m;
                    lim.method = "closed-form (falloff) and root-finding";
                }
                if lim.snr1_distance_m.is_none() && found.snr1_distance_m.is_some() {
                    lim.snr1_distance_m = found.snr1_distance_m;
                    lim.method = "closed-form (falloff) and root-finding";
                }
            }
            lim
        } else {
            exposure::limits_by_root_finding(s, |d| self.electrons_at(eval, d), d_min, d_max)
        };
        let t_fixed = match s.exposure {
            crate::camera::sensor::Exposure::Fixed { exposure_s } => Some(exposure_s),
            _ => None,
        };
        SensorReport {
            plan: *s,
            photon_transfer: PhotonTransfer {
                aperture_diameter_m: s.aperture_diameter_m(cam.focal_length_m),
                pixel_projected_solid_angle_sr: self.g_pix,
                photon_energy_j: PLANCK_J_S * SPEED_OF_LIGHT_M_S / s.wavelength_m,
                electrons_per_s_per_w_m2_sr: self.rate_per_radiance,
                full_scale_dn: s.full_scale_dn(),
                read_noise_dn: s.read_noise_e / s.gain_e_per_dn,
                noise_floor_e: t_fixed.map(|t| s.noise_floor_var_e2(s.dark_current_e_s * t).sqrt()),
                dynamic_range: t_fixed
                    .map(|t| s.full_well_e / s.noise_floor_var_e2(s.dark_current_e_s * t).sqrt()),
            },
            psf_kernel_radius_px: self.kernel.as_ref().map(|k| k.radius),
            psf_truncated_energy: self.kernel.as_ref().map(|k| k.truncated_energy),
            limits,
        }
    }
}

/// A frame as the sensor recorded it (row-major, as the radiance image).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorFrame {
    /// Expected photo-electrons per pixel after the PSF \[e⁻\].
    pub signal_e: Vec<f64>,
    /// One noisy, quantised sample per pixel \[DN\].
    pub dn: Vec<f64>,
    /// The frame's exposure time \[s\].
    pub exposure_s: f64,
    /// Photo-electrons the PSF spread beyond the frame.
    pub off_sensor_e: f64,
}

/// The constants that turn radiance into electrons and electrons into DN.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhotonTransfer {
    /// Aperture diameter D = f/N \[m\].
    pub aperture_diameter_m: f64,
    /// Projected solid angle of the centre pixel \[sr\].
    pub pixel_projected_solid_angle_sr: f64,
    /// Energy of one photon at the wavelength \[J\].
    pub photon_energy_j: f64,
    /// Photo-electrons per second per W m⁻² sr⁻¹ of the centre pixel's value.
    pub electrons_per_s_per_w_m2_sr: f64,
    /// The ADC's full scale \[DN\].
    pub full_scale_dn: f64,
    /// Read noise in DN (σ_r / gain).
    pub read_noise_dn: f64,
    /// √(D + σ_r² + g²/12) at the fixed exposure [e⁻] (none with auto exposure).
    pub noise_floor_e: Option<f64>,
    /// FW over the noise floor.
    pub dynamic_range: Option<f64>,
}

/// run.json `sensor`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensorReport {
    /// The sensor as validated.
    pub plan: SensorPlan,
    /// Radiance-to-DN constants.
    pub photon_transfer: PhotonTransfer,
    /// Radius of the PSF kernel \[pixels\] (None without a PSF).
    pub psf_kernel_radius_px: Option<usize>,
    /// PSF energy cut off by the kernel (None without a PSF).
    pub psf_truncated_energy: Option<f64>,
    /// Saturation and SNR-1 distances.
    pub limits: Limits,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::parse_plan;
    use std::path::Path;

    fn bits(e: &Expected) -> [u64; 7] {
        [
            e.signal_e.to_bits(),
            e.dark_e.to_bits(),
            e.noise_e.to_bits(),
            e.snr.to_bits(),
            e.dn_mean.to_bits(),
            e.saturated as u64,
            e.exposure_s.to_bits(),
        ]
    }

    #[test]
    fn the_per_run_constants_give_the_general_path_bit_for_bit() {
        // The shipped lander camera (fixed exposure, no PSF, no blur): `record` takes the
        // precomputed path; `record_expected` is the general one. Every field must agree to the
        // bit over the whole curve, saturated, in the noise and in between.
        let text = std::fs::read_to_string("configs/lander-camera.toml").unwrap();
        let plan = parse_plan(&text, Path::new("configs/lander-camera.toml")).unwrap();
        let s = SensorEvaluator::new(&plan).unwrap();
        assert!(s.fixed.is_some(), "the lander camera takes the fast path");
        let eval = PixelEvaluator::new(&plan);
        let (mut saturated, mut faint) = (0, 0);
        for k in 0..400 {
            let d = plan.radius_m * 1.0005 * 10f64.powf(k as f64 * 6.5 / 400.0);
            let v = eval.pixel(&eval.view(d)).value;
            let fast = s.record(&eval, k, 0.0, d, v);
            let general = s.record_expected(&eval, 0.0, d, v);
            assert_eq!(bits(&fast.expected), bits(&general), "d = {d:e}");
            saturated += fast.expected.saturated as u32;
            faint += (fast.expected.snr < 10.0) as u32;
        }
        assert!(
            saturated > 10 && faint > 10,
            "{saturated} saturated, {faint} faint"
        );
    }
}
