//! Compact surface patches (superpixels) inside each euclidean cluster: the nodes of the graph
//! the normalised cut (`cuts.rs`) is made on, in place of single pixels.
//!
//! Why patches: the cut's eigenvector on a graph of pixels would cost more than the rest of the
//! pipeline, and a neck between two objects is a few pixels wide anyway: a graph of patches a few
//! pixels across, linked by the summed pixel links between them, has the same narrow places with
//! one node per `size` x `size` tile. The patches are SLIC clusters on the pixel grid: seeds one
//! per tile, each pixel given to the seed nearest in a distance that weighs its 3-D offset (over
//! `spread`) against its image offset (over `size`), among the seeds of the four tiles nearest
//! it (the usual nine took 1.2 M more instructions on the bench frame and, tried on the clutter
//! benchmark during development, found the same objects), two
//! rounds, then split into their connected pieces. A patch never spans two euclidean
//! clusters, and the 3-D term keeps it on one side of a step or a gap that the clustering
//! bridged: the pixels beyond lie nearer to the seeds on their own side (but see below).
//!
//! A third term weighs the pixel's normal against the patch's mean normal, `1 - cos` of the
//! angle between them, as VCCS's supervoxels do (the patches LCCP's convexity test is made
//! on). Why: where a cup touches a box there is no step for the 3-D term to see, and a patch
//! seeded on the grid straddles the contact, half cup, half box, its plane a blend of both that
//! the valley test (`convexity.rs`) takes for a smooth surface. With the normals weighed, the
//! patches along the contact take one face each. Measured on the clutter benchmark's frames
//! (BENCHMARKS.md, "Perception in clutter"): on the six sets of 30 frames a kind it was chosen
//! on, 4479 objects found of 4721 (4442 without), 20 merged pairs at 1 cm or more (21), 286
//! touching pairs split of 368 (274); on three sets it was not chosen on, 2237 of 2371 found
//! (2228), 8 merged pairs (11), 147 touching pairs split (139). It costs 1.2 M instructions a
//! frame on the 12-object bench frame (31.6 M): the normals of every pixel of a cluster that
//! may be cut, not only of those on a patch border, and the term.
//!
//! What it gives up: a pixel's normal is noisy (a 3 x 3 window at the camera's noise), and a
//! normal far off its patch's can outweigh a step of a centimetre or two, which the 3-D term
//! alone keeps patches from straddling (in a review's development measurement, not kept, on a
//! plane with a 2 cm step inside a tile and 4 mm of noise: 58 patches of 20 frames straddled
//! it, 7 without the normals). The links' own tests still see such a step; and capping the
//! term at 1 to 8 times an offset's weight (a development switch, not kept) found 22 to 48
//! objects fewer over the six sets: a crease's evidence is worth more here than the step's.

use super::grid::{column_row, for_each_neighbour};

/// Rounds of assignment and update.
const ROUNDS: usize = 2;

/// Where an empty tile's stand-in seed lies (m, pixels): far beyond any point of a camera frame
/// (within some 1e10 m of the origin), so beyond any real seed, and its squared distance,
/// weighed, finite in f32 at the patch spreads that make sense.
const FAR: f32 = 1.0e12;

/// Pieces of a patch smaller than this join the neighbouring patch they touch most.
const MIN_PIECE: usize = 4;

/// How [`patches`] weighs a pixel's distance to a patch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchShape {
    /// Side (pixels) of the tiles the seeds are laid on; an image offset of this weighs 1.
    pub size: usize,
    /// A 3-D offset (m) of this weighs 1.
    pub spread: f64,
    /// Weight of `1 - cos` of the angle between the pixel's normal and the patch's mean normal
    /// ([`normal_weight`]); 0 weighs no normals.
    pub normal_weight: f64,
}

/// The weight of `1 - cos` that makes a normal difference of `degrees` weigh 1, as much as an
/// offset of the spread; 0 for 0 degrees (no normals weighed).
pub fn normal_weight(degrees: f64) -> f64 {
    let gap = 1.0 - degrees.to_radians().cos();
    if gap > 0.0 { 1.0 / gap } else { 0.0 }
}

/// SLIC patches of the `clusters` (pixel indices into an organised `width` x `height` frame,
/// robot-frame `points`), seeded and weighed as `shape` says; `normal(i)` is pixel `i`'s unit
/// normal (NaN where it has none, and then its normal weighs nothing). Returns each patch with
/// the index of its cluster; a cluster of at most `2 size^2` pixels is one patch.
pub fn patches(
    points: &[[f32; 3]],
    clusters: &[Vec<u32>],
    width: usize,
    height: usize,
    shape: &PatchShape,
    normal: impl Fn(usize) -> [f32; 3],
) -> Vec<(usize, Vec<u32>)> {
    let n = width * height;
    let size = shape.size.max(1);
    let mut out = Vec::new();
    if points.len() != n {
        return clusters.iter().cloned().enumerate().collect();
    }
    let (w_img, w_3d) = (
        1.0 / (size * size) as f32,
        (1.0 / (shape.spread * shape.spread)) as f32,
    );
    let w_n = shape.normal_weight as f32;
    let weigh_normals = w_n > 0.0;
    // A normal as the patches take it, flagged: the unit normal and 1, or zeros where there is
    // none (a zero normal adds nothing to a patch's sum, and its 0 leaves the term out).
    let flagged = |v: [f32; 3]| {
        if v.iter().all(|x| x.is_finite()) {
            [v[0], v[1], v[2], 1.0]
        } else {
            [0.0; 4]
        }
    };
    let mut owner = vec![u32::MAX; n];
    let mut piece = vec![u32::MAX; n];
    for (c, members) in clusters.iter().enumerate() {
        if members.len() <= 2 * size * size {
            out.push((c, members.clone()));
            continue;
        }
        // Each member's column and row, and its normal when they are weighed, worked out once
        // (the rounds below ask for them often).
        let uv: Vec<(usize, usize)> = members
            .iter()
            .map(|&i| column_row(i as usize, width))
            .collect();
        let normals: Vec<[f32; 4]> = if weigh_normals {
            members
                .iter()
                .map(|&i| flagged(normal(i as usize)))
                .collect()
        } else {
            Vec::new()
        };
        // Seeds: per tile of the cluster's bounding box, the member nearest the tile's centre.
        let (mut u0, mut v0, mut u1, mut v1) = (usize::MAX, usize::MAX, 0, 0);
        for &(u, v) in &uv {
            (u0, v0, u1, v1) = (u0.min(u), v0.min(v), u1.max(u), v1.max(v));
        }
        let tiles_x = (u1 - u0) / size + 1;
        let tiles = tiles_x * ((v1 - v0) / size + 1);
        // Where normals are weighed, a member with one comes first: a seed without a normal
        // leaves the term out for every pixel, which is the term's best value, not a neutral
        // one, and would draw the pixels of both faces of a crease.
        // Per tile, the member chosen (its place in `members`) and its key.
        let mut best: Vec<Option<(usize, (bool, usize))>> = vec![None; tiles];
        for (m, &(u, v)) in uv.iter().enumerate() {
            let (u, v) = (u - u0, v - v0);
            let tile = (v / size) * tiles_x + u / size;
            let (cu, cv) = ((u / size) * size + size / 2, (v / size) * size + size / 2);
            let unknown = weigh_normals && normals[m][3] == 0.0;
            let d = (unknown, u.abs_diff(cu).pow(2) + v.abs_diff(cv).pow(2));
            if best[tile].is_none_or(|(_, e)| d < e) {
                best[tile] = Some((m, d));
            }
        }
        let mut seeds: Vec<([f32; 3], [f32; 2])> = Vec::new();
        // Each seed's mean normal and 1 (zeros where none is known or none is weighed).
        let mut seed_normal: Vec<[f32; 4]> = Vec::new();
        // The seed of each tile, on a grid with a border of empty tiles all round, so that the
        // tiles next to any pixel's are all on the grid.
        let stride = tiles_x + 2;
        let mut by_tile: Vec<u32> = vec![u32::MAX; stride * (tiles / tiles_x + 2)];
        for (tile, b) in best.iter().enumerate() {
            if let Some((m, _)) = b {
                let (i, (u, v)) = (members[*m] as usize, uv[*m]);
                by_tile[(tile / tiles_x + 1) * stride + tile % tiles_x + 1] = seeds.len() as u32;
                seeds.push((points[i], [u as f32, v as f32]));
                seed_normal.push(if weigh_normals { normals[*m] } else { [0.0; 4] });
            }
        }
        // An empty tile holds a seed so far away that it does not win: the search below then
        // needs no test per tile. A pixel's own tile always has a real seed (the tile's member
        // nearest its centre), which beats it.
        let nowhere = seeds.len() as u32;
        seeds.push(([FAR; 3], [FAR; 2]));
        seed_normal.push([0.0; 4]);
        for k in &mut by_tile {
            if *k == u32::MAX {
                *k = nowhere;
            }
        }
        // Each pixel's tile on that grid; each pixel starts with its own tile's seed.
        let tile_of: Vec<usize> = uv
            .iter()
            .map(|&(u, v)| ((v - v0) / size + 1) * stride + (u - u0) / size + 1)
            .collect();
        let mut assign: Vec<usize> = tile_of.iter().map(|&t| by_tile[t] as usize).collect();
        // The seeds of the four tiles nearest each pixel, row by row from this corner: its own
        // and the three towards the quarter of its tile it lies in. A seed of a tile on the
        // other side lies at least half a tile farther in the image than those.
        let corner: Vec<usize> = uv
            .iter()
            .zip(&tile_of)
            .map(|(&(u, v), &t)| {
                let (du, dv) = ((u - u0) % size, (v - v0) % size);
                t - if dv < size / 2 { stride } else { 0 } - usize::from(du < size / 2)
            })
            .collect();
        for round in 0..ROUNDS {
            for (m, &i) in members.iter().enumerate() {
                let (u, v) = uv[m];
                let p = points[i as usize];
                let pn = if weigh_normals { normals[m] } else { [0.0; 4] };
                let (mut best, mut nearest) = (f32::INFINITY, assign[m]);
                for offset in [0, 1, stride, stride + 1] {
                    let k = by_tile[corner[m] + offset] as usize;
                    let (c, q) = seeds[k];
                    let d3 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
                    let d2 = (u as f32 - q[0]).powi(2) + (v as f32 - q[1]).powi(2);
                    let sn = seed_normal[k];
                    let cos = pn[0] * sn[0] + pn[1] * sn[1] + pn[2] * sn[2];
                    // Where either normal is unknown its 0 leaves the term out, so that it
                    // favours no seed (times 1 where both are known: the term exactly).
                    let dn = (1.0 - cos) * pn[3] * sn[3];
                    let d = d3 * w_3d + d2 * w_img + dn * w_n;
                    // Selects, not a branch: which seed is nearest is a coin toss at every
                    // patch border, and a mispredicted branch costs more than both moves.
                    let nearer = d < best;
                    best = if nearer { d } else { best };
                    nearest = if nearer { k } else { nearest };
                }
                assign[m] = nearest;
            }
            // Update: each seed to its members' mean (not after the last assignment, which
            // is the result).
            if round + 1 == ROUNDS {
                break;
            }
            let mut sum = vec![([0.0f64; 3], [0.0f64; 2], 0usize); seeds.len()];
            let mut normal_sum = vec![[0.0f32; 3]; if weigh_normals { seeds.len() } else { 0 }];
            if weigh_normals {
                for (m, &k) in assign.iter().enumerate() {
                    let (q, s) = (normals[m], &mut normal_sum[k]);
                    *s = [s[0] + q[0], s[1] + q[1], s[2] + q[2]];
                }
            }
            for (m, &i) in members.iter().enumerate() {
                let p = points[i as usize];
                let (u, v) = uv[m];
                let s = &mut sum[assign[m]];
                for (acc, c) in s.0.iter_mut().zip(p) {
                    *acc += c as f64;
                }
                s.1[0] += u as f64;
                s.1[1] += v as f64;
                s.2 += 1;
            }
            for (k, (c, q, count)) in sum.into_iter().enumerate() {
                if count > 0 {
                    let c_n = count as f64;
                    seeds[k].0 = [
                        (c[0] / c_n) as f32,
                        (c[1] / c_n) as f32,
                        (c[2] / c_n) as f32,
                    ];
                    seeds[k].1 = [(q[0] / c_n) as f32, (q[1] / c_n) as f32];
                    if let Some(s) = normal_sum.get(k) {
                        let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
                        // No member with a normal (or normals that cancel): the seed keeps the
                        // one it had.
                        if len > 1e-6 {
                            seed_normal[k] = [s[0] / len, s[1] / len, s[2] / len, 1.0];
                        }
                    }
                }
            }
        }
        // Connected pieces of each patch (8-connected in the image).
        let base = out.len();
        for (m, &i) in members.iter().enumerate() {
            owner[i as usize] = (base + assign[m]) as u32;
        }
        let mut pieces: Vec<Vec<u32>> = Vec::new();
        let mut stack = Vec::new();
        for &start in members {
            if piece[start as usize] != u32::MAX {
                continue;
            }
            let id = pieces.len() as u32;
            stack.push(start);
            piece[start as usize] = id;
            let mut got = Vec::new();
            while let Some(i) = stack.pop() {
                got.push(i);
                let i = i as usize;
                let (u, v) = column_row(i, width);
                let mut visit = |j: usize| {
                    if owner[j] == owner[i] && piece[j] == u32::MAX {
                        piece[j] = id;
                        stack.push(j as u32);
                    }
                };
                // 8-connected, as the clustering's links are.
                for_each_neighbour(i, (u, v), width, height, |_, _, j| visit(j));
            }
            pieces.push(got);
        }
        // Small pieces join the neighbouring piece (of this cluster) they touch most.
        let mut join: Vec<Option<u32>> = vec![None; pieces.len()];
        for (k, p) in pieces.iter().enumerate() {
            if p.len() >= MIN_PIECE {
                continue;
            }
            let mut count: std::collections::HashMap<u32, usize> = Default::default();
            for &i in p {
                let i = i as usize;
                let (u, v) = column_row(i, width);
                let around = [
                    (u > 0).then(|| i - 1),
                    (u + 1 < width).then(|| i + 1),
                    (v > 0).then(|| i - width),
                    (v + 1 < height).then(|| i + width),
                ];
                for j in around.into_iter().flatten() {
                    if piece[j] != u32::MAX && piece[j] != k as u32 {
                        *count.entry(piece[j]).or_default() += 1;
                    }
                }
            }
            join[k] = count
                .into_iter()
                .filter(|(q, _)| pieces[*q as usize].len() >= MIN_PIECE)
                .max_by_key(|(q, c)| (*c, u32::MAX - *q))
                .map(|(q, _)| q);
        }
        let mut merged: Vec<Vec<u32>> = vec![Vec::new(); pieces.len()];
        for (k, p) in pieces.into_iter().enumerate() {
            let to = join[k].map_or(k, |q| q as usize);
            merged[to].extend(p);
        }
        for m in merged.into_iter().filter(|m| !m.is_empty()) {
            out.push((c, m));
        }
        for &i in members {
            owner[i as usize] = u32::MAX;
            piece[i as usize] = u32::MAX;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tiles of `size` pixels, offsets over 1 cm, normals weighed by `normal_weight`.
    fn shape(size: usize, normal_weight: f64) -> PatchShape {
        PatchShape {
            size,
            spread: 0.01,
            normal_weight,
        }
    }

    #[test]
    fn a_normal_difference_weighs_one_at_its_angle() {
        let w = normal_weight(13.0);
        assert!((w * (1.0 - 13f64.to_radians().cos()) - 1.0).abs() < 1e-12);
        assert!((normal_weight(90.0) - 1.0).abs() < 1e-12);
        assert_eq!(normal_weight(0.0), 0.0);
    }

    /// Two faces meeting without a step in a valley along column `crease` of a 40 x 20 frame,
    /// 5 mm pixels 1 m from the camera, each rising 25 degrees away from it; with each pixel's
    /// normal.
    fn crease_frame(crease: usize) -> (Vec<[f32; 3]>, impl Fn(usize) -> [f32; 3]) {
        let tilt = 25f32.to_radians();
        let pts = (0..800)
            .map(|i| {
                let (u, v) = (i % 40, i / 40);
                let off = (u as f32 - crease as f32).abs() * 0.005;
                [u as f32 * 0.005, v as f32 * 0.005, 1.0 - off * tilt.tan()]
            })
            .collect();
        let normal = move |i: usize| {
            let side = if i % 40 < crease { 1.0 } else { -1.0 };
            [side * tilt.sin(), 0.0, -tilt.cos()]
        };
        (pts, normal)
    }

    /// How many of the frame's patches hold pixels of both sides of column `crease`.
    fn straddling(patches: &[(usize, Vec<u32>)], crease: usize) -> usize {
        patches
            .iter()
            .filter(|(_, m)| {
                let left = m.iter().filter(|&&i| (i as usize % 40) < crease).count();
                left > 0 && left < m.len()
            })
            .count()
    }

    #[test]
    fn with_the_normals_weighed_the_patches_take_one_face_of_a_crease_each() {
        // The crease inside a tile of 5 (column 22), so that a tile's patch straddles it.
        let (pts, normal) = crease_frame(22);
        let all: Vec<u32> = (0..800).collect();
        let run = |w: f64| {
            patches(
                &pts,
                std::slice::from_ref(&all),
                40,
                20,
                &shape(5, w),
                &normal,
            )
        };
        assert!(
            straddling(&run(0.0), 22) > 0,
            "without normals a patch straddles"
        );
        assert_eq!(straddling(&run(normal_weight(13.0)), 22), 0);
    }

    #[test]
    fn a_seed_pixel_without_a_normal_does_not_draw_both_faces() {
        // The crease of the test above, with no normal at the pixel nearest each tile's centre
        // (the seeds' first choice), the crease column's tile centre among them: the seeds are
        // taken from pixels that have one, and still no patch straddles the crease.
        let (pts, normal) = crease_frame(22);
        let holes = |i: usize| {
            let (u, v) = (i % 40, i / 40);
            if u % 5 == 2 && v % 5 == 2 {
                [f32::NAN; 3]
            } else {
                normal(i)
            }
        };
        let all: Vec<u32> = (0..800).collect();
        let p = patches(&pts, &[all], 40, 20, &shape(5, normal_weight(13.0)), holes);
        assert_eq!(straddling(&p, 22), 0);
    }

    #[test]
    fn normals_that_are_all_unknown_weigh_nothing() {
        // The crease frame with no normal anywhere: the same patches as with no normals
        // weighed.
        let (pts, _) = crease_frame(22);
        let all: Vec<u32> = (0..800).collect();
        let none = |_: usize| [f32::NAN; 3];
        let weighed = patches(
            &pts,
            std::slice::from_ref(&all),
            40,
            20,
            &shape(5, 40.0),
            none,
        );
        let plain = patches(&pts, &[all], 40, 20, &shape(5, 0.0), none);
        assert_eq!(weighed, plain);
    }

    #[test]
    fn a_plane_is_cut_into_compact_patches_and_a_step_stays_between_them() {
        // 40 x 20 pixels of a plane at 1 m, 5 mm apart; the right half 2 cm nearer.
        let (w, h) = (40, 20);
        let pts: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                let (u, v) = (i % w, i / w);
                let z = if u >= 20 { 0.98 } else { 1.0 };
                [u as f32 * 0.005, v as f32 * 0.005, z]
            })
            .collect();
        let all: Vec<u32> = (0..(w * h) as u32).collect();
        let p = patches(&pts, &[all], w, h, &shape(5, 0.0), |_| [f32::NAN; 3]);
        assert_eq!(p.iter().map(|x| x.1.len()).sum::<usize>(), w * h);
        assert!(p.len() >= 16 && p.len() <= 40, "{} patches", p.len());
        for (c, patch) in &p {
            assert_eq!(*c, 0);
            let near = patch.iter().filter(|&&i| i as usize % w >= 20).count();
            assert!(near == 0 || near == patch.len(), "a patch spans the step");
        }
    }
}
