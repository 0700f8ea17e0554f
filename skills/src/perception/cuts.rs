//! Two objects in one cluster, parted where the cluster is narrowest: a normalised cut (Shi and
//! Malik) of each euclidean cluster's surface patches, weighted by the surface test.
//!
//! Why a cut and not a local test: at the SR4000's noise (4 mm on a bright face at 1.3 m, about a
//! centimetre on a dark one at 1.4 m) and 5-6 mm pixels, no test between two pixels tells a
//! crease or a one-centimetre step from noise without also cutting the faces of single objects
//! apart (`surfaces.rs`; swept in BENCHMARKS.md). What does not drown in the noise is the shape of
//! the whole cluster's link graph. Two objects a centimetre apart that the clustering joined are
//! joined through a few links across the gap, a neck; two touching objects through the links
//! along their contact, where the surface test, noisy as it is pixel by pixel, rejects most of
//! them (a crease or a step); one object's halves through every link across it, most of them
//! accepted. The graph's Fiedler vector orders the cluster so that its narrow places come
//! between low and high values (the normalised cut's relaxation), and each threshold of that
//! order is a cut, measured by its *neck*: the weight of the links it cuts over the square root
//! of a quarter of the smaller side's volume (its summed link weights, about eight a pixel with
//! the eight-neighbour links, so the root is about the side's width in pixels times 1.4). A neck
//! narrow for the pieces it joins scores low wherever it is; a straight cut across one object,
//! compact or long, crosses about three links per pixel of its width and, with the smaller side
//! at least as long as the object is wide, scores about three (the default threshold is 1).
//! Plain conductance (over the volume itself) also scores a long object's middle as low as a
//! neck between two compact objects, and its threshold depends on the clusters' size; the neck
//! reads the same at any range and size. (The two were tried during development on an earlier
//! cut graph and found as many objects at their best thresholds; that code is not kept.)
//!
//! The graph is over the cluster's patches (`patches.rs`, SLIC superpixels of up to `patch_size`
//! squared pixels), not its pixels, so the eigenvector costs little: edge weights are the summed
//! pixel links (the clustering's own, in its window) between two patches (1 for a link the
//! surface test accepts, `rejected_weight` for one it rejects), a patch's volume all its links.
//! Two patches whose planes meet in a valley (`convexity.rs`: LCCP's convexity test, the crease
//! where a can touches a box, too gradual for the pixel test) have every link between them
//! weighed as a rejected one.
//! The Fiedler vector is the normalised adjacency's eigenvector next after the trivial one:
//! its eigenvalue by bisection on nalgebra's tridiagonal form of the matrix, the vector by
//! inverse iteration (`Subgraph::fiedler_dense`; a cluster has 4-80 patches on the clutter
//! benchmark). Only a graph of over [`DENSE_NODES`] falls back to power iteration, which where
//! it has not converged in its 150 rounds (most of the benchmark's graphs, in a development
//! count) sweeps a mix of eigenvectors; the exact vector finds more objects (BENCHMARKS.md,
//! "Perception in clutter"). A cluster is split at the vector's best threshold when the neck is
//! under `max_neck` and both sides show the camera at least `min_area`: a handle, a spout or a knob is
//! a neck too, but only an object-sized piece is cut off (issue 12: keep small appendages with
//! the region they touch, split only where both sides are object-sized). Nor is a threshold a
//! cut where one side rests on the other ([`rests_on`]: a teapot's lid and shoulder on its body,
//! which meet it in a valley too); the sweep takes the best threshold that passes both tests.
//! And no cut is made in a set of patches whose pixels lie on one cylinder (`cylinder.rs`: a
//! paper towel lying on its side, narrowed by an object in front of it, is one object).
//! Each side is cut again, to `MAX_DEPTH` levels. The pixels along the cuts then go to the side
//! whose surface they lie on (`seam.rs`).

use nalgebra::{DMatrix, DVector, SymmetricTridiagonal};

use super::convexity::{concave, patch_plane};
use super::cylinder::{fit_cylinder, is_one_cylinder};
use super::grid::{Frame, column_row};
use super::local_plane::Plane;
use super::patches::{PatchShape, patches};
use super::seam::settle;

/// How [`split_clusters`] decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutSettings {
    /// Cut where the neck (see the module docs) is under this; 0 cuts nothing.
    pub max_neck: f64,
    /// Each side of a cut shows the camera at least this area (m^2).
    pub min_area: f64,
    /// Weight of a link the surface test rejects (an accepted link weighs 1).
    pub rejected_weight: f64,
    /// Half-width (pixels) of the window two linked pixels lie in: the clustering's, so the
    /// cut sees every link the clustering made.
    pub radius: usize,
    /// Side (pixels) of the tiles the patches are seeded in.
    pub patch_size: usize,
    /// Distance (m) over which a pixel's 3-D offset from a patch centre is weighed.
    pub patch_spread: f64,
    /// Weight of a pixel's normal difference from a patch, `1 - cos`, against the offsets
    /// (`patches.rs`); 0 weighs no normals.
    pub patch_normal_weight: f64,
    /// Every link between two patches meeting in a valley whose normals are further apart than
    /// the angle of this cosine (`convexity.rs`) weighs as a rejected link; 1 or more (no angle)
    /// or -1 or less (past every angle) weighs no valley.
    pub concave_cos: f64,
    /// No cut is made where one side's lowest point stands higher above the table than the
    /// other's lowest by more than this share of the other's height span: the side rests on
    /// the other (a lid, a teapot's top; [`rests_on`]). 0 refuses every cut between sides that
    /// do not reach equally low; above 1 refuses only a side wholly above the other; infinite
    /// refuses none.
    pub resting_share: f64,
    /// The table's unit normal, up (the points' frame).
    pub up: [f64; 3],
    /// Whether the pixels of the patches along a cut go to the side whose plane they lie
    /// nearest (`seam.rs`) rather than with their whole patch.
    pub settle_seams: bool,
    /// No cut is made in a set of patches whose pixels lie on one cylinder of the seed's radii
    /// within this RMS distance (m; `cylinder.rs`); 0 fits none.
    pub cylinder_rms: f64,
}

/// Levels of cuts below a cluster: up to 2^4 objects in one cluster.
const MAX_DEPTH: usize = 4;
/// Subgraphs of up to this many patches get their Fiedler vector from the dense eigensolver
/// (exact, in time cubic in the patches: bounded here), larger ones from power iteration.
const DENSE_NODES: usize = 128;
/// How far above the Fiedler value the inverse iteration is shifted (absolute: the value lies in
/// [-1, 1]). `B - s I` is then negative definite, so never singular, and each solve shrinks an
/// eigenvector whose eigenvalue lies `g` below the Fiedler value by `1e-9 / g` against it: by a
/// million or more for a gap of 1e-3.
const INVERSE_SHIFT: f64 = 1e-9;
/// Solves of the inverse iteration.
const INVERSE_STEPS: usize = 2;
/// Most rounds of the power iteration ...
const ROUNDS: usize = 150;
/// ... which stops when a round moves the unit vector by less than this (squared).
const CONVERGED: f64 = 1e-10;

/// A cluster's patch graph.
struct Graph {
    /// Each patch's pixels.
    patches: Vec<Vec<u32>>,
    /// Visible area (m^2) of each patch.
    area: Vec<f64>,
    /// Lowest and highest point of each patch along the table's normal (m).
    heights: Vec<(f64, f64)>,
    /// Summed link weight between two patches, both ways (`edges[a]` lists `(b, w)`).
    edges: Vec<Vec<(usize, f64)>>,
    /// Weight of the links inside each patch, counted both ways.
    inner: Vec<f64>,
}

/// Splits each of the `clusters` (sorted pixel indices of an organised `width` x `height` frame,
/// robot-frame `points`, as `grid_clusters` gives them) at its narrowest neck while both sides
/// are object-sized (see the module docs). `linked(i, j)` is whether two 4-neighbours link at
/// all (the euclidean test); `accepted(i, j)` whether the surface test accepts the link;
/// `normal(i)` pixel `i`'s unit normal (NaN where it has none), which the patches weigh.
/// Returns the objects, each sorted, and how many cuts were made.
pub fn split_clusters(
    frame: &Frame<'_>,
    clusters: Vec<Vec<u32>>,
    linked: impl Fn(usize, usize) -> bool,
    accepted: impl Fn(usize, usize) -> bool,
    normal: impl Fn(usize) -> [f32; 3],
    s: &CutSettings,
) -> (Vec<Vec<u32>>, usize) {
    if !frame.consistent() || s.max_neck <= 0.0 {
        return (clusters, 0);
    }
    let mut out = Vec::new();
    let mut cuts = 0;
    let (points, width, height) = (frame.points, frame.width, frame.height);
    let mut patch_of = vec![u32::MAX; points.len()];
    // Only clusters large enough to hold two objects are cut.
    let (small, large): (Vec<Vec<u32>>, Vec<Vec<u32>>) = clusters
        .into_iter()
        .partition(|m| frame.area(m) < 2.0 * s.min_area);
    out.extend(small);
    let mut of_cluster: Vec<Vec<Vec<u32>>> = vec![Vec::new(); large.len()];
    let shape = PatchShape {
        size: s.patch_size,
        spread: s.patch_spread,
        normal_weight: s.patch_normal_weight,
    };
    for (c, patch) in patches(points, &large, width, height, &shape, &normal) {
        of_cluster[c].push(patch);
    }
    for (cluster, parts) in large.into_iter().zip(of_cluster) {
        if parts.len() < 2 {
            out.push(cluster);
            continue;
        }
        for (k, m) in parts.iter().enumerate() {
            for &i in m {
                patch_of[i as usize] = k as u32;
            }
        }
        // Per patch `a`, the patches `b > a` it links to, with the links the surface test
        // accepts and rejects: counts, so the weight does not depend on the order they come in
        // (the sum of the weights one by one did, in its last bits).
        let mut between: Vec<Vec<(usize, u32, u32)>> = vec![Vec::new(); parts.len()];
        let mut inner = vec![0.0; parts.len()];
        // Every link of the clustering's window, each pixel pair once (the half window after
        // the pixel).
        let r = s.radius as isize;
        for &i in &cluster {
            let i = i as usize;
            let (u, v) = column_row(i, width);
            let (u, v) = (u as isize, v as isize);
            for dv in 0..=r {
                for du in -r..=r {
                    if dv == 0 && du <= 0 {
                        continue;
                    }
                    let (uu, vv) = (u + du, v + dv);
                    if uu < 0 || uu >= width as isize || vv >= height as isize {
                        continue;
                    }
                    let j = vv as usize * width + uu as usize;
                    if patch_of[j] == u32::MAX || !linked(i, j) {
                        continue;
                    }
                    // Links inside a patch count whole: only the links between patches can be
                    // cut, and only theirs are weighed (the surface test is the costly part).
                    let (a, b) = (patch_of[i] as usize, patch_of[j] as usize);
                    if a == b {
                        inner[a] += 2.0;
                    } else {
                        let ok = accepted(i, j);
                        let (a, b) = (a.min(b), a.max(b));
                        // A patch touches a handful of others: a short list, looked through.
                        let at = match between[a].iter().position(|e| e.0 == b) {
                            Some(k) => k,
                            None => {
                                between[a].push((b, 0, 0));
                                between[a].len() - 1
                            }
                        };
                        let e = &mut between[a][at];
                        if ok {
                            e.1 += 1;
                        } else {
                            e.2 += 1;
                        }
                    }
                }
            }
        }
        // Summed per pair of patches, each patch's list in the order of the patches it links;
        // every link of a pair meeting in a valley weighs as a rejected one.
        let valleys = s.concave_cos > -1.0 && s.concave_cos < 1.0;
        let surfaces: Vec<Option<Plane>> = if valleys || s.settle_seams {
            parts
                .iter()
                .map(|m| patch_plane(points, m, frame.viewpoint))
                .collect()
        } else {
            vec![None; parts.len()]
        };
        let mut edges: Vec<Vec<(usize, f64)>> = vec![Vec::new(); parts.len()];
        for (a, links) in between.iter_mut().enumerate() {
            links.sort_unstable_by_key(|e| e.0);
            for &(b, accepted, rejected) in links.iter() {
                let valley = match (&surfaces[a], &surfaces[b]) {
                    (Some(pa), Some(pb)) => valleys && concave(pa, pb, s.concave_cos),
                    _ => false,
                };
                let w = if valley {
                    (accepted + rejected) as f64 * s.rejected_weight
                } else {
                    accepted as f64 + rejected as f64 * s.rejected_weight
                };
                edges[a].push((b, w));
                edges[b].push((a, w));
            }
        }
        let up = s.up;
        let height = |i: u32| {
            let p = points[i as usize];
            up[0] * p[0] as f64 + up[1] * p[1] as f64 + up[2] * p[2] as f64
        };
        let g = Graph {
            area: parts.iter().map(|m| frame.area(m)).collect(),
            heights: parts
                .iter()
                .map(|m| {
                    span(m.iter().map(|&i| {
                        let h = height(i);
                        (h, h)
                    }))
                })
                .collect(),
            patches: parts,
            edges,
            inner,
        };
        let all: Vec<usize> = (0..g.patches.len()).collect();
        let mut pieces = Vec::new();
        cuts += bisect(frame, &normal, &g, all, s, 0, &mut pieces);
        for &i in &cluster {
            patch_of[i as usize] = u32::MAX;
        }
        if pieces.len() == 1 {
            // Not cut: the cluster as it came, sorted already.
            debug_assert!(cluster.is_sorted());
            out.push(cluster);
            continue;
        }
        if s.settle_seams {
            let mut side = vec![0; g.patches.len()];
            for (k, piece) in pieces.iter().enumerate() {
                for &p in piece {
                    side[p] = k;
                }
            }
            let sides = settle(points, &g.patches, &g.edges, &surfaces, &side, pieces.len());
            out.extend(sides.into_iter().filter(|m| !m.is_empty()));
            continue;
        }
        for piece in pieces {
            let mut m: Vec<u32> = piece
                .iter()
                .flat_map(|&k| g.patches[k].iter().copied())
                .collect();
            m.sort_unstable();
            out.push(m);
        }
    }
    out.sort_by_key(|m| m[0]);
    (out, cuts)
}

/// Cuts the patch set `nodes` of `g` at its narrowest neck while that is under the limit, both
/// sides are object-sized and the set is not one cylinder (`normal` gives each pixel's normal),
/// recursively; pushes the final pieces. Returns the cuts made.
fn bisect(
    frame: &Frame<'_>,
    normal: &dyn Fn(usize) -> [f32; 3],
    g: &Graph,
    nodes: Vec<usize>,
    s: &CutSettings,
    depth: usize,
    out: &mut Vec<Vec<usize>>,
) -> usize {
    let area: f64 = nodes.iter().map(|&k| g.area[k]).sum();
    if depth >= MAX_DEPTH || nodes.len() < 2 || area < 2.0 * s.min_area {
        out.push(nodes);
        return 0;
    }
    let Some((left, right)) = best_cut(g, &nodes, s) else {
        out.push(nodes);
        return 0;
    };
    // One cylinder's surface, narrowed where something in front hides it, is not two objects
    // (`cylinder.rs`).
    if s.cylinder_rms > 0.0 {
        let pixels: Vec<usize> = nodes
            .iter()
            .flat_map(|&k| g.patches[k].iter().map(|&i| i as usize))
            .collect();
        let fit = fit_cylinder(frame.points, normal, &pixels);
        if is_one_cylinder(fit, s.cylinder_rms) {
            out.push(nodes);
            return 0;
        }
    }
    1 + bisect(frame, normal, g, left, s, depth + 1, out)
        + bisect(frame, normal, g, right, s, depth + 1, out)
}

/// The lowest and highest of height spans (m); `(inf, -inf)` for none.
fn span(spans: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    spans.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b)| {
        (lo.min(a), hi.max(b))
    })
}

/// Whether a side spanning heights `top` rests on a side spanning `base`: the lowest point of
/// `top` stands higher above the table than the lowest of `base` by more than `share` of
/// `base`'s height span. Every object of the seed's set stands on the table, none on another,
/// so a piece of one cluster resting on the other piece is part of the same object: a teapot's
/// lid and shoulder above the body they sit on, which meet it in a valley (`convexity.rs`) as a
/// touching object does. Two objects side by side both reach down toward the table. What this
/// gives up: an object stacked on another is never cut from it, and an object standing right
/// behind a shorter one, seen only above it, rests on it by this test when the two are linked
/// (touching, or within the clustering's tolerance). An infinite `share` refuses no cut.
fn rests_on(top: (f64, f64), base: (f64, f64), share: f64) -> bool {
    share.is_finite() && top.0 > base.0 + share * (base.1 - base.0)
}

/// The sweep cut of the Fiedler vector of `nodes`' subgraph with the narrowest neck among those
/// with both sides object-sized and neither resting on the other ([`rests_on`]), if that neck is
/// under the limit.
fn best_cut(g: &Graph, nodes: &[usize], s: &CutSettings) -> Option<(Vec<usize>, Vec<usize>)> {
    let m = nodes.len();
    let sub = Subgraph::of(g, nodes)?;
    let x = if m <= DENSE_NODES {
        sub.fiedler_dense()?
    } else {
        sub.fiedler_power()?
    };
    let (local, degree, sqrt_d) = (&sub.local, &sub.degree, &sub.sqrt_d);
    // Sweep: nodes by D^-1/2 x, each prefix a cut.
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| {
        (x[a] / sqrt_d[a])
            .total_cmp(&(x[b] / sqrt_d[b]))
            .then(a.cmp(&b))
    });
    let total_vol: f64 = degree.iter().sum();
    let total_area: f64 = nodes.iter().map(|&k| g.area[k]).sum();
    // The height spans of each suffix of the order (the side outside a prefix); the prefix's
    // own grows with it.
    let mut after = vec![(f64::INFINITY, f64::NEG_INFINITY); m + 1];
    for p in (0..m).rev() {
        after[p] = span([after[p + 1], g.heights[nodes[order[p]]]].into_iter());
    }
    let mut inside = vec![false; m];
    let (mut vol, mut cut, mut area) = (0.0, 0.0, 0.0);
    let mut heights = (f64::INFINITY, f64::NEG_INFINITY);
    let mut best: Option<(f64, usize)> = None;
    for (p, &a) in order.iter().enumerate().take(m - 1) {
        inside[a] = true;
        vol += degree[a];
        area += g.area[nodes[a]];
        heights = span([heights, g.heights[nodes[a]]].into_iter());
        for &(b, w) in &local[a] {
            cut += if inside[b] { -w } else { w };
        }
        if area < s.min_area || total_area - area < s.min_area {
            continue;
        }
        let outside = after[p + 1];
        if rests_on(heights, outside, s.resting_share)
            || rests_on(outside, heights, s.resting_share)
        {
            continue;
        }
        // The cut's weight against the smaller side's breadth (the square root of its link
        // count, about its pixel width for a compact side): a neck is narrow for the pieces it
        // joins; the middle of a long roll is as wide as the roll.
        let phi = cut / (vol.min(total_vol - vol) / 4.0).sqrt();
        if best.is_none_or(|(b, _)| phi < b) {
            best = Some((phi, p));
        }
    }
    let (phi, p) = best?;
    if phi >= s.max_neck {
        return None;
    }
    let left = order[..=p].iter().map(|&a| nodes[a]).collect();
    let right = order[p + 1..].iter().map(|&a| nodes[a]).collect();
    Some((left, right))
}

/// A set of patches as the eigenvector searches take it: its links, degrees and trivial
/// eigenvector.
struct Subgraph<'a> {
    g: &'a Graph,
    nodes: &'a [usize],
    /// Each node's links to the others of the set: (its place in `nodes`, weight).
    local: Vec<Vec<(usize, f64)>>,
    /// Each node's degree within the set, its inner links included.
    degree: Vec<f64>,
    /// The square roots of `degree`.
    sqrt_d: Vec<f64>,
    /// The trivial eigenvector of the normalised adjacency, `D^1/2 1` made unit.
    trivial: Vec<f64>,
}

impl<'a> Subgraph<'a> {
    /// The subgraph of `g` on `nodes`; `None` when a node has no link inside it (the
    /// clustering linked it through a side a cut already took away): no eigenvector to trust,
    /// and the set stays whole.
    fn of(g: &'a Graph, nodes: &'a [usize]) -> Option<Self> {
        // Each patch's place in `nodes`, if it is one of them.
        let mut index = vec![usize::MAX; g.patches.len()];
        for (a, &k) in nodes.iter().enumerate() {
            index[k] = a;
        }
        let local: Vec<Vec<(usize, f64)>> = nodes
            .iter()
            .map(|&k| {
                g.edges[k]
                    .iter()
                    .filter(|&&(b, _)| index[b] != usize::MAX)
                    .map(|&(b, w)| (index[b], w))
                    .collect()
            })
            .collect();
        let degree: Vec<f64> = (0..nodes.len())
            .map(|a| g.inner[nodes[a]] + local[a].iter().map(|e| e.1).sum::<f64>())
            .collect();
        if degree.iter().any(|d| *d <= 0.0) {
            return None;
        }
        let sqrt_d: Vec<f64> = degree.iter().map(|d| d.sqrt()).collect();
        let l = sqrt_d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let trivial = sqrt_d.iter().map(|x| x / l).collect();
        Some(Self {
            g,
            nodes,
            local,
            degree,
            sqrt_d,
            trivial,
        })
    }

    /// The Fiedler vector of a small subgraph, exactly: of the eigenvectors of the normalised
    /// adjacency `A = D^-1/2 W D^-1/2` (inner links on the diagonal), the one with the largest
    /// eigenvalue once the trivial eigenvector `t = D^1/2 1` (eigenvalue 1) is taken out.
    ///
    /// `B = A - 2 t t'` has `A`'s other eigenvectors and eigenvalues, and `t` at -1, below them all
    /// (a normalised adjacency's lie in [-1, 1]): `B`'s largest eigenvalue is the Fiedler value,
    /// also when the subgraph is in two pieces (eigenvalue 1 twice, one left in `B`). That
    /// eigenvalue comes from nalgebra's tridiagonal form of `B` ([`largest_eigenvalue`]); the
    /// vector from inverse iteration, `(B - s I) y = x` with `s` just above the eigenvalue: two
    /// solves of one LU factorisation, under half the instructions of every eigenvector at
    /// once, and the same cuts on the clutter benchmark. Two solves take the start vector to
    /// the eigenvector unless the start is nearly orthogonal to it, or the next eigenvalue lies
    /// within about 1e-6 (then the vector is a mix of the two, which sweeps about as well);
    /// the start is the nodes' order, which follows the image.
    fn fiedler_dense(&self) -> Option<Vec<f64>> {
        let (g, nodes, local, degree, sqrt_d) =
            (self.g, self.nodes, &self.local, &self.degree, &self.sqrt_d);
        let m = nodes.len();
        let mut b = DMatrix::<f64>::zeros(m, m);
        for i in 0..m {
            b[(i, i)] = g.inner[nodes[i]] / degree[i];
            for &(j, w) in &local[i] {
                b[(i, j)] = w / (sqrt_d[i] * sqrt_d[j]);
            }
        }
        let t = DVector::from_column_slice(&self.trivial);
        b.ger(-2.0, &t, &t, 1.0);
        // A NaN would make every comparison of the eigenvalue search false.
        if !b.iter().all(|x| x.is_finite()) {
            return None;
        }
        let tridiagonal = SymmetricTridiagonal::new(b.clone());
        let top = largest_eigenvalue(
            tridiagonal.diagonal().as_slice(),
            tridiagonal.off_diagonal().as_slice(),
        );
        let shift = top + INVERSE_SHIFT;
        for k in 0..m {
            b[(k, k)] -= shift;
        }
        let lu = b.lu();
        // From the nodes' order (deterministic), off the trivial vector.
        let mut x = DVector::from_fn(m, |a, _| (a as f64 + 0.5) / m as f64 - 0.5);
        for _ in 0..INVERSE_STEPS {
            x -= &t * t.dot(&x);
            x = lu.solve(&x)?;
            let len = x.norm();
            if !(len.is_finite() && len > 0.0) {
                return None;
            }
            x /= len;
        }
        Some(x.iter().copied().collect())
    }

    /// The Fiedler vector of a large subgraph, approximately: power iteration on
    /// `(I + D^-1/2 W D^-1/2) / 2`, whose eigenvalues lie in [0, 1], from a fixed start (the nodes'
    /// order: deterministic), with the trivial vector deflated.
    fn fiedler_power(&self) -> Option<Vec<f64>> {
        let (g, nodes, local, degree, sqrt_d, trivial) = (
            self.g,
            self.nodes,
            &self.local,
            &self.degree,
            &self.sqrt_d,
            &self.trivial,
        );
        let m = nodes.len();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut x: Vec<f64> = (0..m).map(|a| (a as f64 + 0.5) / m as f64 - 0.5).collect();
        let mut y = vec![0.0; m];
        for round in 0..ROUNDS {
            let dot: f64 = x.iter().zip(trivial).map(|(a, b)| a * b).sum();
            for a in 0..m {
                x[a] -= dot * trivial[a];
            }
            for a in 0..m {
                let mut acc = g.inner[nodes[a]] * x[a] / degree[a];
                for &(b, w) in &local[a] {
                    acc += w * x[b] / (sqrt_d[a] * sqrt_d[b]);
                }
                y[a] = 0.5 * (x[a] + acc);
            }
            let l = norm(&y);
            if l.is_nan() || l <= 0.0 {
                return None;
            }
            let mut change = 0.0;
            for a in 0..m {
                let v = y[a] / l;
                change += (v - x[a]) * (v - x[a]);
                x[a] = v;
            }
            // Converged: the order of the sweep no longer moves.
            if round > 10 && change < CONVERGED {
                break;
            }
        }
        Some(x)
    }
}

/// The largest eigenvalue of the symmetric tridiagonal matrix `T` with this `diagonal` and
/// `off` diagonal, by bisection on Sturm counts: the pivots of `T - x I`'s LDL' factorisation,
/// a recurrence along the diagonal, are negative as many times as `T` has eigenvalues below
/// `x`. Hand-written because nalgebra finds every eigenvalue by QR iteration, where this needs
/// one: that QR was 3.8 % of the 12-object bench frame's time at 8df0089 (`perf record -F 4000
/// taskset -c 1 target/release/examples/perceive_timing bench-12.pcd --runs 400`, the frame from
/// `skills/benches/pcl/compare.sh`), this is at most 64
/// halvings of a recurrence as long as the matrix (about 5,000 steps for 80 patches).
fn largest_eigenvalue(diagonal: &[f64], off: &[f64]) -> f64 {
    let m = diagonal.len();
    // Gershgorin: every eigenvalue lies within a row's off-diagonal sum of its diagonal.
    let reach = |k: usize| {
        let before = if k > 0 { off[k - 1].abs() } else { 0.0 };
        before + off.get(k).map_or(0.0, |o| o.abs())
    };
    let mut lo = (0..m)
        .map(|k| diagonal[k] - reach(k))
        .fold(f64::INFINITY, f64::min);
    let mut hi = (0..m)
        .map(|k| diagonal[k] + reach(k))
        .fold(f64::NEG_INFINITY, f64::max);
    // Eigenvalues below x; a zero pivot is moved off zero by a step too small to change it.
    let tiny = f64::EPSILON * (hi - lo).abs().max(f64::MIN_POSITIVE);
    let below = |x: f64| {
        let mut count = 0;
        let mut q = 1.0;
        for k in 0..m {
            let coupling = if k > 0 {
                off[k - 1] * off[k - 1] / q
            } else {
                0.0
            };
            q = diagonal[k] - x - coupling;
            if q == 0.0 {
                q = -tiny;
            }
            count += usize::from(q < 0.0);
        }
        count
    };
    // At most 64 halvings reach the spacing of f64 around the eigenvalue.
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            break;
        }
        if below(mid) == m {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat frame at 1 m, 5 mm pixels, seen from above: the `shape` pixels are one cluster.
    fn cluster(
        width: usize,
        height: usize,
        shape: impl Fn(usize, usize) -> bool,
    ) -> (Vec<[f32; 3]>, Vec<u32>) {
        let pts = (0..width * height)
            .map(|i| [(i % width) as f32 * 0.005, (i / width) as f32 * 0.005, 0.0])
            .collect();
        let members = (0..(width * height) as u32)
            .filter(|&i| shape(i as usize % width, i as usize / width))
            .collect();
        (pts, members)
    }

    /// The test frames' camera: 1 m above, 5 mm pixels.
    fn frame(pts: &[[f32; 3]], width: usize, height: usize) -> Frame<'_> {
        Frame {
            points: pts,
            width,
            height,
            viewpoint: [0.0, 0.0, 1.0],
            pitch: 0.005,
        }
    }

    fn settings() -> CutSettings {
        CutSettings {
            max_neck: 0.5,
            min_area: 0.0015,
            rejected_weight: 0.1,
            radius: 1,
            patch_size: 5,
            patch_spread: 0.01,
            patch_normal_weight: 0.0,
            concave_cos: 1.0,
            resting_share: 0.7,
            up: [0.0, 0.0, 1.0],
            settle_seams: false,
            cylinder_rms: 0.0,
        }
    }

    /// No pixel has a normal: the patches weigh offsets alone.
    fn no_normal(_: usize) -> [f32; 3] {
        [f32::NAN; 3]
    }

    fn cut(width: usize, height: usize, shape: impl Fn(usize, usize) -> bool) -> Vec<usize> {
        let (pts, members) = cluster(width, height, shape);
        let (out, _) = split_clusters(
            &frame(&pts, width, height),
            vec![members],
            |_, _| true,
            |_, _| true,
            no_normal,
            &settings(),
        );
        let mut sizes: Vec<usize> = out.iter().map(Vec::len).collect();
        sizes.sort_unstable();
        sizes
    }

    #[test]
    fn two_blobs_joined_by_a_thin_neck_are_cut_there() {
        // Two 20 x 20 squares (100 cm^2 each at 1 m) joined by a 2-pixel bridge.
        let sizes = cut(44, 20, |u, v| {
            !(20..24).contains(&u) || (9..11).contains(&v)
        });
        assert_eq!(sizes.len(), 2, "{sizes:?}");
        assert!(sizes[0] >= 400 && sizes[1] >= 400, "{sizes:?}");
    }

    #[test]
    fn a_long_bar_and_a_blob_with_a_small_knob_stay_whole() {
        // A 60 x 12 bar: its middle is as wide as the bar.
        assert_eq!(cut(60, 12, |_, _| true), [720]);
        // A 20 x 20 square with a 4 x 3 knob (3 cm^2): the knob's side is no object.
        assert_eq!(cut(24, 20, |u, v| u < 20 || (8..11).contains(&v)), [412]);
    }

    #[test]
    fn a_neck_of_rejected_links_weighs_less() {
        // Two squares side by side along a full 20-pixel contact: wide, uncut...
        let (pts, members) = cluster(40, 20, |_, _| true);
        let s = settings();
        let (out, _) = split_clusters(
            &frame(&pts, 40, 20),
            vec![members.clone()],
            |_, _| true,
            |_, _| true,
            no_normal,
            &s,
        );
        assert_eq!(out.len(), 1);
        // ... unless the surface test rejects the links across the contact (a crease).
        let crease = |i: usize, j: usize| (i % 40 < 20) == (j % 40 < 20);
        let (out, cuts) = split_clusters(
            &frame(&pts, 40, 20),
            vec![members],
            |_, _| true,
            crease,
            no_normal,
            &s,
        );
        assert_eq!((out.len(), cuts), (2, 1));
    }

    #[test]
    fn two_faces_meeting_in_a_valley_are_cut_there_and_on_a_ridge_are_not() {
        // Two 20 x 20 faces along a full 20-pixel contact, each rising (a valley) or falling (a
        // ridge) 25 degrees away from it, their normals 50 degrees apart: every link accepted,
        // so only the patches' planes see the fold.
        let split = |rise: f32, concave_cos: f64| {
            let (mut pts, members) = cluster(40, 20, |_, _| true);
            for (i, p) in pts.iter_mut().enumerate() {
                let off = ((i % 40) as f32 - 19.5).abs() * 0.005;
                p[2] = rise * off * 25f32.to_radians().tan();
            }
            let s = CutSettings {
                concave_cos,
                ..settings()
            };
            let f = frame(&pts, 40, 20);
            split_clusters(&f, vec![members], |_, _| true, |_, _| true, no_normal, &s).0
        };
        let cos = 18f64.to_radians().cos();
        assert_eq!(
            split(1.0, 1.0).len(),
            1,
            "without the valley weight: one face"
        );
        assert_eq!(split(-1.0, cos).len(), 1, "a ridge: one object's edge");
        let out = split(1.0, cos);
        assert_eq!(out.len(), 2);
        assert!(
            out.iter()
                .all(|m| m.iter().all(|&i| (i % 40 < 20) == (m[0] % 40 < 20)))
        );
    }

    #[test]
    fn a_piece_resting_on_the_other_is_not_cut_off() {
        // The two blobs and the neck of the first test, the left one a face rising from the
        // table to 10 cm (a body seen from the side); the right one either rises from the table
        // too (an object beside it: cut) or lies at 9-10 cm (on top of it: kept).
        let shape = |u: usize, v: usize| !(20..24).contains(&u) || (9..11).contains(&v);
        let (mut pts, members) = cluster(44, 20, shape);
        let flat = pts.clone();
        let sizes = |pts: &[[f32; 3]]| {
            let f = frame(pts, 44, 20);
            let out = split_clusters(
                &f,
                vec![members.clone()],
                |_, _| true,
                |_, _| true,
                no_normal,
                &settings(),
            );
            out.0.len()
        };
        for (i, p) in pts.iter_mut().enumerate() {
            let v = (i / 44) as f32;
            p[2] = 0.1 * v / 19.0;
        }
        assert_eq!(sizes(&pts), 2, "side by side");
        for (i, p) in pts.iter_mut().enumerate() {
            if i % 44 >= 22 {
                p[2] = 0.09 + 0.01 * (i / 44) as f32 / 19.0;
            }
        }
        assert_eq!(sizes(&pts), 1, "resting on the left one");
        assert_eq!(sizes(&flat), 2, "flat: no side above the other");
    }

    /// Two chains of six patches, each patch linked to the next (weight 4) and holding 8 of its
    /// own, the chains joined end to end by one weak link: the graph the cut sees of two objects
    /// touching at a point.
    fn two_chains() -> Graph {
        let n = 12;
        let mut edges = vec![Vec::new(); n];
        for a in 0..n - 1 {
            let w = if a == 5 { 0.5 } else { 4.0 };
            edges[a].push((a + 1, w));
            edges[a + 1].push((a, w));
        }
        Graph {
            patches: vec![Vec::new(); n],
            area: vec![0.001; n],
            heights: vec![(0.0, 0.1); n],
            edges,
            inner: vec![8.0; n],
        }
    }

    /// The sweep order of `x` (by `x / sqrt(degree)`) split where it changes sign.
    fn sides(g: &Graph, x: &[f64]) -> Vec<bool> {
        let degree: Vec<f64> = (0..g.inner.len())
            .map(|a| g.inner[a] + g.edges[a].iter().map(|e| e.1).sum::<f64>())
            .collect();
        x.iter()
            .zip(&degree)
            .map(|(v, d)| v / d.sqrt() > 0.0)
            .collect()
    }

    #[test]
    fn the_exact_and_the_iterated_fiedler_vectors_part_the_same_two_chains() {
        let g = two_chains();
        let nodes: Vec<usize> = (0..12).collect();
        let sub = Subgraph::of(&g, &nodes).unwrap();
        let (dense, power) = (sub.fiedler_dense().unwrap(), sub.fiedler_power().unwrap());
        // Orthogonal to the trivial vector, unit length.
        let dot: f64 = dense.iter().zip(&sub.trivial).map(|(a, b)| a * b).sum();
        assert!(dot.abs() < 1e-9, "{dot}");
        let len: f64 = dense.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((len - 1.0).abs() < 1e-9);
        // Both put the first chain on one side and the second on the other.
        let want: Vec<bool> = (0..12).map(|a| a < 6).collect();
        let flip = |v: Vec<bool>| -> Vec<bool> { v.into_iter().map(|b| !b).collect() };
        for x in [dense, power] {
            let got = sides(&g, &x);
            assert!(got == want || flip(got.clone()) == want, "{got:?}");
        }
    }

    #[test]
    fn a_graph_in_two_pieces_is_told_apart_by_the_dense_vector() {
        // The weak link cut: eigenvalue 1 twice, the trivial vector and the pieces' indicator.
        let mut g = two_chains();
        g.edges[5].retain(|e| e.0 != 6);
        g.edges[6].retain(|e| e.0 != 5);
        let nodes: Vec<usize> = (0..12).collect();
        let x = Subgraph::of(&g, &nodes).unwrap().fiedler_dense().unwrap();
        let got = sides(&g, &x);
        assert!(got[..6].iter().all(|&b| b == got[0]) && got[6..].iter().all(|&b| b != got[0]));
    }

    #[test]
    fn the_largest_eigenvalue_by_bisection_is_nalgebras() {
        // Tridiagonal matrices of 1 to 40 rows from a fixed sequence, zeros in the off
        // diagonal included (a matrix in blocks).
        let mut x = 0.3f64;
        let mut next = || {
            x = (x * 3.7 + 0.11).fract();
            2.0 * x - 1.0
        };
        for m in 1..=40 {
            let diagonal: Vec<f64> = (0..m).map(|_| next()).collect();
            let off: Vec<f64> = (1..m)
                .map(|k| if k % 7 == 0 { 0.0 } else { next() })
                .collect();
            let t = DMatrix::from_fn(m, m, |i, j| match i.abs_diff(j) {
                0 => diagonal[i],
                1 => off[i.min(j)],
                _ => 0.0,
            });
            let want = t.symmetric_eigenvalues().max();
            let got = largest_eigenvalue(&diagonal, &off);
            assert!((got - want).abs() < 1e-12, "{m} rows: {got} against {want}");
        }
    }
}
