//! Aiming a whole grid of pupil rays fast: Newton's method on a coarse
//! grid of pupil points (each started from its solved neighbours), then
//! every fine point from the coarse map's interpolation and one Newton
//! correction with the map's own derivative, one partial trace instead of
//! a finite-difference Newton per ray. A point the map cannot serve (near
//! a rim the beam does not reach) falls back to full Newton.

use glam::DVec2;

/// Entry points (the aimer's parameter) of a square grid of pupil points.
pub(super) struct EntryGrid {
    side: usize,
    lo: f64,
    h: f64,
    entries: Vec<Option<DVec2>>,
}

/// A first guess for one grid point from its solved neighbours: linear
/// extrapolation along the row, else the step seen in the previous row.
fn guess_from(
    prev: Option<DVec2>,
    prev2: Option<DVec2>,
    row_here: Option<DVec2>,
    row_prev: Option<DVec2>,
) -> Option<DVec2> {
    match (prev, prev2, row_here, row_prev) {
        (Some(a), Some(b), _, _) => Some(2.0 * a - b),
        (Some(a), None, Some(h), Some(p)) => Some(a + h - p),
        (Some(a), ..) => Some(a),
        (None, _, h, _) => h,
    }
}

impl EntryGrid {
    /// Solves `side` x `side` points from `lo` in steps of `h` (both
    /// axes, symmetric about 0), those within `reach` of the centre: rows
    /// outward from the axis, each point by `aim(point, guess)` from its
    /// neighbours. With `mirror` (a beam symmetric about the meridional
    /// plane) only x >= 0 is aimed and the rest mirrored.
    pub fn solve(
        side: usize,
        lo: f64,
        h: f64,
        reach: f64,
        chief_entry: DVec2,
        mirror: bool,
        aim: &dyn Fn(DVec2, Option<DVec2>) -> Option<DVec2>,
    ) -> Self {
        let mut grid = Self {
            side,
            lo,
            h,
            entries: vec![None; side * side],
        };
        let coordinate = |i: usize| lo + i as f64 * h;
        let mut rows: Vec<usize> = (0..side).collect();
        rows.sort_by(|&a, &b| coordinate(a).abs().total_cmp(&coordinate(b).abs()));
        let mut centre = rows.first().copied().unwrap_or(0);
        if mirror && coordinate(centre) < -1e-12 {
            centre += 1;
        }
        for &j in &rows {
            let y = coordinate(j);
            let inner = if y > 0.0 {
                j.checked_sub(1)
            } else {
                Some(j + 1).filter(|&r| r < side)
            };
            let inner = inner.filter(|&r| coordinate(r).abs() < y.abs());
            for dir in [1isize, -1] {
                let mut k = centre as isize - isize::from(dir < 0);
                while k >= 0 && (k as usize) < side {
                    let x = coordinate(k as usize);
                    if x * x + y * y > reach * reach || (mirror && x < -1e-12) {
                        break;
                    }
                    let at = |row: usize, kk: isize| {
                        (kk >= 0 && (kk as usize) < side)
                            .then(|| grid.entries[row * side + kk as usize])
                            .flatten()
                    };
                    let inner_at = |kk: isize| inner.and_then(|r| at(r, kk));
                    let guess = guess_from(at(j, k - dir), at(j, k - 2 * dir), inner_at(k), inner_at(k - dir));
                    let entry = aim(DVec2::new(x, y), guess.or(Some(chief_entry)));
                    grid.entries[j * side + k as usize] = entry;
                    if mirror && x > 1e-12 {
                        grid.entries[j * side + side - 1 - k as usize] = entry.map(|e| DVec2::new(-e.x, e.y));
                    }
                    k += dir;
                }
            }
        }
        grid
    }

    /// The solved entry of grid point (k, j).
    pub fn get(&self, k: usize, j: usize) -> Option<DVec2> {
        (k < self.side && j < self.side)
            .then(|| self.entries[j * self.side + k])
            .flatten()
    }

    /// The entry at pupil point `p` by Catmull-Rom interpolation of the 4 x
    /// 4 solved neighbours, with its derivatives along x and y; None when
    /// one is missing.
    pub fn interpolate(&self, p: DVec2) -> Option<[DVec2; 3]> {
        let fx = (p.x - self.lo) / self.h;
        let fy = (p.y - self.lo) / self.h;
        let (i, j) = (fx.floor() as isize, fy.floor() as isize);
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let get = |a: isize, b: isize| (a >= 0 && b >= 0).then(|| self.get(a as usize, b as usize)).flatten();
        let mut values = [DVec2::ZERO; 4];
        let mut slopes = [DVec2::ZERO; 4];
        for (r, b) in (j - 1..=j + 2).enumerate() {
            let row = [get(i - 1, b)?, get(i, b)?, get(i + 1, b)?, get(i + 2, b)?];
            values[r] = catmull_rom(row, tx);
            slopes[r] = catmull_rom_slope(row, tx);
        }
        Some([
            catmull_rom(values, ty),
            catmull_rom(slopes, ty) / self.h,
            catmull_rom_slope(values, ty) / self.h,
        ])
    }
}

fn catmull_rom(p: [DVec2; 4], t: f64) -> DVec2 {
    let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
    b + 0.5 * t * (c - a + t * (2.0 * a - 5.0 * b + 4.0 * c - d + t * (3.0 * (b - c) + d - a)))
}

/// d/dt of [`catmull_rom`].
fn catmull_rom_slope(p: [DVec2; 4], t: f64) -> DVec2 {
    let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
    0.5 * (c - a) + t * (2.0 * a - 5.0 * b + 4.0 * c - d) + 1.5 * t * t * (3.0 * (b - c) + d - a)
}

/// The entry of pupil point `p` from the coarse map: interpolated, then
/// corrected by Newton steps with the map's derivative (`stop` gives the
/// pupil point an entry actually reaches), one partial trace each. None
/// when the map cannot serve or a few steps leave a miss above
/// `tolerance`.
pub(super) fn from_map(
    map: &EntryGrid,
    p: DVec2,
    stop: &dyn Fn(DVec2) -> Option<DVec2>,
    tolerance: f64,
) -> Option<DVec2> {
    let [mut e, dx, dy] = map.interpolate(p)?;
    for _ in 0..4 {
        let miss = p - stop(e)?;
        if miss.length() <= tolerance {
            return Some(e);
        }
        e += dx * miss.x + dy * miss.y;
    }
    None
}
