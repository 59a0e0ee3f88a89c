//! Textures: RGB (linear) as a function of a surface's (u, v) in [0, 1]^2,
//! including the procedural test chart of the default scene.

use std::sync::Arc;

use glam::{DVec2, DVec3};

/// A linear-RGB image for textures and environments, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexture {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Linear RGB, row-major.
    pub pixels: Vec<[f32; 3]>,
}

impl ImageTexture {
    /// Bilinear lookup at (u, v), u to the right, v up (v = 1 is row 0).
    #[must_use]
    pub fn lookup(&self, uv: DVec2) -> DVec3 {
        if self.width == 0 || self.height == 0 {
            return DVec3::ZERO;
        }
        let x = (uv.x.clamp(0.0, 1.0) * self.width as f64 - 0.5).max(0.0);
        let y = ((1.0 - uv.y.clamp(0.0, 1.0)) * self.height as f64 - 0.5).max(0.0);
        let (x0, y0) = ((x as usize).min(self.width - 1), (y as usize).min(self.height - 1));
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (fx, fy) = (x - x0 as f64, y - y0 as f64);
        let p = |x: usize, y: usize| {
            let c = self.pixels[y * self.width + x];
            DVec3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2]))
        };
        let top = p(x0, y0) * (1.0 - fx) + p(x1, y0) * fx;
        let bottom = p(x0, y1) * (1.0 - fx) + p(x1, y1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

/// A texture.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// One colour.
    Constant(DVec3),
    /// A checkerboard of `squares` x `squares` cells.
    Checker {
        /// First colour.
        a: DVec3,
        /// Second colour.
        b: DVec3,
        /// Cells across.
        squares: f64,
    },
    /// The lensbench test chart: checkerboard with grid lines, a Siemens
    /// star in the middle and colour patches.
    Chart,
    /// An image.
    Image(Arc<ImageTexture>),
}

impl Texture {
    /// The colour at (u, v).
    #[must_use]
    pub fn at(&self, uv: DVec2) -> DVec3 {
        match self {
            Self::Constant(c) => *c,
            Self::Checker { a, b, squares } => {
                let cell = (uv * *squares).floor();
                if (cell.x + cell.y).rem_euclid(2.0) < 1.0 {
                    *a
                } else {
                    *b
                }
            }
            Self::Chart => chart(uv),
            Self::Image(image) => image.lookup(uv),
        }
    }
}

/// Chart reflectances.
const CHART_WHITE: f64 = 0.85;
const CHART_BLACK: f64 = 0.04;
/// Checker cells across the chart (square chart).
pub const CHART_CELLS: f64 = 12.0;
/// Siemens star spokes (pairs).
const STAR_SPOKES: f64 = 36.0;

/// The test chart at (u, v): a checkerboard of `CHART_CELLS` cells with
/// thin dark grid lines on the cell edges, a Siemens star of radius 0.2
/// in the middle, and six colour patches along the bottom row.
#[must_use]
pub fn chart(uv: DVec2) -> DVec3 {
    let c = uv - DVec2::splat(0.5);
    let r = c.length();
    if r < 0.2 {
        let spoke = (c.y.atan2(c.x) / std::f64::consts::TAU * STAR_SPOKES * 2.0).floor();
        return DVec3::splat(if spoke.rem_euclid(2.0) < 1.0 {
            CHART_WHITE
        } else {
            CHART_BLACK
        });
    }
    if r < 0.21 {
        return DVec3::splat(CHART_BLACK);
    }
    let cells = uv * CHART_CELLS;
    let edge = (cells - cells.round()).abs().min_element();
    if edge < 0.02 {
        return DVec3::splat(0.02);
    }
    let cell = cells.floor();
    if cell.y == 0.0 && (3.0..9.0).contains(&cell.x) {
        const PATCHES: [[f64; 3]; 6] = [
            [0.7, 0.1, 0.1],
            [0.1, 0.6, 0.15],
            [0.1, 0.15, 0.7],
            [0.75, 0.7, 0.1],
            [0.1, 0.6, 0.7],
            [0.7, 0.15, 0.6],
        ];
        let p = PATCHES[(cell.x - 3.0) as usize];
        return DVec3::new(p[0], p[1], p[2]);
    }
    DVec3::splat(if (cell.x + cell.y).rem_euclid(2.0) < 1.0 {
        CHART_WHITE
    } else {
        CHART_BLACK
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_has_star_grid_and_checkers() {
        assert!(chart(DVec2::new(0.5 + 1e-3, 0.5 + 1e-4)).x > 0.5 || chart(DVec2::new(0.5 + 1e-3, 0.5 + 1e-4)).x < 0.1);
        let a = chart(DVec2::new(0.5 / CHART_CELLS, 5.5 / CHART_CELLS));
        let b = chart(DVec2::new(1.5 / CHART_CELLS, 5.5 / CHART_CELLS));
        assert!((a.x - b.x).abs() > 0.5, "neighbouring cells contrast");
        assert!(
            chart(DVec2::new(1.0 / CHART_CELLS, 5.5 / CHART_CELLS)).x < 0.05,
            "grid line"
        );
    }

    #[test]
    fn image_lookup_is_bilinear_and_upright() {
        let img = ImageTexture {
            width: 2,
            height: 1,
            pixels: vec![[0.0; 3], [1.0; 3]],
        };
        assert!((img.lookup(DVec2::new(0.5, 0.5)).x - 0.5).abs() < 1e-12);
        let tall = ImageTexture {
            width: 1,
            height: 2,
            pixels: vec![[1.0; 3], [0.0; 3]],
        };
        assert_eq!(tall.lookup(DVec2::new(0.5, 1.0)).x, 1.0, "v = 1 is the top row");
    }
}
