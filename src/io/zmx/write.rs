//! Export: a lens as a Zemax `.zmx` sequential file.

use crate::io::catalog::normalize_name;
use crate::optics::placement::Placement;
use crate::optics::{Lens, Medium};

use super::{MODEL_GLASS, breaks, departure};

/// `text` on one line: each run of line breaks, tabs and other control
/// characters (with the spaces around it) becomes one space, so a name
/// cannot add lines to a file it is written into.
#[must_use]
pub fn one_line(text: &str) -> String {
    text.split(char::is_control)
        .map(str::trim)
        .filter(|part| !part.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// A name as one Zemax token: Zemax splits its lines at white space, and
/// the vendors' Zemax catalogs spell glass and catalog names without it
/// (OHARA's "S-BSL 7" is `S-BSL7` in OHARA.AGF), which is also how the
/// import matches them.
#[must_use]
pub fn zemax_token(name: &str) -> String {
    name.chars().filter(|c| !c.is_whitespace() && !c.is_control()).collect()
}

/// Writes `lens` as `.zmx` text (mm; the aperture as ENPD when the lens is
/// defined by its entrance pupil, else the stop sized by its DIAM, FLOA).
#[must_use]
pub fn write_zmx(lens: &Lens) -> String {
    let mut out = String::new();
    let mut line = |s: String| {
        out.push_str(&s);
        out.push('\n');
    };
    line("VERS 240000 3 0".into());
    line("MODE SEQ".into());
    line(format!("NAME {}", one_line(&lens.name)));
    // Notes as Zemax's NOTE lines, one a line of text (read back the same).
    for note in lens.notes.lines().map(one_line).filter(|n| !n.is_empty()) {
        line(format!("NOTE 0 {note}"));
    }
    line("UNIT MM X W X CM MR CPMM".into());
    // The aperture as the lens defines it: its entrance pupil while that
    // definition holds, else the stop's own size.
    match lens.current_entrance_pupil() {
        Some(pupil) => line(format!("ENPD {:.17E}", pupil.diameter_mm)),
        None => line("FLOA".into()),
    }
    // The design wavelengths, the primary among them, and the design
    // field angles, as Zemax lists them (FTYP: angles, count of each).
    let mut wavelengths = lens.wavelengths_um.clone();
    if !wavelengths.contains(&lens.design_wavelength_um) {
        wavelengths.push(lens.design_wavelength_um);
    }
    let primary = wavelengths
        .iter()
        .position(|&w| w == lens.design_wavelength_um)
        .map_or(1, |i| i + 1);
    if !lens.fields_deg.is_empty() {
        line(format!(
            "FTYP 0 0 {} {} 0 0 0",
            lens.fields_deg.len(),
            wavelengths.len()
        ));
        let fields: Vec<String> = lens.fields_deg.iter().map(|f| format!("{f:.17E}")).collect();
        line(format!("XFLN {}", vec!["0"; fields.len()].join(" ")));
        line(format!("YFLN {}", fields.join(" ")));
    }
    for (k, w) in wavelengths.iter().enumerate() {
        line(format!("WAVM {} {w:.10E} 1", k + 1));
    }
    line(format!("PWAV {primary}"));
    let mut makers: Vec<String> = Vec::new();
    for s in &lens.surfaces {
        if let Medium::Glass(g) = &s.medium
            && !makers.iter().any(|m| normalize_name(m) == normalize_name(&g.maker))
        {
            makers.push(g.maker.clone());
        }
    }
    if !makers.is_empty() {
        let tokens: Vec<String> = makers.iter().map(|m| zemax_token(m)).collect();
        line(format!("GCAT {}", tokens.join(" ")));
    }
    line("SURF 0".into());
    line("  TYPE STANDARD".into());
    line("  CURV 0.0".into());
    line("  DISZ INFINITY".into());
    let z = lens.vertex_positions_mm();
    let mut number = 0;
    let mut next_surface = |line: &mut dyn FnMut(String)| {
        number += 1;
        line(format!("SURF {number}"));
    };
    let moved: Vec<_> = lens.placements.iter().filter(|g| !g.placement.is_identity()).collect();
    for (i, s) in lens.surfaces.iter().enumerate() {
        // A moved group: a break before it, and after it a return to the
        // pivot along the group's axis and the inverse break.
        let opens = moved.iter().find(|g| g.first == i);
        let closes = moved.iter().find(|g| g.last == i);
        if let Some(g) = opens {
            next_surface(&mut line);
            write_break(&mut line, &g.placement, 0.0);
        }
        next_surface(&mut line);
        let departure = departure::to_zmx(&s.departure);
        let kind = match &departure {
            Some((kind, _)) => kind,
            None if s.has_asphere() => "EVENASPH",
            None => "STANDARD",
        };
        line(format!("  TYPE {kind}"));
        if s.is_stop {
            line("  STOP".into());
        }
        line(format!("  CURV {:.17E}", s.curvature_per_mm()));
        let thickness_mm = match closes {
            Some(g) => -(z[i] - z[g.first]),
            None => s.thickness_mm,
        };
        line(format!("  DISZ {thickness_mm:.17E}"));
        match &s.medium {
            // Zemax's mirror: the index after it is the one before.
            _ if s.mirror => line("  GLAS MIRROR 0 0".into()),
            Medium::Air => {}
            // A melt has no Zemax spelling besides a model glass of its
            // own nd and Vd (RON keeps the catalogue glass and the offsets).
            Medium::Glass(g) if !g.melt.is_nominal() => line(format!(
                "  GLAS {MODEL_GLASS} 1 0 {:.10} {:.6} 0 0 0 0 0 0",
                g.nd + g.melt.delta_nd,
                g.vd + g.melt.delta_vd
            )),
            Medium::Glass(g) => line(format!(
                "  GLAS {} 0 0 {:.10} {:.6} 0 0 0 0 0 0",
                zemax_token(&g.name),
                g.nd,
                g.vd
            )),
            // Zemax's own spelling of a model glass (nd, Vd columns).
            Medium::Model { nd, vd } => line(format!("  GLAS {MODEL_GLASS} 1 0 {nd:.10} {vd:.6} 0 0 0 0 0 0")),
            Medium::Constant { index } => line(format!("  GLAS {MODEL_GLASS} 1 0 {index:.10} 0 0 0 0 0 0 0")),
        }
        // An automatic semi-aperture stays automatic (no DIAM); so does a
        // stop floating on the entrance pupil.
        let floating_stop = s.is_stop && lens.current_entrance_pupil().is_some();
        if !(s.automatic_aperture || floating_stop) {
            line(format!("  DIAM {:.17E}", s.semi_aperture_mm));
        }
        if s.obscuration_radius_mm > 0.0 {
            line(format!("  OBSC 0 {:.17E} 0", s.obscuration_radius_mm));
        }
        if s.conic != 0.0 {
            line(format!("  CONI {:.17E}", s.conic));
        }
        if let Some((_, lines)) = departure {
            lines.into_iter().for_each(&mut line);
        } else if s.has_asphere() {
            for (k, a) in s.asphere.iter().enumerate() {
                line(format!("  PARM {} {:.17E}", k + 1, a));
            }
        }
        if let Some(g) = closes {
            next_surface(&mut line);
            write_break(&mut line, &g.placement.inverse(), (z[i] - z[g.first]) + s.thickness_mm);
        }
    }
    next_surface(&mut line);
    line("  TYPE STANDARD".into());
    line("  CURV 0.0".into());
    line("  DISZ 0".into());
    out
}

/// A COORDBRK surface for `placement`, followed by `thickness_mm`.
fn write_break(line: &mut dyn FnMut(String), placement: &Placement, thickness_mm: f64) {
    line("  TYPE COORDBRK".into());
    line("  CURV 0.0".into());
    line(format!("  DISZ {thickness_mm:.17E}"));
    breaks::parm_lines(placement).into_iter().for_each(line);
}
