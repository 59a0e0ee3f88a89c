//! Analyses against independent relations: third-order theory for small
//! apertures and fields, symmetry of fans, focus geometry, colour.

use glam::DVec3;
use lensbench::io::library::{default_lens, find_shipped};
use lensbench::optics::analysis::fan::{FanAxis, FanSpec, ray_fan};
use lensbench::optics::analysis::{
    Analyzer, DistortionMapping, chief_ray, chromatic_aberration, on_axis_rms_spot, spot_diagram,
};
use lensbench::optics::focus::focus;
use lensbench::optics::ghost::{Ghost, GhostOptions, ghost_analysis, ghost_pairs, ghost_ray_paths, ghost_steps};
use lensbench::optics::medium::{C_LINE_UM, F_LINE_UM};
use lensbench::optics::seidel::SeidelSums;
use lensbench::optics::trace::{Ray, TraceOptions};
use lensbench::optics::{FirstOrder, Lens, Medium, Surface};

const D: f64 = 0.5875618;

fn shipped(id: &str) -> Lens {
    find_shipped(id).unwrap().load().unwrap()
}

fn plano_convex() -> Lens {
    let mut front = Surface::spherical(50.0, 4.0, Medium::Constant { index: 1.5 }, 8.0);
    front.is_stop = true;
    Lens::new("pcx", vec![front, Surface::spherical(0.0, 0.0, Medium::Air, 8.0)])
}

#[test]
fn seidel_spherical_predicts_small_aperture_transverse_aberration() {
    // Welford: the marginal transverse aberration at the paraxial focus is
    // S_I / (2 n' u') times rho^3 to third order.
    let lens = plano_convex();
    let an = Analyzer::new(&lens, D).unwrap();
    let s = SeidelSums::compute(&lens, &an.model, &an.first, 0.0).unwrap();
    let epr = 0.5 * an.first.entrance_pupil_diameter_mm;
    let u_out = an.model.trace(epr, 0.0).last().unwrap().nu_after;
    let third_order = s.spherical / (2.0 * u_out);
    let rho = 0.05;
    let ray = Ray {
        origin: DVec3::new(0.0, rho * epr, -1.0),
        direction: DVec3::Z,
    };
    let out = an.system.trace(ray, TraceOptions::GEOMETRIC).ray().unwrap();
    let ta = out.at_z(an.paraxial_focus_z_mm()).unwrap().y;
    let predicted = third_order * rho.powi(3);
    assert!(
        (ta / predicted - 1.0).abs() < 0.01,
        "real {ta} vs third order {predicted}"
    );
}

#[test]
fn seidel_distortion_predicts_small_field_distortion() {
    // Third-order distortion at field θ: S_V / (2 n' u') over the image
    // height, the same sign convention as above.
    let lens = shipped("wide-22mm");
    let an = Analyzer::new(&lens, D).unwrap();
    let field = 1.0f64.to_radians();
    let s = SeidelSums::compute(&lens, &an.model, &an.first, field).unwrap();
    let epr = 0.5 * an.first.entrance_pupil_diameter_mm;
    let u_out = an.model.trace(epr, 0.0).last().unwrap().nu_after;
    let ideal = an.first.efl_mm * field.tan();
    let predicted = 100.0 * s.distortion / (2.0 * u_out) / ideal;
    let chief = chief_ray(&an, field, an.paraxial_focus_z_mm()).unwrap();
    let real = chief.distortion_percent(an.first.efl_mm, DistortionMapping::FTanTheta);
    assert!(
        (real / predicted - 1.0).abs() < 0.02,
        "real {real} % vs third order {predicted} %"
    );
}

#[test]
fn fisheye_follows_f_theta_not_f_tan_theta() {
    let lens = shipped("fisheye-10mm");
    let an = Analyzer::new(&lens, D).unwrap();
    let chief = chief_ray(&an, 60f64.to_radians(), an.paraxial_focus_z_mm()).unwrap();
    let f_tan = chief.distortion_percent(an.first.efl_mm, DistortionMapping::FTanTheta);
    let f_theta = chief.distortion_percent(an.first.efl_mm, DistortionMapping::FTheta);
    assert!(f_tan < -30.0, "strong barrel against f tan θ: {f_tan}");
    assert!(f_theta.abs() < 5.0, "close to equidistant: {f_theta}");
}

/// An unclipped 21-ray fan.
fn spec(field_deg: f64, object_distance_mm: Option<f64>, axis: FanAxis, image_z_mm: f64) -> FanSpec {
    FanSpec {
        field_rad: field_deg.to_radians(),
        object_distance_mm,
        axis,
        rays: 21,
        image_z_mm,
        reference_mm: None,
        clip: false,
    }
}

fn fan(an: &Analyzer, field_deg: f64, axis: FanAxis) -> Vec<(f64, f64)> {
    ray_fan(an, spec(field_deg, None, axis, an.paraxial_focus_z_mm()))
        .unwrap()
        .points
        .iter()
        .map(|p| (p.pupil, p.error_mm.expect("unclipped ray")))
        .collect()
}

#[test]
fn on_axis_fans_are_odd_and_rotationally_symmetric() {
    let an = Analyzer::new(&default_lens(), D).unwrap();
    let t = fan(&an, 0.0, FanAxis::Tangential);
    let s = fan(&an, 0.0, FanAxis::Sagittal);
    for i in 0..t.len() {
        let j = t.len() - 1 - i;
        assert!((t[i].1 + t[j].1).abs() < 1e-9, "odd: {:?} {:?}", t[i], t[j]);
        assert!((t[i].1 - s[i].1).abs() < 1e-9, "symmetric");
    }
    assert!(t[10].1.abs() < 1e-12, "chief ray has no error");
}

#[test]
fn off_axis_fan_passes_through_the_chief_ray() {
    let an = Analyzer::new(&default_lens(), D).unwrap();
    let t = fan(&an, 15.0, FanAxis::Tangential);
    assert!(t[10].1.abs() < 1e-9);
    assert!(t.iter().any(|p| p.1.abs() > 1e-3), "off-axis aberrations are visible");
}

#[test]
fn aimed_spot_on_axis_agrees_with_the_paraxial_pupil_spot() {
    // With the stop on the first surface the real and paraxial entrance
    // pupils coincide, so aiming at the stop fills the same pupil.
    let an = Analyzer::new(&plano_convex(), D).unwrap();
    let z = an.paraxial_focus_z_mm();
    let aimed = spot_diagram(&an, 0.0, z, 12, TraceOptions::GEOMETRIC);
    let paraxial = on_axis_rms_spot(&an, z, 12);
    let (a, p) = (aimed.rms_radius_mm.unwrap(), paraxial.rms_radius_mm.unwrap());
    assert!((a / p - 1.0).abs() < 1e-6, "{a} vs {p}");
    assert!(aimed.centroid_mm.unwrap().length() < 1e-9);
    assert!(aimed.geometric_radius_mm.unwrap() >= a);
}

#[test]
fn a_lens_no_chief_ray_leaves_the_axis_through_has_no_angle_of_view() {
    // A 0.01 mm ball-like surface 100 mm behind the stop: a chief ray
    // tilted by more than 1e-4 rad passes beside it, so the bisection for
    // the film's corner collapses onto the axis. That is not an angle of
    // view of 0 degrees: it is none, and the reason says why.
    let mut stop = Surface::spherical(f64::INFINITY, 100.0, Medium::Air, 5.0);
    stop.is_stop = true;
    let tiny = Surface::spherical(0.01, 0.005, Medium::Constant { index: 1.5 }, 0.005);
    let back = Surface::spherical(-0.01, 1.0, Medium::Air, 0.005);
    let lens = Lens::new("pinhead", vec![stop, tiny, back]);
    let an = Analyzer::new(&lens, D).unwrap();
    let why = lensbench::optics::dof::angle_of_view(&an, 36.0, 24.0).unwrap_err();
    assert!(why.contains("no real chief ray off the axis"), "{why}");
    // A lens with chief rays gives an angle, however small the film.
    let an = Analyzer::new(&plano_convex(), D).unwrap();
    let aov = lensbench::optics::dof::angle_of_view(&an, 1e-3, 1e-3).unwrap();
    assert!(aov.diagonal_deg > 0.0 && aov.diagonal_deg < 1e-3, "{aov:?}");
}

#[test]
fn a_field_whose_rays_are_all_vignetted_has_no_spot_size() {
    // The plano-convex lens with its clear apertures closed to a pinhole
    // off the beam: every ray is clipped, and the spot says so instead of
    // measuring 0.
    let mut lens = plano_convex();
    for s in &mut lens.surfaces {
        if !s.is_stop {
            s.semi_aperture_mm = 1e-6;
        }
    }
    let an = Analyzer::new(&lens, D).unwrap();
    let z = an.paraxial_focus_z_mm();
    let clipped = TraceOptions {
        clip: true,
        fresnel: false,
    };
    let spot = spot_diagram(&an, 0.0, z, 8, clipped);
    assert!(spot.points.is_empty(), "{} rays arrived", spot.points.len());
    assert_eq!(
        (spot.rms_radius_mm, spot.geometric_radius_mm, spot.centroid_mm),
        (None, None, None)
    );
    let why = spot.missing_reason().unwrap();
    assert!(
        why.contains("vignetted") && why.contains(&spot.launched.to_string()),
        "{why}"
    );
    // With rays through, there is a size and no reason.
    let open = spot_diagram(&an, 0.0, z, 8, TraceOptions::GEOMETRIC);
    assert!(open.rms_radius_mm.is_some() && open.missing_reason().is_none());
}

#[test]
fn best_focus_at_infinity_minimises_the_rms_spot() {
    let lens = default_lens();
    let an = Analyzer::new(&lens, D).unwrap();
    let f = focus(&lens, None, D).unwrap();
    let z = an.system.last_vertex_z_mm() + f.film_distance_mm;
    let rms = |dz: f64| on_axis_rms_spot(&an, z + dz, 24).rms_radius_mm.unwrap();
    assert!(
        rms(0.0) < rms(0.01) && rms(0.0) < rms(-0.01),
        "{} {} {}",
        rms(-0.01),
        rms(0.0),
        rms(0.01)
    );
    assert!(rms(0.0) < rms(f.paraxial_film_distance_mm - f.film_distance_mm));
}

#[test]
fn close_focus_follows_newtons_lens_equation() {
    // Newton: x x' = -f^2 from the focal points; the film then sits
    // f^2 / x beyond the rear focal point, x the object's distance from the
    // front focal point.
    let lens = default_lens();
    let fo = FirstOrder::compute(&lens, D).unwrap();
    let f = focus(&lens, Some(0.8), D).unwrap();
    let object = f.object_distance_mm.unwrap();
    let x = object + fo.ffl_mm;
    let newton_film = fo.bfl_mm + fo.efl_mm * fo.efl_mm / x;
    assert!(
        (f.film_distance_mm - newton_film).abs() < 0.05,
        "{} vs {newton_film}",
        f.film_distance_mm
    );
    assert!((object + fo.lens_length_mm + f.film_distance_mm - 800.0).abs() < 1e-9);
}

#[test]
fn colour_matches_first_order_at_f_and_c() {
    let lens = shipped("petzval-85mm");
    let an = Analyzer::new(&lens, D).unwrap();
    let color = chromatic_aberration(&lens, &an, 10f64.to_radians()).unwrap();
    let bfl = |l| FirstOrder::compute(&lens, l).unwrap().bfl_mm;
    assert!((color.longitudinal_mm - (bfl(F_LINE_UM) - bfl(C_LINE_UM))).abs() < 1e-12);
    assert!(
        color.longitudinal_mm < -0.5,
        "the old Petzval is far from achromatic: {}",
        color.longitudinal_mm
    );
    // Constant-index lenses have no colour at all.
    let dat = lensbench::io::load_lens(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/lenses/pbrt/dgauss.50mm.dat"
    )))
    .unwrap();
    let an = Analyzer::new(&dat, D).unwrap();
    let none = chromatic_aberration(&dat, &an, 10f64.to_radians()).unwrap();
    assert_eq!((none.longitudinal_mm, none.lateral_mm), (0.0, 0.0));
}

/// A fan of the default lens's field `field_deg` for an object plane
/// `object_mm` in front of it, on the plane `image_z_mm`.
fn fan_at(an: &Analyzer, field_deg: f64, object_mm: Option<f64>, image_z_mm: f64) -> Vec<f64> {
    ray_fan(an, spec(field_deg, object_mm, FanAxis::Tangential, image_z_mm))
        .unwrap()
        .points
        .iter()
        .map(|p| p.error_mm.expect("unclipped ray"))
        .collect()
}

#[test]
fn finite_object_fans_approach_the_infinite_ones_and_focus_where_the_lens_focuses() {
    use lensbench::optics::analysis::chief_of;
    use lensbench::optics::focus::focus_with;
    let an = Analyzer::new(&default_lens(), D).unwrap();
    let z_inf = an.paraxial_focus_z_mm();
    // A distant object plane (10 km) gives the infinite fan: its image
    // lies f^2 / d = 0.25 um behind, which moves the fan by less than 0.1 um.
    let far = fan_at(&an, 10.0, Some(1e7), z_inf);
    let inf = fan_at(&an, 10.0, None, z_inf);
    for (a, b) in far.iter().zip(&inf) {
        assert!((a - b).abs() < 1e-4, "{a} vs {b}");
    }
    // At 0.5 m the image moves back: on the plane the lens focuses that
    // object on, the axial fan is far tighter than on the infinity focus.
    let focus = focus_with(&an, Some(0.5)).unwrap();
    let d = focus.object_distance_mm.unwrap();
    let z_near = an.system.last_vertex_z_mm() + focus.film_distance_mm;
    let spread = |f: &[f64]| f.iter().map(|e| e * e).sum::<f64>().sqrt();
    let on_focus = spread(&fan_at(&an, 0.0, Some(d), z_near));
    let on_infinity = spread(&fan_at(&an, 0.0, Some(d), z_inf));
    assert!(on_focus * 5.0 < on_infinity, "{on_focus} vs {on_infinity}");
    // A small field's chief ray lands at the paraxial image of its object
    // point: height = magnification x object height.
    let z_paraxial = an.system.last_vertex_z_mm() + focus.paraxial_film_distance_mm;
    let field = 1f64.to_radians();
    let (_, h) = chief_of(&an, field, Some(d), z_paraxial).unwrap();
    let y_object = -(d + an.first.entrance_pupil_position_mm) * field.tan();
    let expected = focus.magnification * y_object;
    assert!((h - expected).abs() < 2e-3 * expected.abs(), "{h} vs {expected}");
}

#[test]
fn the_fisheye_full_field_fans_exist_for_a_near_object_too() {
    let lens = find_shipped("fisheye-10mm").unwrap().load().unwrap();
    let an = Analyzer::new(&lens, D).unwrap();
    let z = an.paraxial_focus_z_mm();
    let full = lensbench::optics::analysis::max_field_rad(&an, lens.film.half_diagonal_mm()).to_degrees();
    assert!(full > 80.0, "{full}");
    for object in [None, Some(1943.0), Some(300.0)] {
        let f = ray_fan(&an, spec(full, object, FanAxis::Tangential, z)).unwrap_or_else(|e| panic!("{object:?}: {e}"));
        let traced = f.points.iter().filter(|p| p.error_mm.is_some()).count();
        assert!(traced > 15, "{object:?}: {traced} rays");
    }
}

#[test]
fn the_widest_unvignetted_field_is_the_fisheyes_image_circle() {
    use lensbench::optics::analysis::{chief_ray, max_field_rad, widest_unvignetted_field_rad};
    let lens = find_shipped("fisheye-10mm").unwrap().load().unwrap();
    let an = Analyzer::new(&lens, D).unwrap();
    let corner = max_field_rad(&an, lens.film.half_diagonal_mm());
    let edge = widest_unvignetted_field_rad(&an, corner, None);
    assert!(
        edge < corner - 1e-3,
        "the fisheye's circle is inside the film: {edge} vs {corner}"
    );
    // Its chief ray lands inside the film diagonal, and a little wider
    // field is blocked somewhere.
    let z = an.paraxial_focus_z_mm();
    assert!(chief_ray(&an, edge, z).unwrap().image_height_mm < lens.film.half_diagonal_mm());
    let h = chief_ray(&an, edge, z).unwrap().image_height_mm;
    // The film's irradiance (pupil integration, another path) is there
    // inside that height and gone well beyond it.
    let film = z - an.system.last_vertex_z_mm();
    let curve = lensbench::optics::illumination::illumination_curve(&an, film, lens.film.half_diagonal_mm(), 40, 16);
    let at = |mm: f64| {
        curve
            .iter()
            .min_by(|a, b| {
                (a.image_height_mm - mm)
                    .abs()
                    .total_cmp(&(b.image_height_mm - mm).abs())
            })
            .unwrap()
            .relative
            .unwrap()
    };
    assert!(at(h - 1.5) > 0.05, "lit inside the circle: {}", at(h - 1.5));
    assert!(at(h + 3.0) < 0.01, "dark outside it: {}", at(h + 3.0));
    // A wider limit does not pass the edge.
    assert!(widest_unvignetted_field_rad(&an, edge + 0.01, None) < edge + 0.01);
    // The double Gauss covers its film: the limit comes back.
    let dg = Analyzer::new(&default_lens(), D).unwrap();
    let dg_corner = max_field_rad(&dg, 21.63);
    assert_eq!(widest_unvignetted_field_rad(&dg, dg_corner, None), dg_corner);
}

#[test]
fn a_shipped_lens_has_every_pair_ranked_with_finite_numbers_and_drawable_paths() {
    let lens = default_lens();
    let a = Analyzer::new(&lens, 0.5876).unwrap();
    let o = GhostOptions {
        field_rad: 10f64.to_radians(),
        object_distance_mm: None,
        film_z_mm: a.paraxial_focus_z_mm(),
        coatings: Vec::new(),
        rays_across: 24,
        coc_mm: 0.03,
    };
    let result = ghost_analysis(&a, &o).unwrap();
    let pairs = ghost_pairs(&a).count();
    assert_eq!(result.ghosts.len(), pairs);
    let faces = (0..a.system.len())
        .filter(|&k| a.system.surface_at(k).n_before != a.system.surface_at(k).n_after)
        .count();
    assert_eq!(pairs, faces * (faces - 1) / 2);
    assert!(
        result
            .ghosts
            .windows(2)
            .all(|w| Ghost::stronger_first(&w[0], &w[1]).is_le())
    );
    for g in &result.ghosts {
        assert!(g.paraxial.irradiance_ratio.is_finite() && g.paraxial.irradiance_ratio >= 0.0);
        if let Ok(r) = g.real {
            assert!(r.energy_fraction > 0.0 && r.energy_fraction < 0.05, "{g:?}");
            assert!(r.rms_radius_mm.is_finite());
        }
    }
    let top = result.ghosts[0];
    let paths = ghost_ray_paths(&a, &o, top.later_surface, top.earlier_surface, 9);
    assert!(!paths.is_empty(), "the strongest ghost reaches the film");
    let steps = ghost_steps(top.later_surface, top.earlier_surface, a.system.len()).len();
    assert!(paths.iter().all(|p| p.len() == steps + 2));
    assert!((paths[0].last().unwrap().z - o.film_z_mm).abs() < 1e-9);
}
