//! The Optimise window: the merit's variables and operands (target,
//! weight, current value, share of the merit), Run / Stop, the default
//! merit in one click, "hold the focal length" for edits by hand, and the
//! merit against iteration.

use egui::{Color32, DragValue, Grid, RichText, Ui};
use egui_plot::{Line, Plot};

use super::optimizer::Optimizer;
use crate::optics::medium::D_LINE_UM;
use crate::optics::optimize::{Kind, Operand, Quantity, Variable};

/// What the window asks of the app.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptimizeAction {
    /// Nothing.
    None,
    /// Start a run.
    Run,
    /// Stop the run (the best lens is kept).
    Stop,
    /// Replace the merit by the default one for the lens.
    DefaultMerit,
    /// The merit changed: evaluate it again.
    Changed,
}

/// The operand kinds the "add" row offers.
const ADDABLE: [&str; 7] = [
    "RMS spot",
    "EFL",
    "distortion %",
    "chief-ray angle",
    "RMS wavefront",
    "longitudinal colour",
    "total track",
];

/// The window's own inputs (the add row).
#[derive(Clone, Debug, PartialEq)]
pub struct AddRow {
    kind: usize,
    field_deg: f64,
    wavelength_um: f64,
}

impl Default for AddRow {
    fn default() -> Self {
        Self {
            kind: 0,
            field_deg: 0.0,
            wavelength_um: D_LINE_UM,
        }
    }
}

impl AddRow {
    fn operand(&self) -> Operand {
        let (field_deg, wavelength_um) = (self.field_deg, self.wavelength_um);
        let (quantity, weight) = match self.kind {
            0 => (
                Quantity::RmsSpot {
                    field_deg,
                    wavelength_um,
                    rings: 6,
                },
                10.0,
            ),
            1 => (Quantity::Efl, 1.0),
            2 => (Quantity::Distortion { field_deg }, 1.0),
            3 => (Quantity::ChiefRayAngle { field_deg }, 1.0),
            4 => (
                Quantity::RmsWavefront {
                    field_deg,
                    wavelength_um,
                },
                1.0,
            ),
            5 => (Quantity::LongitudinalColor, 1.0),
            _ => (Quantity::TotalTrack, 1.0),
        };
        Operand::new(quantity, 0.0, weight)
    }
}

/// Draws the window's content.
pub fn optimize_ui(ui: &mut Ui, opt: &mut Optimizer, add: &mut AddRow) -> OptimizeAction {
    let mut action = OptimizeAction::None;
    let running = opt.is_running();
    ui.horizontal(|ui| {
        if ui
            .add_enabled(!running, egui::Button::new("Default merit"))
            .on_hover_text(
                "spots over the lens's fields and wavelengths, the focal length held, glass and air kept buildable",
            )
            .clicked()
        {
            action = OptimizeAction::DefaultMerit;
        }
        if running {
            if ui.button("Stop").clicked() {
                action = OptimizeAction::Stop;
            }
        } else if ui.button("Run").clicked() {
            action = OptimizeAction::Run;
        }
        ui.checkbox(&mut opt.hold_efl, "hold the focal length").on_hover_text(
            "edits by hand re-solve the last surface's radius so the EFL stays (a marginal-ray-angle solve)",
        );
    });
    if let Some(m) = &opt.message {
        ui.label(m.clone());
    }
    if let Some(e) = &opt.evaluation {
        let note = if e.clipped_rays > 0 {
            format!("  ({} rays stopped by fixed apertures)", e.clipped_rays)
        } else {
            String::new()
        };
        ui.label(RichText::new(format!("merit {:.6}{note}", e.merit)).strong());
    }
    if variables_ui(ui, opt, running) {
        action = OptimizeAction::Changed;
    }
    if operands_ui(ui, opt, running, add) {
        action = OptimizeAction::Changed;
    }
    history_ui(ui, &opt.history);
    action
}

fn variables_ui(ui: &mut Ui, opt: &mut Optimizer, running: bool) -> bool {
    let mut changed = false;
    ui.separator();
    ui.label(RichText::new("Variables").strong());
    ui.weak("toggle V beside a radius or thickness in the table to add or remove it");
    let mut remove = None;
    ui.horizontal_wrapped(|ui| {
        for (k, v) in opt.merit.variables.iter().enumerate() {
            if *v == Variable::FilmDistance {
                continue;
            }
            if ui
                .add_enabled(!running, egui::Button::new(format!("{} ×", v.label())))
                .on_hover_text("remove this variable")
                .clicked()
            {
                remove = Some(k);
            }
        }
        let mut film = opt.merit.variables.contains(&Variable::FilmDistance);
        if ui
            .add_enabled(!running, egui::Checkbox::new(&mut film, "film distance"))
            .changed()
        {
            if film {
                opt.merit.variables.push(Variable::FilmDistance);
            } else {
                opt.merit.variables.retain(|v| *v != Variable::FilmDistance);
            }
            changed = true;
        }
    });
    if let Some(k) = remove {
        let v = opt.merit.variables.remove(k);
        opt.merit.bounds.retain(|b| b.variable != v);
        changed = true;
    }
    changed
}

fn operands_ui(ui: &mut Ui, opt: &mut Optimizer, running: bool, add: &mut AddRow) -> bool {
    let mut changed = false;
    ui.separator();
    ui.label(RichText::new("Operands").strong());
    let merit = opt.evaluation.as_ref().map_or(0.0, |e| e.merit);
    let mut remove = None;
    egui::ScrollArea::vertical()
        .max_height(260.0)
        .id_salt("operands")
        .show(ui, |ui| {
            Grid::new("operands").striped(true).num_columns(7).show(ui, |ui| {
                for h in ["quantity", "kind", "target", "weight", "value", "share", ""] {
                    ui.label(RichText::new(h).strong());
                }
                ui.end_row();
                for (i, op) in opt.merit.operands.iter_mut().enumerate() {
                    ui.label(op.quantity.short_label()).on_hover_text(op.quantity.label());
                    ui.label(match op.kind {
                        Kind::Equal => "=",
                        Kind::AtLeast => "≥",
                        Kind::AtMost => "≤",
                    });
                    changed |= ui
                        .add_enabled(!running, DragValue::new(&mut op.target).speed(0.01).max_decimals(6))
                        .on_hover_text(format!("operand {} target", i + 1))
                        .changed();
                    changed |= ui
                        .add_enabled(
                            !running,
                            DragValue::new(&mut op.weight)
                                .speed(0.1)
                                .range(0.0..=1e6)
                                .max_decimals(4),
                        )
                        .on_hover_text(format!("operand {} weight", i + 1))
                        .changed();
                    match opt
                        .evaluation
                        .as_ref()
                        .and_then(|e| e.values.get(i).zip(e.residuals.get(i)))
                    {
                        Some((v, r)) => {
                            ui.label(format!("{v:.6}"));
                            if merit > 0.0 {
                                ui.label(format!("{:.1}%", 100.0 * r * r / merit));
                            } else {
                                ui.label("—").on_hover_text("the merit is zero");
                            }
                        }
                        None => {
                            ui.label("—").on_hover_text("not evaluated: see the message above");
                            ui.label("—");
                        }
                    }
                    if ui.add_enabled(!running, egui::Button::new("×")).clicked() {
                        remove = Some(i);
                    }
                    ui.end_row();
                }
            });
        });
    if let Some(i) = remove {
        opt.merit.operands.remove(i);
        changed = true;
    }
    ui.horizontal(|ui| {
        let name = ui.label("add");
        egui::ComboBox::from_id_salt("add operand")
            .selected_text(ADDABLE[add.kind])
            .show_ui(ui, |ui| {
                for (k, name) in ADDABLE.iter().enumerate() {
                    ui.selectable_value(&mut add.kind, k, *name);
                }
            })
            .response
            .labelled_by(name.id);
        let field = ui.label("field °");
        ui.add(DragValue::new(&mut add.field_deg).speed(0.1).range(0.0..=89.0))
            .labelled_by(field.id);
        let wavelength = ui.label("λ µm");
        ui.add(DragValue::new(&mut add.wavelength_um).speed(0.001).range(0.36..=0.83))
            .labelled_by(wavelength.id);
        if ui.add_enabled(!running, egui::Button::new("add operand")).clicked() {
            opt.merit.operands.push(add.operand());
            changed = true;
        }
    });
    changed
}

fn history_ui(ui: &mut Ui, history: &[f64]) {
    ui.separator();
    if history.is_empty() {
        ui.weak("merit against iteration: run to see it");
        return;
    }
    let points: Vec<[f64; 2]> = history
        .iter()
        .enumerate()
        .filter(|(_, m)| **m > 0.0)
        .map(|(i, m)| [(i + 1) as f64, m.log10()])
        .collect();
    Plot::new("merit history")
        .height(160.0)
        .x_axis_label("iteration")
        .y_axis_label("log10 merit")
        .show(ui, |p| {
            p.line(Line::new("merit", points).color(Color32::from_rgb(230, 170, 40)))
        });
}
