//! Where two surface patches meet in a valley: the local convexity criterion of LCCP (Stein et
//! al., "Object Partitioning using Local Convexity", CVPR 2014), applied between the cut's
//! patches (`patches.rs`) rather than between pixels.
//!
//! Why between patches: a can touching a box meets the box's face tangentially, so the crease
//! between them opens gradually: one pitch from the contact (4-5 mm at 1.3 m) the can's surface
//! has turned 7 degrees, two pitches 14. The pixel test (`surfaces.rs`, 30 degrees over a 3 x 3
//! window) sees that valley as a smooth surface, and the touching pair stays one cluster. A patch
//! is 7 pixels across (3 cm at table range); the planes of two patches on either side of the
//! contact are 20 degrees and more apart, and turned toward each other. That is the convexity
//! test: with both normals turned toward the camera, two patches whose centres `c_a`, `c_b` and
//! normals `n_a`, `n_b` satisfy `(n_a - n_b) . (c_a - c_b) < 0` meet in a valley (on a ridge the
//! normals lean away from each other, and the product is positive); it is a crease when the
//! normals are also more than the threshold apart (LCCP's beta), not a flat face's noise.
//!
//! A single object has valleys too: a teapot's lid on its body, a handle on a cup. The cut keeps
//! them: a handle is smaller than an object (`cuts.rs`, `min_area`), and a piece that rests on
//! the other side is not cut off (`cuts.rs`, the resting test).

use nalgebra::Vector3;

use super::local_plane::{Plane, point};

/// Fewest pixels of a patch whose plane is trusted: a quarter of a full 7 x 7 patch. The
/// smaller pieces lie at a cluster's border, slivers whose plane is set by a pixel or two. (With
/// a `patch_size` of 3 or less no patch has as many, and no valley is weighed.)
pub const MIN_PATCH_POINTS: usize = 12;

/// A patch's points spread across its plane at least as much as off it (their middle variance at
/// least their smallest): a looser test than the gap bridging's (`Plane::fit`, 4 times), because
/// a patch is fitted to some 49 points rather than a handful, and a far, dark face's noise
/// (about a centimetre at 1.4 m) is a third of a patch's width. On the clutter benchmark, in a
/// development count (with `resting_share` at 0.65, not kept as a command), 4 found 742 of the
/// 794 objects, 2 found 745, 1 and no check at all 748.
const PATCH_PLANE_SPREAD: f64 = 1.0;

/// The plane of the pixels `members` of `points` (`local_plane::Plane::fit_spread`), its normal
/// turned toward `viewpoint`; `None` when they are fewer than [`MIN_PATCH_POINTS`] or fix no
/// plane.
pub fn patch_plane(points: &[[f32; 3]], members: &[u32], viewpoint: [f32; 3]) -> Option<Plane> {
    if members.len() < MIN_PATCH_POINTS {
        return None;
    }
    let at: Vec<Vector3<f64>> = members
        .iter()
        .map(|&i| point(&points[i as usize]))
        .collect();
    Some(Plane::fit_spread(&at, PATCH_PLANE_SPREAD)?.facing(&point(&viewpoint)))
}

/// Whether the patch planes `a` and `b` (normals on the camera's side, [`patch_plane`]) meet in a
/// valley whose normals are more than the angle whose cosine is `cos_crease` apart (see the
/// module docs).
pub fn concave(a: &Plane, b: &Plane, cos_crease: f64) -> bool {
    let turn = (b.normal - a.normal).dot(&(b.centre - a.centre));
    is_crease(turn, a.normal.dot(&b.normal), cos_crease)
}

/// The concave half of the convexity test, shared by the patches here and the pixels'
/// surface test (`surfaces.rs`): two surfaces meet in a crease when their normals turn toward
/// each other along the step from one to the other (`turn`, the change of the normal's
/// component along it: negative in a valley, positive on a ridge) and lie further apart than
/// the angle whose cosine is `cos_crease` (`cos_between`, the normals' dot product).
#[inline]
pub fn is_crease<T: PartialOrd + Default>(turn: T, cos_between: T, cos_crease: T) -> bool {
    turn < T::default() && cos_between < cos_crease
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two 5 x 5 faces of 5 mm pixels, meeting along x = 0, each tilted by `tilt` (rad) about
    /// the y axis: up at the outer edges (a valley) for a positive tilt, down (a ridge) for a
    /// negative one; the camera 1 m above.
    fn faces(tilt: f64) -> (Plane, Plane) {
        let mut points = Vec::new();
        for side in [-1.0f64, 1.0] {
            for k in 0..25 {
                let (a, y) = ((k % 5 + 1) as f64 * 0.005, (k / 5) as f64 * 0.005);
                let x = side * a * tilt.cos();
                let z = a * tilt.sin();
                points.push([x as f32, y as f32, z as f32]);
            }
        }
        let left: Vec<u32> = (0..25).collect();
        let right: Vec<u32> = (25..50).collect();
        let eye = [0.0, 0.0, 1.0];
        (
            patch_plane(&points, &left, eye).expect("a plane"),
            patch_plane(&points, &right, eye).expect("a plane"),
        )
    }

    #[test]
    fn a_valley_past_the_angle_is_concave_and_a_ridge_is_not() {
        let cos = 18f64.to_radians().cos();
        // 15 degrees each way: the normals 30 degrees apart.
        let (a, b) = faces(15f64.to_radians());
        assert!(concave(&a, &b, cos) && concave(&b, &a, cos));
        let (a, b) = faces(-15f64.to_radians());
        assert!(!concave(&a, &b, cos), "a ridge is convex");
    }

    #[test]
    fn a_shallow_valley_is_a_face_not_a_crease() {
        // 5 degrees each way: 10 apart, under the 18.
        let (a, b) = faces(5f64.to_radians());
        assert!(!concave(&a, &b, 18f64.to_radians().cos()));
    }

    /// A 4 x 5 patch of 5 mm pixels on the plane z = 0.1 x.
    fn tilted_patch() -> Vec<[f32; 3]> {
        (0..20)
            .map(|k| {
                let (x, y) = ((k % 4) as f32 * 0.005, (k / 4) as f32 * 0.005);
                [x, y, 0.1 * x]
            })
            .collect()
    }

    #[test]
    fn normals_face_the_camera_on_either_side() {
        let points = tilted_patch();
        let all: Vec<u32> = (0..20).collect();
        let above = patch_plane(&points, &all, [0.0, 0.0, 1.0]).expect("a plane");
        let below = patch_plane(&points, &all, [0.0, 0.0, -1.0]).expect("a plane");
        assert!(above.normal.z > 0.99 && below.normal.z < -0.99);
        assert!((above.normal + below.normal).norm() < 1e-9);
    }

    #[test]
    fn too_few_points_or_a_line_fix_no_plane() {
        let points = tilted_patch();
        let all: Vec<u32> = (0..20).collect();
        // 12 points on a plane are a patch's plane; 11, enough for the plane fit (6), are not.
        assert!(patch_plane(&points, &all[..MIN_PATCH_POINTS], [0.0, 0.0, 1.0]).is_some());
        assert!(patch_plane(&points, &all[..MIN_PATCH_POINTS - 1], [0.0, 0.0, 1.0]).is_none());
        let line: Vec<[f32; 3]> = (0..20).map(|k| [k as f32 * 0.005, 0.0, 0.0]).collect();
        assert!(patch_plane(&line, &all, [0.0, 0.0, 1.0]).is_none());
    }

    #[test]
    fn a_crease_is_a_valley_past_the_angle() {
        let cos = 0.9;
        assert!(is_crease(-0.1, 0.5, cos));
        assert!(!is_crease(0.1, 0.5, cos), "a ridge");
        assert!(!is_crease(-0.1, 0.95, cos), "within the angle");
    }
}
