//! The analysis panel: ray fans for three fields and three wavelengths,
//! and tabs for distortion, relative illumination, first-order data,
//! image quality and ghosts.
//! Everything drawn here was computed in `optics`.

use egui::{Color32, Ui};
use egui_plot::{Legend, Line, Plot};

use crate::optics::medium::{C_LINE_UM, F_LINE_UM};

use super::analysis::{Analysis, FieldFans, SpotPlot};
use super::quality_plots::{self, QualityView};

/// The tabs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tab {
    /// Transverse ray fans.
    #[default]
    Fans,
    /// Spot diagrams.
    Spots,
    /// Distortion against field.
    Distortion,
    /// Relative illumination and vignetting.
    Illumination,
    /// First-order data.
    FirstOrder,
    /// Diffraction MTF.
    Mtf,
    /// Point spread function.
    Psf,
    /// Wavefront and Zernike terms.
    Wavefront,
    /// Field curves beside distortion.
    FieldCurves,
    /// Chromatic focal shift.
    ColourFocus,
    /// MTF through focus.
    ThroughFocus,
    /// Two-bounce ghosts of a bright source.
    Ghosts,
}

impl Tab {
    /// Every tab in the panel's order, with its command-line name
    /// (`app --tab`) and its button's label.
    pub const ALL: [(Self, &'static str, &'static str); 12] = [
        (Self::Fans, "fans", "Ray fans"),
        (Self::Spots, "spots", "Spots"),
        (Self::Distortion, "distortion", "Distortion"),
        (Self::Illumination, "illumination", "Illumination"),
        (Self::FirstOrder, "first-order", "First order"),
        (Self::Mtf, "mtf", "MTF"),
        (Self::Psf, "psf", "PSF"),
        (Self::Wavefront, "wavefront", "Wavefront"),
        (Self::FieldCurves, "field-curves", "Field curves"),
        (Self::ColourFocus, "colour-focus", "Colour focus"),
        (Self::ThroughFocus, "through-focus", "Through focus"),
        (Self::Ghosts, "ghosts", "Ghosts"),
    ];
}

impl std::str::FromStr for Tab {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .iter()
            .find(|(_, n, _)| *n == text)
            .map(|(t, _, _)| *t)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|(_, n, _)| *n).collect();
                format!("{text:?} is not a tab ({})", names.join(", "))
            })
    }
}

/// The illumination curves of `a` (solid) and `b` (dashed, A/B).
fn illumination_ui(ui: &mut Ui, a: &Analysis, b: Option<&Analysis>) {
    ui.weak("on the focused film, for a scene of uniform radiance (cos⁴, pupil area, vignetting, Fresnel)");
    if !a.complete || b.is_some_and(|b| !b.complete) {
        ui.weak("computing the illumination curve…");
    }
    let curves = |x: &Analysis| -> [Vec<[f64; 2]>; 2] {
        [
            x.illumination
                .iter()
                .filter_map(|p| Some([p.image_height_mm, p.relative?]))
                .collect(),
            x.illumination
                .iter()
                .filter_map(|p| Some([p.image_height_mm, p.unvignetted_fraction?]))
                .collect(),
        ]
    };
    let colours = [Color32::from_rgb(230, 170, 40), Color32::from_rgb(90, 140, 230)];
    let names = ["relative illumination", "unvignetted fraction"];
    Plot::new("illumination")
        .height(220.0)
        .legend(Legend::default())
        .x_axis_label("image height (mm)")
        .show(ui, |p| {
            let prefix = if b.is_some() { "A: " } else { "" };
            for (k, curve) in curves(a).into_iter().enumerate() {
                p.line(Line::new(format!("{prefix}{}", names[k]), curve).color(colours[k]));
            }
            if let Some(b) = b {
                for (k, curve) in curves(b).into_iter().enumerate() {
                    p.line(
                        Line::new(format!("B: {} (dashed)", names[k]), curve)
                            .color(colours[k])
                            .style(egui_plot::LineStyle::dashed_loose()),
                    );
                }
            }
        });
}

fn wavelength_colour(um: f64) -> Color32 {
    if (um - F_LINE_UM).abs() < 1e-6 {
        Color32::from_rgb(70, 110, 240)
    } else if (um - C_LINE_UM).abs() < 1e-6 {
        Color32::from_rgb(220, 60, 50)
    } else {
        Color32::from_rgb(60, 170, 70)
    }
}

/// Draws the panel (image-quality images uncached).
pub fn analysis_ui(ui: &mut Ui, tab: &mut Tab, analysis: Option<&Analysis>) {
    analysis_ui_with(ui, tab, analysis, &mut QualityView::default());
}

/// Draws the panel with the quality tabs' options and cached images.
pub fn analysis_ui_with(ui: &mut Ui, tab: &mut Tab, analysis: Option<&Analysis>, view: &mut QualityView) {
    analysis_ui_ab(ui, tab, analysis, None, view);
}

/// [`analysis_ui_with`] with lens B's analysis (A/B) overlaid on the fans,
/// distortion, illumination and MTF tabs.
pub fn analysis_ui_ab(
    ui: &mut Ui,
    tab: &mut Tab,
    analysis: Option<&Analysis>,
    b: Option<&Analysis>,
    view: &mut QualityView,
) {
    ui.horizontal_wrapped(|ui| {
        for (t, _, label) in Tab::ALL {
            ui.selectable_value(tab, t, label);
        }
    });
    let Some(a) = analysis else {
        ui.label("computing…");
        return;
    };
    if matches!(tab, Tab::Fans | Tab::Spots) {
        let object = a.focus.object_distance_mm.map_or_else(
            || "object at infinity".to_owned(),
            |d| format!("object {:.3} m in front of the lens", d * 1e-3),
        );
        ui.weak(format!("{object}, on the focused film; F (blue), d (green), C (red)"));
    }
    match tab {
        Tab::Fans => fans_ui(ui, a, b),
        Tab::Distortion => {
            ui.weak("object at infinity: real chief-ray heights against f tan θ");
            Plot::new("distortion")
                .height(220.0)
                .legend(Legend::default())
                .x_axis_label("field (deg)")
                .y_axis_label("distortion (%)")
                .show(ui, |p| {
                    let name = if b.is_some() { "A" } else { "f tan θ" };
                    p.line(Line::new(name, a.distortion.clone()).color(Color32::from_rgb(60, 170, 70)));
                    if let Some(b) = b {
                        p.line(
                            Line::new("B (dashed)", b.distortion.clone())
                                .color(Color32::from_rgb(60, 170, 70))
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                    }
                });
        }
        Tab::Illumination => illumination_ui(ui, a, b),
        Tab::FirstOrder => first_order_ui(ui, a),
        Tab::Spots => spots_ui(ui, a),
        Tab::Mtf => quality_plots::mtf_ui_ab(ui, a, b),
        Tab::Psf => quality_plots::psf_ui(ui, a, view),
        Tab::Wavefront => quality_plots::wavefront_ui(ui, a, view),
        Tab::FieldCurves => quality_plots::field_curves_ui(ui, a),
        Tab::ColourFocus => quality_plots::colour_focus_ui(ui, a),
        Tab::ThroughFocus => quality_plots::through_focus_ui(ui, a),
        Tab::Ghosts => super::ghosts::ghosts_ui(ui, a, &mut view.ghosts),
    }
}

/// Grid steps of 1, 2 or 5 times a power of ten, about three to a plot,
/// so small plots still carry numbers on their axes.
pub(super) fn readable_spacer() -> Box<dyn Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark>> {
    egui_plot::uniform_grid_spacer(|input| {
        let range = (input.bounds.1 - input.bounds.0).abs().max(1e-12);
        let raw = range / 3.0;
        let decade = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|m| m * decade)
            .find(|&s| s >= raw)
            .unwrap_or(10.0 * decade);
        [step / 5.0, step, step * 5.0]
    })
}

/// An x axis whose short tick labels may sit closer than egui_plot's
/// default (60 px), for the narrow plots of three columns.
fn narrow_x_axis() -> egui_plot::AxisHints<'static> {
    egui_plot::AxisHints::new_x()
        .label_spacing(28.0..=40.0)
        .formatter(tick_label)
}

/// A y axis whose labels may sit closer than the default, for short plots.
fn short_y_axis() -> egui_plot::AxisHints<'static> {
    egui_plot::AxisHints::new_y()
        .label_spacing(14.0..=22.0)
        .formatter(tick_label)
}

/// A tick label with as many decimals as its grid step needs.
fn tick_label(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let decimals = (-mark.step_size.log10().floor()).max(0.0) as usize;
    let value = if mark.value.abs() < 1e-12 { 0.0 } else { mark.value };
    format!("{value:.decimals$}")
}

/// The fans of `a` at F, d and C; with `b` (A/B), B's d-line fans at the
/// same relative fields, dashed.
fn fans_ui(ui: &mut Ui, a: &Analysis, b: Option<&Analysis>) {
    if b.is_some() {
        ui.weak("B dashed (d line), at B's own 0, 0.7 and 1.0 of its field");
    }
    ui.columns(3, |cols| {
        for (k, col) in cols.iter_mut().enumerate() {
            match b {
                Some(b) => col.label(format!("A {:.1}°  B {:.1}°", a.fields_deg[k], b.fields_deg[k])),
                None => col.label(format!("{:.1}°", a.fields_deg[k])),
            };
            for (axis, name) in [(0, "ey vs Py (mm)"), (1, "ex vs Px (mm)")] {
                Plot::new(("fan", k, axis))
                    .height(120.0)
                    .custom_x_axes(vec![narrow_x_axis()])
                    .x_grid_spacer(readable_spacer())
                    .y_grid_spacer(readable_spacer())
                    .custom_y_axes(vec![short_y_axis().label(name)])
                    .show_axes([axis == 0, true])
                    .show(col, |p| {
                        let curve = |fan: &crate::optics::analysis::RayFan| -> Vec<[f64; 2]> {
                            fan.points.iter().filter_map(|q| Some([q.pupil, q.error_mm?])).collect()
                        };
                        fn pick(f: &FieldFans, axis: usize) -> &crate::optics::analysis::RayFan {
                            if axis == 0 { &f.tangential } else { &f.sagittal }
                        }
                        for f in a.fans.iter().filter(|f| f.field == k) {
                            let w = f.wavelength_um;
                            p.line(Line::new(format!("{w:.4} um"), curve(pick(f, axis))).color(wavelength_colour(w)));
                        }
                        for f in b.map_or(&[][..], |b| &b.fans[..]) {
                            let w = f.wavelength_um;
                            let primary = (w - F_LINE_UM).abs() > 1e-6 && (w - C_LINE_UM).abs() > 1e-6;
                            if f.field != k || !primary {
                                continue;
                            }
                            p.line(
                                Line::new("B", curve(pick(f, axis)))
                                    .color(wavelength_colour(w))
                                    .style(egui_plot::LineStyle::dashed_loose()),
                            );
                        }
                    });
            }
        }
    });
}

fn spots_ui(ui: &mut Ui, a: &Analysis) {
    ui.columns(3, |cols| {
        for (k, col) in cols.iter_mut().enumerate() {
            let Some(SpotPlot {
                points_um: points,
                rms_radius_um: rms,
            }) = a.spots.get(k)
            else {
                continue;
            };
            match rms {
                Ok(rms) => col.label(format!("{:.1}°  RMS {rms:.1} um", a.fields_deg[k])),
                Err(why) => col
                    .label(format!("{:.1}°  RMS —", a.fields_deg[k]))
                    .on_hover_text(why.as_str()),
            };
            Plot::new(("spot", k))
                .height(150.0)
                .custom_x_axes(vec![narrow_x_axis()])
                .data_aspect(1.0)
                .x_grid_spacer(readable_spacer())
                .y_grid_spacer(readable_spacer())
                .custom_y_axes(vec![short_y_axis()])
                .show(col, |p| {
                    p.points(
                        egui_plot::Points::new("rays", points.clone())
                            .radius(1.0)
                            .color(Color32::from_rgb(60, 170, 70)),
                    );
                });
        }
    });
}

fn first_order_ui(ui: &mut Ui, a: &Analysis) {
    let f = &a.first;
    egui::Grid::new("first-order").striped(true).show(ui, |ui| {
        let mut row = |label: &str, value: String| {
            ui.label(label);
            ui.label(value);
            ui.end_row();
        };
        row("EFL", format!("{:.4} mm", f.efl_mm));
        row("BFL", format!("{:.4} mm", f.bfl_mm));
        row("FFL", format!("{:.4} mm", f.ffl_mm));
        row("f-number", format!("f/{:.3}", f.f_number));
        row("working f-number", format!("f/{:.3}", a.focus.working_f_number));
        row(
            "entrance pupil",
            format!(
                "{:.4} mm at {:.4} mm",
                f.entrance_pupil_diameter_mm, f.entrance_pupil_position_mm
            ),
        );
        row(
            "exit pupil",
            format!(
                "{:.4} mm at {:.4} mm",
                f.exit_pupil_diameter_mm, f.exit_pupil_position_mm
            ),
        );
        row(
            "principal planes",
            format!(
                "{:.4} / {:.4} mm",
                f.front_principal_plane_mm, f.rear_principal_plane_mm
            ),
        );
        row("total track", format!("{:.4} mm", f.total_track_mm));
        row("Petzval sum", format!("{:.6} 1/mm", f.petzval_sum_per_mm));
        row("film distance", format!("{:.4} mm", a.focus.film_distance_mm));
        let field = a.fields_deg[2];
        row(
            "Seidel sums",
            format!("at {field:.1}° and the full pupil (object at infinity), mm"),
        );
        let sums = a.seidel.as_ref().ok();
        let reason = a.seidel.as_ref().err().map_or("", String::as_str);
        for (label, value) in [
            ("  S I spherical", sums.map(|s| s.spherical)),
            ("  S II coma", sums.map(|s| s.coma)),
            ("  S III astigmatism", sums.map(|s| s.astigmatism)),
            ("  S IV Petzval", sums.map(|s| s.petzval)),
            ("  S V distortion", sums.map(|s| s.distortion)),
        ] {
            ui.label(label);
            match value {
                Some(v) => ui.label(format!("{v:.6}")),
                None => ui.label("—").on_hover_text(reason),
            };
            ui.end_row();
        }
    });
}
