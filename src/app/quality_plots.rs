//! The image-quality tabs: MTF (with the diffraction limit and against
//! field), PSF, wavefront with its Zernike terms, field curves beside
//! distortion, chromatic focal shift and MTF through focus. They draw what
//! `app::quality` computed with `optics`.

use egui::{Color32, ColorImage, TextureHandle, TextureOptions, Ui};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotImage, PlotPoint};

use super::analysis::Analysis;
use super::quality::{FIELD_FREQUENCIES_LPMM, FieldPlots, THROUGH_FOCUS_LPMM, ViewerQuality};
use crate::optics::analysis::quality::zernike::{fringe, term_name};
use crate::optics::analysis::quality::{PupilSampling, fft_slope_limit_waves};

/// Colours of the three fields.
const FIELD_COLOURS: [Color32; 3] = [
    Color32::from_rgb(60, 170, 70),
    Color32::from_rgb(70, 110, 240),
    Color32::from_rgb(220, 60, 50),
];

/// Viewer options and cached images of the analysis tabs (the quality
/// tabs and the Ghosts tab).
pub struct QualityView {
    /// PSF on a logarithmic scale.
    pub log_psf: bool,
    /// Wavefront map with tilt removed (the chief-ray reference leaves a
    /// large tilt off axis).
    pub remove_tilt: bool,
    /// The Ghosts tab's finish and selected row (its rays are drawn in
    /// the cross-section).
    pub ghosts: super::ghosts::GhostView,
    /// (revision, options, one texture per field).
    textures: Option<(u64, [bool; 2], Vec<TextureHandle>)>,
}

impl Default for QualityView {
    /// The PSF on a log scale (an aberrated PSF is mostly dim on a linear
    /// one), the wavefront as computed.
    fn default() -> Self {
        Self {
            log_psf: true,
            remove_tilt: false,
            ghosts: super::ghosts::GhostView::default(),
            textures: None,
        }
    }
}

/// The set, or a line saying why it is not there (yet).
fn quality_of(ui: &mut Ui, a: &Analysis) -> Option<std::sync::Arc<Result<ViewerQuality, String>>> {
    match &a.quality {
        None => {
            ui.weak("computing image quality…");
            None
        }
        Some(q) => Some(std::sync::Arc::clone(q)),
    }
}

/// The MTF tab: T solid and S dashed for each field, the diffraction
/// limit, the Strehl verdict per field and the MTF against field.
pub fn mtf_ui(ui: &mut Ui, a: &Analysis) {
    mtf_ui_ab(ui, a, None);
}

/// A note naming the fields whose phase the FFT's grid does not resolve,
/// so their curves are approximate.
fn unresolved_ui(ui: &mut Ui, a: &Analysis, q: &ViewerQuality) {
    let unresolved: Vec<(f64, f64)> = q
        .fields
        .iter()
        .enumerate()
        .filter_map(|(k, f)| Some((a.fields_deg[k], f.mtf_unresolved_slope?)))
        .collect();
    if unresolved.is_empty() {
        return;
    }
    let angles: Vec<String> = unresolved.iter().map(|(deg, _)| format!("{deg:.1}°")).collect();
    let slopes: Vec<String> = unresolved
        .iter()
        .map(|(deg, slope)| format!("{deg:.1}°: {slope:.0}"))
        .collect();
    ui.colored_label(
        Color32::from_rgb(230, 170, 60),
        format!(
            "approximate at {}: too much aberration for this sampling",
            angles.join(", ")
        ),
    )
    .on_hover_text(format!(
        "The FFT of the viewer's {n}-point pupil grid resolves a phase slope (tilt removed) of about {limit:.0} \
         waves a pupil radius; these fields have {slopes}. `lensbench quality` integrates them directly, \
         refined until stable.",
        n = PupilSampling::INTERACTIVE.grid,
        limit = fft_slope_limit_waves(PupilSampling::INTERACTIVE.grid),
        slopes = slopes.join(", ")
    ));
}

/// [`mtf_ui`] with lens B's tangential MTF (A/B) dotted, per field.
pub fn mtf_ui_ab(ui: &mut Ui, a: &Analysis, b: Option<&Analysis>) {
    let Some(q) = quality_of(ui, a) else { return };
    let b_quality = b.and_then(|b| b.quality.clone());
    let q = match q.as_ref() {
        Ok(q) => q,
        Err(e) => {
            ui.colored_label(Color32::from_rgb(230, 90, 70), format!("— {e}"));
            return;
        }
    };
    ui.weak("diffraction MTF (FFT of the pupil function), T solid, S dashed; focused object on the focused film, design wavelength");
    unresolved_ui(ui, a, q);
    verdicts_ui(ui, a, q);
    Plot::new("mtf")
        .height(190.0)
        .legend(Legend::default())
        .x_axis_label("lp/mm")
        .y_axis_label("MTF")
        .include_y(0.0)
        .include_y(1.0)
        .show(ui, |p| {
            for (k, f) in q.fields.iter().enumerate() {
                let Ok(m) = &f.quality.mtf else { continue };
                let pts =
                    |v: &[f64]| -> Vec<[f64; 2]> { m.frequencies_lpmm.iter().zip(v).map(|(x, y)| [*x, *y]).collect() };
                let label = format!("{:.1}°", a.fields_deg[k]);
                p.line(Line::new(label.clone(), pts(&m.tangential)).color(FIELD_COLOURS[k]));
                p.line(
                    Line::new(label, pts(&m.sagittal))
                        .color(FIELD_COLOURS[k])
                        .style(LineStyle::dashed_loose()),
                );
                if k == 0 {
                    p.line(
                        Line::new("diffraction limit", pts(&m.diffraction_limit[0]))
                            .color(Color32::GRAY)
                            .style(LineStyle::dashed_dense()),
                    );
                }
            }
            let (Some(b), Some(bq)) = (b, b_quality.as_deref()) else {
                return;
            };
            let Ok(bq) = bq else { return };
            for (k, f) in bq.fields.iter().enumerate() {
                let Ok(m) = &f.quality.mtf else { continue };
                let curve: Vec<[f64; 2]> = m
                    .frequencies_lpmm
                    .iter()
                    .zip(&m.tangential)
                    .map(|(x, y)| [*x, *y])
                    .collect();
                p.line(
                    Line::new(format!("B {:.1}° T (dotted)", b.fields_deg[k]), curve)
                        .color(FIELD_COLOURS[k])
                        .style(LineStyle::dotted_loose()),
                );
            }
        });
    ui.weak("against field: T solid, S dashed");
    Plot::new("mtf-field")
        .height(120.0)
        .legend(Legend::default())
        .x_axis_label("field (deg)")
        .include_y(0.0)
        .include_y(1.0)
        .show(ui, |p| {
            for (i, f) in FIELD_FREQUENCIES_LPMM.iter().enumerate() {
                let colour = [
                    Color32::from_rgb(230, 170, 40),
                    Color32::from_rgb(160, 90, 220),
                    Color32::from_rgb(40, 180, 190),
                ][i];
                let curve = |part: usize| -> Vec<[f64; 2]> {
                    q.mtf_against_field
                        .iter()
                        .map(|m| [m.field_deg, m.tangential_sagittal[i][part]])
                        .collect()
                };
                p.line(Line::new(format!("{f:.0} lp/mm"), curve(0)).color(colour));
                p.line(
                    Line::new(format!("{f:.0} lp/mm"), curve(1))
                        .color(colour)
                        .style(LineStyle::dashed_loose()),
                );
            }
        });
}

/// "Diffraction-limited?" per field: Strehl >= 0.8.
fn verdicts_ui(ui: &mut Ui, a: &Analysis, q: &ViewerQuality) {
    ui.horizontal_wrapped(|ui| {
        for (k, f) in q.fields.iter().enumerate() {
            let text = match (&f.quality.strehl, f.quality.diffraction_limited()) {
                (Ok(s), Some(true)) => format!("{:.1}°: Strehl {s:.3}, diffraction-limited", a.fields_deg[k]),
                (Ok(s), _) => format!("{:.1}°: Strehl {s:.3}, not diffraction-limited", a.fields_deg[k]),
                (Err(e), _) => {
                    ui.label(format!("{:.1}°: Strehl —", a.fields_deg[k])).on_hover_text(e);
                    continue;
                }
            };
            ui.colored_label(FIELD_COLOURS[k], text);
        }
    });
}

/// A false-colour ramp (black, purple, orange, yellow-white) for 0..1.
fn ramp(v: f64) -> Color32 {
    let stops = [
        (0.0, [0, 0, 4]),
        (0.3, [87, 16, 110]),
        (0.6, [212, 72, 66]),
        (0.85, [250, 165, 10]),
        (1.0, [252, 255, 164]),
    ];
    let v = v.clamp(0.0, 1.0);
    let i = stops.iter().position(|s| s.0 >= v).unwrap_or(stops.len() - 1).max(1);
    let ((a, ca), (b, cb)) = (stops[i - 1], stops[i]);
    let t = if b > a { (v - a) / (b - a) } else { 0.0 };
    let mix = |x: u8, y: u8| (f64::from(x) + (f64::from(y) - f64::from(x)) * t).round() as u8;
    Color32::from_rgb(mix(ca[0], cb[0]), mix(ca[1], cb[1]), mix(ca[2], cb[2]))
}

/// The PSF images of the fields (or, for the wavefront tab, the maps).
fn images(ui: &Ui, view: &mut QualityView, revision: u64, q: &ViewerQuality, which: usize) -> Vec<TextureHandle> {
    let key = [view.log_psf, view.remove_tilt];
    if let Some((r, k, t)) = &view.textures
        && *r == revision
        && *k == key
        && t.len() == 2 * q.fields.len()
    {
        return t[which * q.fields.len()..(which + 1) * q.fields.len()].to_vec();
    }
    let mut all = Vec::new();
    for (k, f) in q.fields.iter().enumerate() {
        all.push(
            ui.ctx()
                .load_texture(format!("psf-{k}"), psf_image(f, view.log_psf), TextureOptions::NEAREST),
        );
    }
    for (k, f) in q.fields.iter().enumerate() {
        all.push(ui.ctx().load_texture(
            format!("wavefront-{k}"),
            wavefront_image(f, view.remove_tilt),
            TextureOptions::NEAREST,
        ));
    }
    view.textures = Some((revision, key, all.clone()));
    all[which * q.fields.len()..(which + 1) * q.fields.len()].to_vec()
}

fn psf_image(f: &FieldPlots, log: bool) -> ColorImage {
    let Ok(p) = &f.psf else {
        return ColorImage::filled([1, 1], Color32::BLACK);
    };
    let peak = p.values.iter().copied().fold(f64::MIN_POSITIVE, f64::max);
    let pixels = (0..p.size * p.size)
        .map(|i| {
            // Image rows run top down: flip y so +y is up.
            let (x, y) = (i % p.size, p.size - 1 - i / p.size);
            let v = p.values[y * p.size + x] / peak;
            ramp(if log { 1.0 + v.max(1e-4).log10() / 4.0 } else { v })
        })
        .collect();
    ColorImage::new([p.size, p.size], pixels)
}

fn wavefront_image(f: &FieldPlots, remove_tilt: bool) -> ColorImage {
    let (Ok(w), Ok(z)) = (&f.quality.wavefront, &f.zernike) else {
        return ColorImage::filled([1, 1], Color32::BLACK);
    };
    let n = w.grid;
    let h = w.spacing();
    let value = |k: usize, j: usize| {
        let v = w.in_disc(k, j)?;
        let (x, y) = (-1.0 + k as f64 * h, -1.0 + j as f64 * h);
        let tilt = if remove_tilt {
            z.coefficients[1] * fringe(2, x, y) + z.coefficients[2] * fringe(3, x, y)
        } else {
            0.0
        };
        Some(v - tilt)
    };
    let values: Vec<Option<f64>> = (0..n * n).map(|i| value(i % n, i / n)).collect();
    let (lo, hi) = values
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let span = (hi - lo).max(1e-9);
    let pixels = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, n - 1 - i / n);
            values[y * n + x].map_or(Color32::from_gray(30), |v| ramp((v - lo) / span))
        })
        .collect();
    ColorImage::new([n, n], pixels)
}

/// The PSF tab: one false-colour image per field with the Airy radius.
pub fn psf_ui(ui: &mut Ui, a: &Analysis, view: &mut QualityView) {
    let Some(q) = quality_of(ui, a) else { return };
    let Ok(q) = q.as_ref() else { return };
    ui.horizontal(|ui| {
        ui.checkbox(&mut view.log_psf, "log scale");
        ui.weak("FFT PSF about its peak, relative to the perfect lens's peak; circle: Airy radius 1.22 λN");
    });
    let textures = images(ui, view, a.revision, q, 0);
    ui.columns(q.fields.len(), |cols| {
        for (k, col) in cols.iter_mut().enumerate() {
            let f = &q.fields[k];
            let Ok(p) = &f.psf else {
                col.label(format!("{:.1}°: —", a.fields_deg[k]));
                continue;
            };
            col.label(format!(
                "{:.1}°  peak {:.3}",
                a.fields_deg[k],
                p.values[p.values.len() / 2]
            ));
            let half = [0.5 * p.size as f64 * p.pixel_um[0], 0.5 * p.size as f64 * p.pixel_um[1]];
            Plot::new(("psf", k))
                .height(150.0)
                .data_aspect(1.0)
                .x_axis_label("µm")
                .show(col, |plot| {
                    plot.image(PlotImage::new(
                        "psf",
                        textures[k].id(),
                        PlotPoint::new(0.0, 0.0),
                        [2.0 * half[0] as f32, 2.0 * half[1] as f32],
                    ));
                    let circle: Vec<[f64; 2]> = (0..=64)
                        .map(|i| {
                            let t = std::f64::consts::TAU * f64::from(i) / 64.0;
                            [p.airy_radius_um * t.cos(), p.airy_radius_um * t.sin()]
                        })
                        .collect();
                    plot.line(Line::new("Airy radius", circle).color(Color32::WHITE));
                });
            let ee = p
                .encircled_energy
                .iter()
                .find(|e| e[0] >= p.airy_radius_um)
                .map_or_else(|| "—".to_owned(), |e| format!("{:.0} %", 100.0 * e[1]));
            col.weak(format!("energy within the Airy radius: {ee}"));
            if f.psf_aliased {
                col.colored_label(
                    Color32::from_rgb(230, 170, 60),
                    "wider than the FFT field at this sampling: the image is aliased",
                );
            }
        }
    });
}

/// The wavefront tab: maps, RMS / PV and the leading Zernike terms.
pub fn wavefront_ui(ui: &mut Ui, a: &Analysis, view: &mut QualityView) {
    let Some(q) = quality_of(ui, a) else { return };
    let Ok(q) = q.as_ref() else { return };
    ui.horizontal(|ui| {
        ui.checkbox(&mut view.remove_tilt, "remove tilt");
        ui.weak("OPD over the real stop against the chief-ray reference sphere, waves; Fringe Zernike terms");
    });
    let textures = images(ui, view, a.revision, q, 1);
    ui.columns(q.fields.len(), |cols| {
        for (k, col) in cols.iter_mut().enumerate() {
            let f = &q.fields[k];
            let (Ok(w), Ok(z)) = (&f.quality.wavefront, &f.zernike) else {
                col.label(format!("{:.1}°: —", a.fields_deg[k]));
                if let Err(e) = &f.quality.wavefront {
                    col.weak(e);
                }
                continue;
            };
            col.label(format!(
                "{:.1}°  RMS {:.3}  PV {:.3} waves",
                a.fields_deg[k], w.rms_waves, w.pv_waves
            ));
            col.add(egui::Image::new((textures[k].id(), egui::vec2(120.0, 120.0))));
            col.weak(format!(
                "without tilt and defocus: RMS {:.3}",
                z.rms_without(w, &[2, 3, 4])
            ));
            egui::Grid::new(("zernike", k)).striped(true).show(col, |g| {
                for j in [4, 5, 6, 7, 8, 9, 10, 11, 16] {
                    g.label(format!("Z{j} {}", term_name(j)));
                    g.label(format!("{:+.3}", z.coefficients[j - 1]));
                    g.end_row();
                }
            });
        }
    });
}

/// Field curves (T solid, S dashed; focus against field) beside the
/// distortion curve.
pub fn field_curves_ui(ui: &mut Ui, a: &Analysis) {
    let Some(q) = quality_of(ui, a) else { return };
    let Ok(q) = q.as_ref() else { return };
    ui.weak("Coddington foci along the real chief ray, mm from the focused film (+ behind it)");
    ui.columns(2, |cols| {
        let points = |pick: fn(&crate::optics::analysis::quality::FieldFoci) -> f64| -> Vec<[f64; 2]> {
            q.field_curves
                .iter()
                .filter_map(|c| Some([pick(c.foci.as_ref().ok()?), c.field_deg]))
                .collect()
        };
        Plot::new("field-curves")
            .height(200.0)
            .x_grid_spacer(super::analysis_panel::readable_spacer())
            .legend(Legend::default())
            .x_axis_label("focus (mm)")
            .y_axis_label("field (deg)")
            .show(&mut cols[0], |p| {
                p.line(Line::new("tangential", points(|f| f.tangential_mm)).color(Color32::from_rgb(70, 110, 240)));
                p.line(
                    Line::new("sagittal", points(|f| f.sagittal_mm))
                        .color(Color32::from_rgb(70, 110, 240))
                        .style(LineStyle::dashed_loose()),
                );
            });
        let distortion: Vec<[f64; 2]> = a.distortion.iter().map(|p| [p[1], p[0]]).collect();
        Plot::new("field-distortion")
            .height(200.0)
            .x_axis_label("distortion (%)")
            .show(&mut cols[1], |p| {
                p.line(Line::new("f tan θ", distortion).color(Color32::from_rgb(60, 170, 70)));
            });
    });
}

/// Paraxial focus against wavelength.
pub fn colour_focus_ui(ui: &mut Ui, a: &Analysis) {
    let Some(q) = quality_of(ui, a) else { return };
    let Ok(q) = q.as_ref() else { return };
    ui.weak("paraxial back focus against wavelength, relative to the design wavelength");
    let pts: Vec<[f64; 2]> = q.chromatic_shift.iter().map(|p| [p[1] * 1e3, p[0]]).collect();
    Plot::new("colour-focus")
        .height(200.0)
        .x_grid_spacer(super::analysis_panel::readable_spacer())
        .x_axis_label("focal shift (µm)")
        .y_axis_label("wavelength (µm)")
        .show(ui, |p| {
            p.line(Line::new("focal shift", pts).color(Color32::from_rgb(160, 90, 220)));
        });
}

/// MTF at one frequency against image-plane shift.
pub fn through_focus_ui(ui: &mut Ui, a: &Analysis) {
    let Some(q) = quality_of(ui, a) else { return };
    let Ok(q) = q.as_ref() else { return };
    ui.weak(format!(
        "MTF at {THROUGH_FOCUS_LPMM:.0} lp/mm against film shift (+ away from the lens); T solid, S dashed"
    ));
    Plot::new("through-focus")
        .height(200.0)
        .x_grid_spacer(super::analysis_panel::readable_spacer())
        .legend(Legend::default())
        .x_axis_label("shift (mm)")
        .include_y(0.0)
        .show(ui, |p| {
            for (k, f) in q.fields.iter().enumerate() {
                let Ok(curve) = &f.through_focus else { continue };
                let part = |i: usize| -> Vec<[f64; 2]> { curve.iter().map(|c| [c[0], c[i]]).collect() };
                p.line(Line::new(format!("{:.1}°", a.fields_deg[k]), part(1)).color(FIELD_COLOURS[k]));
                p.line(
                    Line::new(format!("{:.1}°", a.fields_deg[k]), part(2))
                        .color(FIELD_COLOURS[k])
                        .style(LineStyle::dashed_loose()),
                );
            }
        });
}
