//! Where the camera stands in a scene: a position, a point it looks at and
//! an up direction, all in the scene's world frame (m; +y up by
//! convention). Camera space is the lens's scene frame (first vertex at the
//! origin, +z forward, +y up, +x right, left-handed as in pbrt); the pose
//! maps it rigidly into the world, so distances along rays do not change.

use glam::{DMat3, DVec3};

/// A camera pose in a scene's world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    /// Where the lens's first vertex sits, m.
    pub position_m: DVec3,
    /// A point on the optical axis in front of it, m.
    pub look_at_m: DVec3,
    /// Which way is up (need not be square to the view; only its part
    /// across the axis counts).
    pub up: DVec3,
}

/// Why a pose cannot orient a camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PoseError {
    /// The camera looks at its own position.
    #[error("the camera looks at its own position (position and look_at coincide)")]
    LooksAtItself,
    /// Up is zero or along the view direction.
    #[error("up is zero or points along the view direction, so it gives no roll")]
    UpAlongView,
    /// A coordinate is not a finite number.
    #[error("a coordinate is not a finite number")]
    NotFinite,
}

impl CameraPose {
    /// The rotation taking camera-space directions into the world (its
    /// columns: the camera's right, up and forward in world coordinates).
    pub fn rotation(&self) -> Result<DMat3, PoseError> {
        let all = [self.position_m, self.look_at_m, self.up];
        if !all.iter().all(|v| v.is_finite()) {
            return Err(PoseError::NotFinite);
        }
        let forward = (self.look_at_m - self.position_m)
            .try_normalize()
            .ok_or(PoseError::LooksAtItself)?;
        // Left-handed: right = up x forward, true up = forward x right.
        let right = self.up.cross(forward).try_normalize().ok_or(PoseError::UpAlongView)?;
        Ok(DMat3::from_cols(right, forward.cross(right), forward))
    }
}

/// A checked pose: the rigid map from camera space into the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldFromCamera {
    /// Camera-space directions to world directions.
    pub rotation: DMat3,
    /// The camera's position in the world, m.
    pub translation_m: DVec3,
}

impl WorldFromCamera {
    /// The map of a valid pose.
    pub fn of(pose: &CameraPose) -> Result<Self, PoseError> {
        Ok(Self {
            rotation: pose.rotation()?,
            translation_m: pose.position_m,
        })
    }

    /// A camera-space ray (origin m, unit direction) in the world.
    #[must_use]
    pub fn ray(&self, origin_m: DVec3, direction: DVec3) -> (DVec3, DVec3) {
        (self.rotation * origin_m + self.translation_m, self.rotation * direction)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_orientation_is_the_identity_and_a_turn_is_a_turn() {
        let straight = CameraPose {
            position_m: DVec3::ZERO,
            look_at_m: DVec3::Z,
            up: DVec3::Y,
        };
        assert!(straight.rotation().unwrap().abs_diff_eq(DMat3::IDENTITY, 1e-15));
        // Standing at (2, 1, 0) looking down -x: forward becomes -x, right
        // +z (left-handed), up stays +y.
        let side = CameraPose {
            position_m: DVec3::new(2.0, 1.0, 0.0),
            look_at_m: DVec3::new(0.0, 1.0, 0.0),
            up: DVec3::Y,
        };
        let m = WorldFromCamera::of(&side).unwrap();
        let (o, d) = m.ray(DVec3::new(0.0, 0.0, 0.0), DVec3::Z);
        assert!(o.abs_diff_eq(DVec3::new(2.0, 1.0, 0.0), 1e-15) && d.abs_diff_eq(-DVec3::X, 1e-15));
        assert!((m.rotation * DVec3::X).abs_diff_eq(DVec3::Z, 1e-15), "right");
        assert_eq!(
            CameraPose {
                look_at_m: side.position_m,
                ..side
            }
            .rotation(),
            Err(PoseError::LooksAtItself)
        );
        assert_eq!(
            CameraPose { up: -DVec3::X, ..side }.rotation(),
            Err(PoseError::UpAlongView)
        );
    }
}
