//! Surface regions joined into objects, by what their shared boundary looks like.
//!
//! The surface test between two pixels (`surfaces.rs`) is made on normals of 3 x 3 pixels, and
//! at the SR4000's noise (4 mm on a bright face at 1.3 m, near a centimetre on a dark one at
//! 1.4 m, against pixels 5-6 mm apart) such a normal is off by tens of degrees: the test cuts an
//! object's faces into pieces wherever the noise makes a pair look like a crease. The pieces are
//! joined here, on evidence a single pixel cannot give: planes fitted to each side of the
//! boundary where the two regions meet (the pixels within a few pixels of it, tens of them),
//! compared as LCCP compares two supervoxels. Four rules, in this order:
//!
//! 1. **Noise:** a region of fewer than `tiny` pixels carries no evidence of its own; it joins
//!    the neighbour it shares the most links with.
//! 2. **One surface:** two neighbours join when their boundary planes meet without a depth step
//!    (each side's boundary pixels within `step` of the other's plane, along their rays, at the
//!    median) and the planes are smooth (normals within `crease`) or convex (they turn away from
//!    each other: an edge of one object). A concave crease between two planes is where two
//!    touching objects meet, and stays; so does a step, one object seen in front of another.
//! 3. **Appendage:** a region that shows the camera less than `appendage_area` (the area it
//!    covers across the rays) joins the neighbour it shares the most links with, when their
//!    boundary has no depth step: a handle or a spout meets its body at a concave crease but on
//!    its surface. This is issue 12's rule: keep small appendages with the region they touch,
//!    and split only where both sides are object-sized.
//! 4. **Footprint:** a region whose centroid, projected on the table, lies inside the projected
//!    hull of a neighbour joins it: it stands on top of that neighbour, as a lid on a teapot.
//!    Two objects side by side on the table each stand on their own footprint.
//!
//! Neighbours are regions with a *loose* link between them: two pixels within the clustering
//! tolerance and window, not across the viewing ray (the euclidean link of `clusters.rs`). A gap
//! to the table is no link, so an object standing apart is never joined to another.

use std::collections::HashMap;

use nalgebra::Vector3;

use super::local_plane::Plane;
use super::outline::Outline;
use super::plane::TablePlane;

/// How [`join_regions`] decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionSettings {
    /// Half-width of the window of a loose link (pixels).
    pub radius: usize,
    /// Largest step of a loose link (m).
    pub tolerance: f64,
    /// Loose links do not run within this angle (rad) of the viewing ray.
    pub min_angle: f64,
    /// The camera's centre, in the points' frame.
    pub viewpoint: [f32; 3],
    /// Angular pitch of the pixels (rad): a pixel at range r covers (r x pitch)^2.
    pub pitch: f64,
    /// Regions of fewer pixels join their best-linked neighbour (rule 1).
    pub tiny: usize,
    /// Largest median distance (m) of one side's boundary pixels from the other's plane.
    pub step: f64,
    /// Largest angle (rad) between the boundary planes of two regions joined at a concave
    /// boundary.
    pub crease: f64,
    /// Largest visible area (m^2) of an appendage (rule 3).
    pub appendage_area: f64,
    /// Half-width (pixels) of the band along a boundary each side's plane is fitted to.
    pub band: usize,
}

/// How many regions each rule joined.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Joins {
    /// Rule 1, noise.
    pub tiny: usize,
    /// Rule 2, one surface.
    pub surface: usize,
    /// Rule 3, appendages.
    pub appendage: usize,
    /// Rule 4, footprints.
    pub footprint: usize,
}

impl Joins {
    /// All joins.
    pub fn total(&self) -> usize {
        self.tiny + self.surface + self.appendage + self.footprint
    }
}

/// Union-find over region indices, joined into the larger.
struct Union {
    parent: Vec<usize>,
    size: Vec<usize>,
    /// Visible area (m^2) of each root's set.
    area: Vec<f64>,
}

impl Union {
    fn root(&mut self, mut a: usize) -> usize {
        while self.parent[a] != a {
            self.parent[a] = self.parent[self.parent[a]];
            a = self.parent[a];
        }
        a
    }

    /// Joins the sets of `a` and `b`; false if they were one.
    fn join(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.root(a), self.root(b));
        if ra == rb {
            return false;
        }
        let (big, small) = if self.size[ra] >= self.size[rb] {
            (ra, rb)
        } else {
            (rb, ra)
        };
        self.parent[small] = big;
        self.size[big] += self.size[small];
        self.area[big] += self.area[small];
        true
    }
}

/// The state of the joining: regions, the pixel links between them, and the union.
struct Graph<'a> {
    points: &'a [[f32; 3]],
    regions: &'a [Vec<u32>],
    width: usize,
    height: usize,
    s: &'a RegionSettings,
    viewpoint: Vector3<f64>,
    /// Every loose link between two regions: (region a, region b, pixel in a, pixel in b).
    links: Vec<(u32, u32, u32, u32)>,
    union: Union,
    /// Per pixel its region's root (`u32::MAX` outside every region), refreshed by `relabel`.
    label: Vec<u32>,
}

impl Graph<'_> {
    fn at(&self, i: u32) -> Vector3<f64> {
        let p = self.points[i as usize];
        Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    }

    fn relabel(&mut self) {
        for k in 0..self.regions.len() {
            let r = self.union.root(k) as u32;
            for &i in &self.regions[k] {
                self.label[i as usize] = r;
            }
        }
    }

    /// The links between current roots, grouped: `(root a, root b) -> [(pixel in a, pixel in
    /// b)]` with `a < b`.
    fn root_links(&mut self) -> Vec<((usize, usize), Vec<(u32, u32)>)> {
        let mut by: HashMap<(usize, usize), Vec<(u32, u32)>> = HashMap::new();
        for k in 0..self.links.len() {
            let (a, b, i, j) = self.links[k];
            let (ra, rb) = (self.union.root(a as usize), self.union.root(b as usize));
            if ra == rb {
                continue;
            }
            if ra < rb {
                by.entry((ra, rb)).or_default().push((i, j));
            } else {
                by.entry((rb, ra)).or_default().push((j, i));
            }
        }
        let mut out: Vec<_> = by.into_iter().collect();
        out.sort_unstable_by_key(|(k, _)| *k);
        out
    }

    /// The plane of root `r`'s pixels within the band of the boundary pixels `ends`.
    fn band_plane(&self, r: usize, ends: &[u32], stamp: &mut [u32], mark: u32) -> Option<Plane> {
        let b = self.s.band as isize;
        let mut pts = Vec::new();
        // At most 48 boundary pixels, spread along the boundary, bound the cost.
        let step = ends.len().div_ceil(48).max(1);
        for &e in ends.iter().step_by(step) {
            let (u, v) = ((e as usize % self.width) as isize, (e as usize / self.width) as isize);
            for dv in -b..=b {
                for du in -b..=b {
                    let (uu, vv) = (u + du, v + dv);
                    if uu < 0 || vv < 0 || uu >= self.width as isize || vv >= self.height as isize
                    {
                        continue;
                    }
                    let j = vv as usize * self.width + uu as usize;
                    if self.label[j] == r as u32 && stamp[j] != mark {
                        stamp[j] = mark;
                        pts.push(self.at(j as u32));
                    }
                }
            }
        }
        Plane::fit(&pts).map(|p| p.facing(&self.viewpoint))
    }

    /// Median over `ends` of how far each pixel lies from `plane` along its ray (m); `None`
    /// when the plane is seen too near grazing from all of them.
    fn median_step(&self, plane: &Plane, ends: &[u32]) -> Option<f64> {
        let mut d: Vec<f64> = ends
            .iter()
            .filter_map(|&i| {
                let p = self.at(i) - self.viewpoint;
                let r = p.norm();
                plane
                    .range(&self.viewpoint, &(p / r))
                    .map(|t| (t - r).abs())
            })
            .collect();
        if d.is_empty() {
            return None;
        }
        let mid = d.len() / 2;
        Some(*d.select_nth_unstable_by(mid, f64::total_cmp).1)
    }

    /// The boundary between roots `a` and `b` through `pairs`: (no step, smooth or convex);
    /// `None` where a side fixes no plane.
    fn boundary(
        &self,
        a: usize,
        b: usize,
        pairs: &[(u32, u32)],
        stamp: &mut [u32],
        mark: &mut u32,
    ) -> Option<(bool, bool)> {
        let mut ea: Vec<u32> = pairs.iter().map(|p| p.0).collect();
        let mut eb: Vec<u32> = pairs.iter().map(|p| p.1).collect();
        ea.sort_unstable();
        ea.dedup();
        eb.sort_unstable();
        eb.dedup();
        *mark += 1;
        let pa = self.band_plane(a, &ea, stamp, *mark)?;
        *mark += 1;
        let pb = self.band_plane(b, &eb, stamp, *mark)?;
        let step = self
            .median_step(&pa, &eb)?
            .max(self.median_step(&pb, &ea)?);
        let flat = step < self.s.step;
        let turn = (pb.normal - pa.normal).dot(&(pb.centre - pa.centre));
        let smooth_or_convex = turn > 0.0 || pa.normal.dot(&pb.normal) > self.s.crease.cos();
        Some((flat, smooth_or_convex))
    }
}

/// Joins the `regions` (pixel indices of an organised `width` x `height` frame, robot-frame
/// `points`) that are one object (see the module docs). Returns the objects, each sorted, in
/// the order of their first pixel, and how many joins each rule made.
pub fn join_regions(
    points: &[[f32; 3]],
    regions: &[Vec<u32>],
    width: usize,
    height: usize,
    table: &TablePlane,
    s: &RegionSettings,
) -> (Vec<Vec<u32>>, Joins) {
    let n = width * height;
    let mut joins = Joins::default();
    if regions.len() < 2 || points.len() != n {
        return (regions.to_vec(), joins);
    }
    let o = s.viewpoint;
    let mut g = Graph {
        points,
        regions,
        width,
        height,
        s,
        viewpoint: Vector3::new(o[0] as f64, o[1] as f64, o[2] as f64),
        links: loose_links(points, regions, width, height, s),
        union: Union {
            parent: (0..regions.len()).collect(),
            size: regions.iter().map(Vec::len).collect(),
            area: regions
                .iter()
                .map(|m| {
                    m.iter()
                        .map(|&i| {
                            let p = points[i as usize];
                            let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) as f64
                        })
                        .sum::<f64>()
                        * s.pitch
                        * s.pitch
                })
                .collect(),
        },
        label: vec![u32::MAX; n],
    };
    // Rule 1: noise, smallest first.
    let mut order: Vec<usize> = (0..regions.len()).collect();
    order.sort_by_key(|&k| regions[k].len());
    let mut counts: HashMap<(u32, u32), u32> = HashMap::new();
    for &(a, b, _, _) in &g.links {
        *counts.entry((a, b)).or_default() += 1;
    }
    for &k in &order {
        let rk = g.union.root(k);
        if g.union.size[rk] >= s.tiny {
            continue;
        }
        let mut best: HashMap<usize, u32> = HashMap::new();
        for (&(a, b), &c) in &counts {
            let (ra, rb) = (g.union.root(a as usize), g.union.root(b as usize));
            if ra == rk && rb != rk {
                *best.entry(rb).or_default() += c;
            } else if rb == rk && ra != rk {
                *best.entry(ra).or_default() += c;
            }
        }
        if let Some((&other, _)) = best.iter().max_by_key(|(r, c)| (**c, usize::MAX - **r))
            && g.union.join(rk, other)
        {
            joins.tiny += 1;
        }
    }
    let mut stamp = vec![0u32; n];
    let mut mark = 0u32;
    // Rule 2: one surface, until nothing more joins.
    for _ in 0..8 {
        g.relabel();
        let mut joined = 0;
        let boundaries = g.root_links();
        let mut verdicts = Vec::new();
        for ((a, b), pairs) in &boundaries {
            if let Some((flat, smooth)) = g.boundary(*a, *b, pairs, &mut stamp, &mut mark) {
                verdicts.push((*a, *b, flat && smooth));
            }
        }
        for (a, b, ok) in verdicts {
            if ok && g.union.join(a, b) {
                joined += 1;
            }
        }
        joins.surface += joined;
        if joined == 0 {
            break;
        }
    }
    // Rule 3: appendages, smallest first, each into the neighbour it links most to, where
    // their boundary has no depth step.
    let mut refused = vec![false; regions.len()];
    loop {
        g.relabel();
        let boundaries = g.root_links();
        let mut best: HashMap<usize, (usize, usize)> = HashMap::new();
        for (k, ((a, b), pairs)) in boundaries.iter().enumerate() {
            for (me, other) in [(*a, *b), (*b, *a)] {
                let e = best.entry(me).or_insert((other, usize::MAX));
                if e.1 == usize::MAX || pairs.len() > boundaries[e.1].1.len() {
                    *e = (other, k);
                }
            }
        }
        let small = best
            .iter()
            .filter(|(r, _)| !refused[**r] && g.union.area[**r] < s.appendage_area)
            .min_by(|x, y| g.union.area[*x.0].total_cmp(&g.union.area[*y.0]).then(x.0.cmp(y.0)));
        let Some((&r, &(other, k))) = small else {
            break;
        };
        let ((a, b), pairs) = &boundaries[k];
        let flat = g
            .boundary(*a, *b, pairs, &mut stamp, &mut mark)
            .is_none_or(|(flat, _)| flat);
        if flat && g.union.join(r, other) {
            joins.appendage += 1;
        } else {
            refused[r] = true;
        }
    }
    // Rule 4: footprints.
    for _ in 0..4 {
        g.relabel();
        let boundaries = g.root_links();
        let mut groups: HashMap<usize, Vec<u32>> = HashMap::new();
        for (k, m) in regions.iter().enumerate() {
            groups.entry(g.union.root(k)).or_default().extend_from_slice(m);
        }
        let hull = |r: usize| Outline::from_points(table, groups[&r].iter().map(|&i| g.at(i)));
        let centroid = |r: usize| {
            let m = &groups[&r];
            m.iter().map(|&i| g.at(i)).sum::<Vector3<f64>>() / m.len() as f64
        };
        let mut stand = Vec::new();
        for ((a, b), _) in &boundaries {
            if hull(*b).contains(&centroid(*a), 0.0) || hull(*a).contains(&centroid(*b), 0.0) {
                stand.push((*a, *b));
            }
        }
        let mut joined = 0;
        for (a, b) in stand {
            if g.union.join(a, b) {
                joined += 1;
            }
        }
        joins.footprint += joined;
        if joined == 0 {
            break;
        }
    }
    let mut groups: HashMap<usize, Vec<u32>> = HashMap::new();
    for (k, m) in regions.iter().enumerate() {
        groups.entry(g.union.root(k)).or_default().extend_from_slice(m);
    }
    let mut out: Vec<Vec<u32>> = groups.into_values().collect();
    for m in &mut out {
        m.sort_unstable();
    }
    out.sort_by_key(|m| m[0]);
    (out, joins)
}

/// Every loose link between pixels of two different regions, each pixel pair once.
fn loose_links(
    points: &[[f32; 3]],
    regions: &[Vec<u32>],
    width: usize,
    height: usize,
    s: &RegionSettings,
) -> Vec<(u32, u32, u32, u32)> {
    let mut label = vec![u32::MAX; points.len()];
    for (k, members) in regions.iter().enumerate() {
        for &i in members {
            label[i as usize] = k as u32;
        }
    }
    let o = s.viewpoint;
    let tol2 = (s.tolerance * s.tolerance) as f32;
    let cos = s.min_angle.cos() as f32;
    let cos2 = cos * cos;
    let r = s.radius as isize;
    let mut links = Vec::new();
    for (k, members) in regions.iter().enumerate() {
        for &i in members {
            let i = i as usize;
            let (u, v) = ((i % width) as isize, (i / width) as isize);
            let p = points[i];
            let ray = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
            let rr = ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2];
            for dv in 0..=r {
                for du in -r..=r {
                    // Each unordered pixel pair once: the half window after `i`.
                    if dv == 0 && du <= 0 {
                        continue;
                    }
                    let (uu, vv) = (u + du, v + dv);
                    if uu < 0 || uu >= width as isize || vv >= height as isize {
                        continue;
                    }
                    let j = vv as usize * width + uu as usize;
                    let l = label[j];
                    if l == u32::MAX || l == k as u32 {
                        continue;
                    }
                    let q = points[j];
                    let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    let along = ray[0] * d[0] + ray[1] * d[1] + ray[2] * d[2];
                    if dd < tol2 && along * along <= cos2 * rr * dd {
                        links.push((k as u32, l, i as u32, j as u32));
                    }
                }
            }
        }
    }
    links
}

/// The median angle (rad) between the rays of horizontally adjacent pixels with a point, over
/// about 2,000 pairs: the camera's angular pitch, from the data (a file need not say).
pub fn angular_pitch(
    points: &[[f32; 3]],
    width: usize,
    height: usize,
    viewpoint: [f32; 3],
) -> Option<f64> {
    if width < 2 || width * height != points.len() {
        return None;
    }
    let o = Vector3::new(viewpoint[0] as f64, viewpoint[1] as f64, viewpoint[2] as f64);
    let ray = |p: [f32; 3]| {
        let d = Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) - o;
        d.try_normalize(0.0)
    };
    let step = (points.len() / 2048).max(1);
    let mut angles: Vec<f64> = (0..points.len())
        .step_by(step)
        .filter(|&i| i % width + 1 < width)
        .filter_map(|i| {
            let (a, b) = (ray(points[i])?, ray(points[i + 1])?);
            Some(a.angle(&b))
        })
        .filter(|a| a.is_finite() && *a > 0.0)
        .collect();
    if angles.is_empty() {
        return None;
    }
    let mid = angles.len() / 2;
    Some(*angles.select_nth_unstable_by(mid, f64::total_cmp).1)
}
