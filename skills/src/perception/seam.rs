//! Where a cut parts a cluster, the pixels along it given to the side whose surface they lie on.
//!
//! Why: the cut (`cuts.rs`) is made between whole patches, and a patch is some 7 x 7 pixels
//! seeded on a grid that knows nothing of where two objects meet, so the patches along a
//! contact straddle it and the cut runs up to half a patch off the contact. On a cup of 150
//! pixels touching a box, that is 20-30 of the box's pixels in the cup's cluster: over the 10 %
//! of a cluster that issue 12 allows another object. Each pixel of a patch that touches the
//! other side is given to the side of the plane (`convexity.rs`) it lies nearest, among its own
//! patch's and its neighbouring patches' (the patches it links to): a pixel of the box lies in
//! the box face's plane, whichever patch the grid put it in. Patches away from the cut keep
//! their side whole. On the clutter benchmark, against the same settings without it (the
//! `settle_seams=false` row of BENCHMARKS.md), this finds 95.5 % of the objects, not 95.0 %,
//! splits 52 touching pairs of 62, not 49 of 63, and leaves a cup, the teapot or the towel in
//! pieces in 5 frames, not 8; the price is one pair 1-2 cm apart merged, not none (a teapot's
//! handle, moved off its patch, linked to the can behind it).

use super::convexity::PatchSurface;
use super::local_plane::point;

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
    surfaces: &[Option<PatchSurface>],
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
        let candidates = || edges[k].iter().map(|e| e.0).chain(std::iter::once(k));
        for &i in members {
            let x = point(&points[i as usize]);
            let mut best: Option<(f64, usize)> = None;
            for q in candidates() {
                if let Some(plane) = &surfaces[q] {
                    let r = plane.normal.dot(&(x - plane.centre)).abs();
                    if best.is_none_or(|(b, _)| r < b) {
                        best = Some((r, side[q]));
                    }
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
    use super::*;

    /// 16 pixels of 5 mm on the plane z = `z`, starting at column `u0` of a 4-row strip.
    fn face(u0: usize, z: f32) -> Vec<[f32; 3]> {
        (0..16)
            .map(|k| [(u0 + k % 4) as f32 * 0.005, (k / 4) as f32 * 0.005, z])
            .collect()
    }

    #[test]
    fn a_pixel_of_the_other_face_goes_to_its_side_and_the_rest_stay() {
        // Patch 0 (side 0): 16 pixels on z = 0 and, straddling the contact, 3 on the other
        // face's plane z = 0.05; patch 1 (side 1): 16 pixels on z = 0.05; patch 2 (side 0),
        // linked to patch 0 only: away from the cut.
        let mut points = face(0, 0.0);
        points.extend([[0.02, 0.0, 0.05], [0.02, 0.005, 0.05], [0.02, 0.01, 0.05]]);
        points.extend(face(5, 0.05));
        points.extend(face(10, 0.0));
        let patches: Vec<Vec<u32>> =
            vec![(0..19).collect(), (19..35).collect(), (35..51).collect()];
        let eye = [0.0, 0.0, 1.0];
        // The straddling patch's own plane is no use to it: the test gives it none, so its
        // pixels are told apart by the planes of the patches beside it.
        let surfaces = vec![
            None,
            PatchSurface::of(&points, &patches[1], eye),
            PatchSurface::of(&points, &patches[2], eye),
        ];
        let edges = vec![vec![(1, 1.0), (2, 1.0)], vec![(0, 1.0)], vec![(0, 1.0)]];
        let out = settle(&points, &patches, &edges, &surfaces, &[0, 1, 0], 2);
        let moved: Vec<u32> = (16..19).collect();
        assert!(moved.iter().all(|i| out[1].contains(i)), "{out:?}");
        assert!((0..16).chain(35..51).all(|i| out[0].contains(&i)));
        assert_eq!(out[0].len() + out[1].len(), 51);
    }

    #[test]
    fn patches_away_from_the_cut_keep_their_side_whole() {
        // Two sides that touch nowhere: nothing moves, whatever the planes say.
        let mut points = face(0, 0.0);
        points.extend(face(5, 0.05));
        let patches: Vec<Vec<u32>> = vec![(0..16).collect(), (16..32).collect()];
        let eye = [0.0, 0.0, 1.0];
        let surfaces: Vec<_> = patches
            .iter()
            .map(|m| PatchSurface::of(&points, m, eye))
            .collect();
        let out = settle(&points, &patches, &[vec![], vec![]], &surfaces, &[1, 0], 2);
        assert_eq!(out, vec![patches[1].clone(), patches[0].clone()]);
    }
}
