//! Where a cut parts a cluster, the pixels along it given to the side whose surface they lie on.
//!
//! Why: the cut (`cuts.rs`) is made between whole patches, and a patch is some 7 x 7 pixels
//! seeded on a grid that knows nothing of where two objects meet, so the patches along a
//! contact straddle it and the cut runs up to half a patch off the contact. On the clutter
//! benchmark's touching scenes before this step (`PERCEPTION_DEBUG=1` at 8542370), a cup's or a
//! box's cluster held 19 to 71 of its neighbour's pixels that way: for a cup of 150 pixels, over
//! the 10 % of a cluster that issue 12 allows another object. Each pixel of a patch that touches the
//! other side is given to the side of the plane (`convexity.rs`) it lies nearest, among its own
//! patch's and its neighbouring patches' (the patches it links to): a pixel of the box lies in
//! the box face's plane, whichever patch the grid put it in. Patches away from the cut keep
//! their side whole. On the clutter benchmark, against the same settings without it (the
//! `settle_seams=false` row of BENCHMARKS.md's sweep), it leaves a cup, the teapot or the towel
//! in pieces in 5 frames, not 7, and finds as many objects (96.1 %) and splits as many touching
//! pairs (54 of 63). Where it was added (3ac419b, before the patches weighed normals) it found
//! 95.5 % of the objects, not 95.0 %, and split 52 touching pairs of 62, not 49 of 63, at the
//! price of one pair 1-2 cm apart merged (a teapot's handle, moved off its patch, linked to the
//! can behind it); that pair is merged with or without it now.

use super::local_plane::{Plane, point};

/// The pixels of each side, given `patches` (their pixels), the patch graph's `edges` (each
/// patch's linked patches), each patch's plane (`surfaces`, `None` where it has none), and the
/// side of each patch (`side`, each `< sides`). Pixels of a patch with no neighbour on another
/// side keep the patch's side; the others go to the side of the nearest plane among their own
/// patch's and its neighbours' (their own side when none has a plane). Each side's pixels come
/// sorted; a side may come out empty.
pub fn settle(
    points: &[[f32; 3]],
    patches: &[Vec<u32>],
    edges: &[Vec<(usize, f64)>],
    surfaces: &[Option<Plane>],
    side: &[usize],
    sides: usize,
) -> Vec<Vec<u32>> {
    let mut out: Vec<Vec<u32>> = vec![Vec::new(); sides];
    for (k, members) in patches.iter().enumerate() {
        let on_seam = edges[k].iter().any(|&(q, _)| side[q] != side[k]);
        if !on_seam {
            out[side[k]].extend_from_slice(members);
            continue;
        }
        // Its own patch first, so that a tie keeps the pixel where it is.
        let candidates = || std::iter::once(k).chain(edges[k].iter().map(|e| e.0));
        for &i in members {
            let x = point(&points[i as usize]);
            let mut best: Option<(f64, usize)> = None;
            for q in candidates() {
                let Some(plane) = &surfaces[q] else {
                    continue;
                };
                let r = plane.distance(&x);
                if r.is_finite() && best.is_none_or(|(b, _)| r < b) {
                    best = Some((r, side[q]));
                }
            }
            out[best.map_or(side[k], |b| b.1)].push(i);
        }
    }
    for m in &mut out {
        m.sort_unstable();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::convexity::patch_plane;
    use super::*;

    /// 16 pixels of 5 mm on the plane z = `z`, starting at column `u0` of a 4-row strip.
    fn face(u0: usize, z: f32) -> Vec<[f32; 3]> {
        (0..16)
            .map(|k| [(u0 + k % 4) as f32 * 0.005, (k / 4) as f32 * 0.005, z])
            .collect()
    }

    /// A test frame's points, patches and patch planes.
    type Fixture = (Vec<[f32; 3]>, Vec<Vec<u32>>, Vec<Option<Plane>>);

    /// Three patches: patch 0, 16 pixels on z = 0 and 3 on z = 0.05; patches 1 and 2, 16
    /// pixels each on the planes z = `second` and z = `third`. Each patch's plane as the
    /// pipeline fits it (`None` for patch 0 without `own_plane`).
    fn three_patches(second: f32, third: f32, own_plane: bool) -> Fixture {
        let mut points = face(0, 0.0);
        points.extend([[0.02, 0.0, 0.05], [0.02, 0.005, 0.05], [0.02, 0.01, 0.05]]);
        points.extend(face(5, second));
        points.extend(face(10, third));
        let patches: Vec<Vec<u32>> =
            vec![(0..19).collect(), (19..35).collect(), (35..51).collect()];
        let eye = [0.0, 0.0, 1.0];
        let mut surfaces: Vec<_> = patches
            .iter()
            .map(|m| patch_plane(&points, m, eye))
            .collect();
        if !own_plane {
            surfaces[0] = None;
        }
        (points, patches, surfaces)
    }

    /// Patch 0 (side 0) straddling the contact with patch 1 (side 1, on z = 0.05), patch 2
    /// (side 0, on z = 0) beside it away from the cut: the 3 pixels of patch 0 on z = 0.05 go to
    /// side 1, the rest stays.
    fn straddling_patch_gives_up_the_other_face(own_plane: bool) {
        let (points, patches, surfaces) = three_patches(0.05, 0.0, own_plane);
        assert_eq!(surfaces[0].is_some(), own_plane);
        let edges = vec![vec![(1, 1.0), (2, 1.0)], vec![(0, 1.0)], vec![(0, 1.0)]];
        let out = settle(&points, &patches, &edges, &surfaces, &[0, 1, 0], 2);
        assert!((16..19).all(|i| out[1].contains(&i)), "{out:?}");
        assert!(
            (0..16).chain(35..51).all(|i| out[0].contains(&i)),
            "{out:?}"
        );
        assert_eq!(out[0].len() + out[1].len(), 51);
    }

    #[test]
    fn a_pixel_of_the_other_face_goes_to_its_side_and_the_rest_stay() {
        // Without its own plane, patch 0's pixels are told apart by its neighbours' planes ...
        straddling_patch_gives_up_the_other_face(false);
        // ... and with the plane it has in the pipeline (fitted to its 19 pixels, tilted a
        // little by the 3 off it), the same.
        straddling_patch_gives_up_the_other_face(true);
    }

    #[test]
    fn patches_away_from_the_cut_keep_their_side_whole() {
        // Patch 0 (side 0) holds 3 pixels on patch 2's plane, but touches only patch 1, of its
        // own side; patch 1 touches patch 2 (side 1). Patch 0 is off the cut and keeps all.
        let (points, patches, surfaces) = three_patches(0.0, 0.05, true);
        let edges = vec![vec![(1, 1.0)], vec![(0, 1.0), (2, 1.0)], vec![(1, 1.0)]];
        let out = settle(&points, &patches, &edges, &surfaces, &[0, 0, 1], 2);
        assert!((0..19).all(|i| out[0].contains(&i)), "{out:?}");
        assert_eq!(out[1], patches[2]);
    }

    #[test]
    fn a_tie_keeps_the_pixel_on_its_own_side() {
        // Two coplanar faces side by side (z = 0 both): every pixel lies on both planes.
        let mut points = face(0, 0.0);
        points.extend(face(4, 0.0));
        let patches: Vec<Vec<u32>> = vec![(0..16).collect(), (16..32).collect()];
        let eye = [0.0, 0.0, 1.0];
        let surfaces: Vec<_> = patches
            .iter()
            .map(|m| patch_plane(&points, m, eye))
            .collect();
        let edges = vec![vec![(1, 1.0)], vec![(0, 1.0)]];
        let out = settle(&points, &patches, &edges, &surfaces, &[0, 1], 2);
        assert_eq!(out, patches);
    }
}
