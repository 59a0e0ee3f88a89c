//! Picking depth through the lens: which scene point a pixel sees, and the
//! focus distance that would make it sharp (click-to-focus).

use glam::DVec2;

use super::camera::LensCamera;
use super::scene::Scene;
use crate::optics::FilmSize;

/// The film point (mm, film centre at the origin) of an image point `uv`
/// in [0, 1]^2 (x right, y down). The lens turns the image upside down and
/// mirrors it, so the picture's top row lies at film -y and its right
/// column at film -x: read that way the picture is upright and unmirrored.
#[must_use]
pub fn film_point_for_uv(film: FilmSize, uv: DVec2) -> DVec2 {
    DVec2::new(-(uv.x - 0.5) * film.width_mm, (uv.y - 0.5) * film.height_mm)
}

/// Pupil samples tried in turn: the centre first (the chief ray), then
/// points around it, for film points whose pupil centre is vignetted.
const PUPIL_TRIES: [[f64; 2]; 5] = [[0.5, 0.5], [0.3, 0.5], [0.7, 0.5], [0.5, 0.3], [0.5, 0.7]];

/// A camera and scene to pick depths in (shared with the UI by the render
/// worker; tracing one ray costs microseconds).
#[derive(Clone, Debug)]
pub struct DepthPicker {
    camera: LensCamera,
    scene: Scene,
}

impl DepthPicker {
    /// A picker over `camera` and `scene`.
    #[must_use]
    pub fn new(camera: LensCamera, scene: Scene) -> Self {
        Self { camera, scene }
    }

    /// The focus distance (object plane to film, m: the camera settings'
    /// convention) that brings the scene point seen at image point `uv`
    /// into focus: the depth of that point along the optical axis plus the
    /// film's distance behind the first vertex. None when no ray through
    /// the lens from there hits anything (sky, or a fully vignetted
    /// corner).
    #[must_use]
    pub fn focus_distance_at(&self, uv: DVec2) -> Option<f64> {
        let film_mm = film_point_for_uv(self.camera.film(), uv);
        let design = self.camera.lens().design_wavelength_um;
        let film_z_m = self.camera.pupil(design).film_z_mm * 1e-3;
        PUPIL_TRIES.iter().find_map(|p| {
            let ray = self.camera.generate_ray(film_mm, DVec2::from_array(*p), design)?;
            let (o, d) = self.scene.world_ray(ray.origin_m, ray.direction);
            let hit = self.scene.intersect(o, d, f64::INFINITY)?;
            // Camera-space z is the distance in front of the first vertex
            // (the pose is rigid: the hit is as far along the ray).
            let z = ray.origin_m.z + hit.t * ray.direction.z;
            (z > 0.0).then_some(z + film_z_m)
        })
    }

    /// [`Self::focus_distance_at`] at the centres of a `columns` x `rows`
    /// grid over the image, row by row from the top: the depth map focus
    /// peaking compares with the depth of field.
    #[must_use]
    pub fn focus_map(&self, columns: usize, rows: usize) -> Vec<Option<f64>> {
        (0..rows)
            .flat_map(|r| (0..columns).map(move |c| (c, r)))
            .map(|(c, r)| {
                let uv = DVec2::new((c as f64 + 0.5) / columns as f64, (r as f64 + 0.5) / rows as f64);
                self.focus_distance_at(uv)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::library::default_lens;
    use crate::render::camera::CameraSettings;
    use crate::render::scene::{Material, Object, Shape};
    use crate::render::texture::Texture;
    use glam::DVec3;

    /// A wall facing the camera at `z_m` in front of the first vertex.
    fn wall(z_m: f64) -> Scene {
        let mut scene = crate::render::scenes::flat_field();
        scene.objects = vec![Object {
            shape: Shape::Rect {
                center: DVec3::new(0.0, 0.0, z_m),
                u: DVec3::new(50.0, 0.0, 0.0),
                v: DVec3::new(0.0, 50.0, 0.0),
            },
            material: Material::Diffuse(Texture::Constant(DVec3::splat(0.5))),
        }];
        scene
    }

    #[test]
    fn the_focus_distance_at_a_wall_is_its_depth_plus_the_film_distance() {
        let settings = CameraSettings {
            focus_distance_m: Some(1.0),
            ..CameraSettings::default()
        };
        let camera = LensCamera::new(&default_lens(), &settings).unwrap();
        let film_z_m = camera.pupil(camera.lens().design_wavelength_um).film_z_mm * 1e-3;
        let picker = DepthPicker::new(camera, wall(3.0));
        for uv in [[0.5, 0.5], [0.2, 0.7], [0.9, 0.1]] {
            let d = picker.focus_distance_at(DVec2::from_array(uv)).unwrap();
            assert!((d - (3.0 + film_z_m)).abs() < 1e-9, "{uv:?}: {d}");
        }
        let empty = DepthPicker::new(LensCamera::new(&default_lens(), &settings).unwrap(), wall(-3.0));
        assert_eq!(empty.focus_distance_at(DVec2::splat(0.5)), None);
    }

    #[test]
    fn the_focus_map_is_the_picked_distance_at_each_cell_centre() {
        let settings = CameraSettings {
            focus_distance_m: Some(1.0),
            ..CameraSettings::default()
        };
        let camera = LensCamera::new(&default_lens(), &settings).unwrap();
        let scene = crate::render::scenes::default_scene(&camera);
        let picker = DepthPicker::new(camera, scene);
        let map = picker.focus_map(6, 4);
        assert_eq!(map.len(), 24);
        for (k, d) in map.iter().enumerate() {
            let uv = DVec2::new(((k % 6) as f64 + 0.5) / 6.0, ((k / 6) as f64 + 0.5) / 4.0);
            assert_eq!(*d, picker.focus_distance_at(uv), "cell {k}");
        }
        assert!(map.iter().any(Option::is_some));
    }
}
