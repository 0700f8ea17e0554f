//! One cylinder: whether a set of pixels is the surface of one cylinder (a paper towel lying on
//! its side, a can, a cup's body), which the cut (`cuts.rs`) then leaves whole.
//!
//! Why: the cut parts a cluster where it is narrowest, and an object standing in front of a
//! lying paper towel narrows it to a neck as well as a gap between two objects does. Over the
//! clutter benchmark's nine sets of frames (BENCHMARKS.md) the towel was the object most often
//! left in pieces: in 36 of 584 frames, of 73 frames in pieces for the four objects that must
//! come out whole. A neck says nothing about what lies on either side of it; the surface does:
//! two objects' pixels do not lie on one cylinder, one cylinder's do, whatever hides its middle.
//! With the test the towel is in pieces in 24 frames, the four objects in 60, and as many
//! objects are found, merged and split as without it (6737 of 7091, 28 merged pairs at 1 cm or
//! more, 441 touching pairs split, against 440).
//!
//! The fit: the axis is the direction the pixels' normals are most nearly perpendicular to (the
//! eigenvector of the smallest eigenvalue of their mean scatter `n n'`, which must be small:
//! [`MAX_OFF_AXIS`]), the section a circle fitted by least squares to the points projected on
//! the plane across the axis (the algebraic fit of Kåsa: `x² + y² + D x + E y + F = 0`, linear in `D`, `E`, `F`), and the test the RMS
//! distance of the points from that circle. A box's two faces, two cans side by side or a cup
//! against a box leave metres-wide or centimetres-off circles; one cylinder's surface leaves the
//! camera's noise.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::local_plane::{perpendicular_basis, point};

/// Radii (m) a cylinder of the seed's set may have: its cylinders are 5-7 cm across (the tape
/// roll, the cups, the can, the paper towel: `table1_objects.yaml`), radius 2.5-3.5 cm; the
/// bounds leave the fit's noise a margin either way.
pub const RADII: (f64, f64) = (0.015, 0.06);
/// The normals' mean squared sine off the plane across the axis (the smallest eigenvalue of
/// their scatter) a cylinder may have: 0.05, an RMS of 13 degrees, which a cylinder's pixel
/// normals stay within at the camera's noise. Above it no circle is fitted: over the nine sets
/// of frames every result is as with no bound (0.035 left one towel more in pieces), and a
/// cluster whose normals span all three directions (a teapot, two objects) costs no more than
/// the normals' one pass.
const MAX_OFF_AXIS: f64 = 0.05;
/// Normals facing out from the axis on the whole: a cylinder's pixel normals scatter around the
/// outward direction within the plane across the axis (by tens of degrees at the camera's noise,
/// `surfaces.rs`; off that plane they stay within [`MAX_OFF_AXIS`]), but their mean cosine with
/// it stays well above this; a valley's is below 0.
pub const MIN_OUTWARD: f64 = 0.5;
/// Fewest pixels with a normal a fit is trusted on.
const MIN_NORMALS: usize = 20;

/// A circle-section cylinder fitted to points and normals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderFit {
    /// Unit axis.
    pub axis: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
    /// RMS distance (m) of the points from the fitted surface.
    pub rms: f64,
    /// Mean cosine between the normals and the way out from the axis (across it): near 1 for a
    /// cylinder seen from outside, negative for a valley the circle was fitted into.
    pub outward: f64,
}

/// The cylinder that the `pixels` of `points` lie on, their unit normals (`normal`, NaN where
/// unknown, left out) giving its axis; `None` with fewer than [`MIN_NORMALS`] normals, a pixel
/// outside `points` or a point that is not finite, normals off any one plane by more than
/// [`MAX_OFF_AXIS`], or where no circle fits.
pub fn fit_cylinder(
    points: &[[f32; 3]],
    normal: impl Fn(usize) -> [f32; 3],
    pixels: &[usize],
) -> Option<CylinderFit> {
    let known = |n: &[f32; 3]| n.iter().all(|v| v.is_finite());
    let (mut scatter, mut count) = (Matrix3::<f64>::zeros(), 0usize);
    let mut sum = Vector3::<f64>::zeros();
    for &i in pixels {
        sum += point(points.get(i)?);
        let n = normal(i);
        if known(&n) {
            let n = point(&n);
            scatter += n * n.transpose();
            count += 1;
        }
    }
    // (`count` is at most the number of pixels.)
    if count < MIN_NORMALS || !sum.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eigen = SymmetricEigen::new(scatter / count as f64);
    let smallest = eigen.eigenvalues.imin();
    let off_axis = eigen.eigenvalues[smallest];
    if off_axis > MAX_OFF_AXIS {
        return None;
    }
    let axis: Vector3<f64> = eigen.eigenvectors.column(smallest).into_owned();
    // A basis of the plane across the axis, about the points' centroid (which keeps the
    // circle fit's sums small).
    let (e1, e2) = perpendicular_basis(&axis);
    let centre = sum / pixels.len() as f64;
    let across: Vec<(f64, f64)> = pixels
        .iter()
        .map(|&i| {
            let d = point(&points[i]) - centre;
            (d.dot(&e1), d.dot(&e2))
        })
        .collect();
    let (mut normal_matrix, mut rhs) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    for &(x, y) in &across {
        let row = Vector3::new(x, y, 1.0);
        normal_matrix += row * row.transpose();
        rhs -= row * (x * x + y * y);
    }
    let d = normal_matrix.try_inverse()? * rhs;
    let (cx, cy) = (-0.5 * d.x, -0.5 * d.y);
    let r2 = cx * cx + cy * cy - d.z;
    if r2.is_nan() || r2 <= 0.0 {
        return None;
    }
    let radius = r2.sqrt();
    // The points' distances from the circle, and which way the normals face the axis: the mean
    // cosine between each normal, across the axis, and the way out from the axis to its point.
    let (mut square, mut outward, mut facing) = (0.0, 0.0, 0usize);
    for (&i, &(x, y)) in pixels.iter().zip(&across) {
        let (ox, oy) = (x - cx, y - cy);
        let out = ox.hypot(oy);
        square += (out - radius).powi(2);
        let n = normal(i);
        if known(&n) {
            let n = point(&n);
            let (nx, ny) = (n.dot(&e1), n.dot(&e2));
            let norm = out * nx.hypot(ny);
            if norm > 0.0 {
                outward += (ox * nx + oy * ny) / norm;
                facing += 1;
            }
        }
    }
    Some(CylinderFit {
        axis,
        radius,
        rms: (square / pixels.len() as f64).sqrt(),
        outward: if facing > 0 {
            outward / facing as f64
        } else {
            0.0
        },
    })
}

/// Whether a fit is one of the seed's cylinders, seen from outside: a radius within [`RADII`],
/// points within `max_rms` (m) of it, and normals that face out from its axis (a mean cosine of
/// at least [`MIN_OUTWARD`]). The last keeps out a valley: the top of a low box meeting the side
/// of a taller one behind it, two objects, fits a quarter circle as closely as a convex edge
/// does when both faces are a few centimetres wide.
pub fn is_one_cylinder(fit: Option<CylinderFit>, max_rms: f64) -> bool {
    fit.is_some_and(|f| {
        (RADII.0..=RADII.1).contains(&f.radius) && f.rms < max_rms && f.outward >= MIN_OUTWARD
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points and outward normals of a cylinder of `radius` about the y axis through `centre`,
    /// over the angles `from..to` (rad, 0 up the z axis) and 9 cm of its length.
    fn cylinder(centre: [f32; 3], radius: f32, from: f32, to: f32) -> Vec<([f32; 3], [f32; 3])> {
        let mut out = Vec::new();
        for a in 0..20 {
            let t = from + (to - from) * a as f32 / 19.0;
            for l in 0..10 {
                let n = [t.sin(), 0.0, t.cos()];
                let p = [
                    centre[0] + radius * n[0],
                    centre[1] + 0.01 * l as f32,
                    centre[2] + radius * n[2],
                ];
                out.push((p, n));
            }
        }
        out
    }

    fn fit(pixels: &[([f32; 3], [f32; 3])]) -> Option<CylinderFit> {
        let points: Vec<[f32; 3]> = pixels.iter().map(|p| p.0).collect();
        let all: Vec<usize> = (0..pixels.len()).collect();
        fit_cylinder(&points, |i| pixels[i].1, &all)
    }

    #[test]
    fn a_lying_roll_seen_from_above_is_one_cylinder_with_its_radius_and_axis() {
        // The upper half of a 3.5 cm roll along y, as a camera above it sees it, with a gap in
        // the middle where something in front hides it: the two pieces are one cylinder.
        let mut roll = cylinder([0.0, 0.0, 0.1], 0.035, -1.2, 1.2);
        roll.retain(|(p, _)| !(0.03..0.06).contains(&p[1]));
        let f = fit(&roll).expect("a fit");
        assert!((f.radius - 0.035).abs() < 1e-4, "{f:?}");
        assert!(f.rms < 1e-4, "{f:?}");
        assert!(f.axis.y.abs() > 0.999, "{f:?}");
        assert!(f.outward > 0.999, "{f:?}");
        assert!(is_one_cylinder(Some(f), 0.004));
    }

    #[test]
    fn two_cans_side_by_side_a_valley_a_wide_curve_or_unknown_normals_are_not_one_cylinder() {
        let mut two = cylinder([0.0, 0.0, 0.0], 0.035, -1.2, 1.2);
        two.extend(cylinder([0.075, 0.0, 0.0], 0.035, -1.2, 1.2));
        assert!(!is_one_cylinder(fit(&two), 0.004), "{:?}", fit(&two));
        // The top of a low box (normal up) meeting the side of a taller one behind it (normal
        // towards -x, the camera's side) along y: a valley, two objects. A circle fits it as
        // closely as the cut's bound, but its normals face the circle's centre.
        let mut valley = Vec::new();
        for a in 0..15 {
            for l in 0..10 {
                let (s, y) = (0.004 * a as f32, 0.01 * l as f32);
                valley.push(([-s, y, 0.0], [0.0, 0.0, 1.0]));
                valley.push(([0.0, y, s], [-1.0, 0.0, 0.0]));
            }
        }
        let f = fit(&valley);
        assert!(f.is_some_and(|f| f.outward < 0.0), "{f:?}");
        assert!(!is_one_cylinder(f, 0.004), "{f:?}");
        // A cylinder as wide as a table is not one of the seed's.
        let wide = cylinder([0.0, 0.0, 0.0], 0.3, -0.3, 0.3);
        assert!(!is_one_cylinder(fit(&wide), 0.004), "{:?}", fit(&wide));
        // Normals unknown: no fit.
        let unknown: Vec<_> = cylinder([0.0; 3], 0.035, -1.0, 1.0)
            .into_iter()
            .map(|(p, _)| (p, [f32::NAN; 3]))
            .collect();
        assert_eq!(fit(&unknown), None);
        assert!(!is_one_cylinder(None, 0.004));
    }

    #[test]
    fn a_roll_along_x_is_fitted_as_one_along_y_is_and_a_few_pixels_are_not_enough() {
        // The first test's roll turned to lie along x (the basis across the axis is then built
        // from y, not x).
        let along_x: Vec<_> = cylinder([0.0, 0.0, 0.1], 0.035, -1.2, 1.2)
            .into_iter()
            .map(|(p, n)| ([p[1], p[0], p[2]], [n[1], n[0], n[2]]))
            .collect();
        let f = fit(&along_x).expect("a fit");
        assert!((f.radius - 0.035).abs() < 1e-4 && f.rms < 1e-4, "{f:?}");
        assert!(f.axis.x.abs() > 0.999 && f.outward > 0.999, "{f:?}");
        // Under 20 pixels with a normal: no fit.
        let few: Vec<_> = along_x.into_iter().take(19).collect();
        assert_eq!(fit(&few), None);
    }

    #[test]
    fn a_ball_has_no_axis_its_normals_are_perpendicular_to() {
        // The upper cap of a 3.5 cm ball (a teapot's body): its normals span all three
        // directions, so no circle is fitted.
        let mut ball = Vec::new();
        for a in 0..15 {
            for b in 0..15 {
                let (t, f) = (-1.0 + a as f32 / 7.0, -1.0 + b as f32 / 7.0);
                let n = [t.sin() * f.cos(), f.sin(), t.cos() * f.cos()];
                ball.push(([0.035 * n[0], 0.035 * n[1], 0.035 * n[2]], n));
            }
        }
        assert_eq!(fit(&ball), None);
    }

    #[test]
    fn noise_shows_in_the_rms_and_the_test_is_as_strict_as_its_bound() {
        // 3 mm of alternating radial noise.
        let noisy: Vec<_> = cylinder([0.0, 0.0, 0.1], 0.035, -1.2, 1.2)
            .into_iter()
            .enumerate()
            .map(|(k, (p, n))| {
                let e = if k % 2 == 0 { 0.003 } else { -0.003 };
                ([p[0] + e * n[0], p[1], p[2] + e * n[2]], n)
            })
            .collect();
        let f = fit(&noisy).expect("a fit");
        assert!((f.rms - 0.003).abs() < 5e-4, "{f:?}");
        assert!(is_one_cylinder(Some(f), 0.004));
        assert!(!is_one_cylinder(Some(f), 0.002));
    }
}
