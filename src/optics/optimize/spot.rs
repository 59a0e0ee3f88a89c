//! The RMS spot operand's pupil grid and statistic.

/// A hexapolar grid over the unit pupil: the centre, then ring i of n with
/// 6 i points at radius i / n, the first at angle 0 (1 + 3 n (n + 1)
/// points: 217 for 8 rings).
#[must_use]
pub fn hexapolar(rings: usize) -> Vec<(f64, f64)> {
    let mut points = Vec::with_capacity(1 + 3 * rings * (rings + 1));
    points.push((0.0, 0.0));
    for i in 1..=rings {
        let r = i as f64 / rings as f64;
        let m = 6 * i;
        for k in 0..m {
            let a = std::f64::consts::TAU * k as f64 / m as f64;
            points.push((r * a.cos(), r * a.sin()));
        }
    }
    points
}

/// RMS distance of the points from their own centroid; None for none.
#[must_use]
pub fn rms_radius(points: &[(f64, f64)]) -> Option<f64> {
    if points.is_empty() {
        return None;
    }
    let n = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |(x, y), p| (x + p.0, y + p.1));
    let (mx, my) = (sx / n, sy / n);
    let sum: f64 = points.iter().map(|p| (p.0 - mx).powi(2) + (p.1 - my).powi(2)).sum();
    Some((sum / n).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eight_rings_are_217_points_on_their_circles() {
        let g = hexapolar(8);
        assert_eq!(g.len(), 217);
        assert_eq!(g[1], (0.125, 0.0));
        // Ring 8 starts after 1 + 6 (1 + ... + 7) = 169 points.
        let (x, y) = g[169];
        assert!((x - 1.0).abs() < 1e-15 && y.abs() < 1e-15);
        assert!(g.iter().all(|p| p.0.hypot(p.1) <= 1.0 + 1e-15));
    }

    #[test]
    fn rms_of_a_ring_is_its_radius() {
        let ring: Vec<(f64, f64)> = (0..12)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 12.0;
                (3.0 + 2.0 * a.cos(), -1.0 + 2.0 * a.sin())
            })
            .collect();
        assert!((rms_radius(&ring).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(rms_radius(&[]), None);
    }
}
