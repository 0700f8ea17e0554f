//! The clutter benchmark's scoring (issue 12), shared by `tests/perception_sim.rs` and the
//! sweep that chose the perception defaults (`examples/perception_sweep.rs`).
//!
//! Ground truth comes from the simulator, never from the pipeline: which object every pixel sees
//! (a noise-free ray cast from the true camera), each object's visible pixels above the height
//! cut, and the gap between every two objects' real shapes at their trial poses. A frame is
//! scored against the pipeline's labels:
//!
//! - an object is **found** when one cluster holds most (more than half) of its visible pixels
//!   and no other object contributes more than 10 % of that cluster (issue 12's definition);
//! - otherwise it is **merged** (the cluster holding most of it, or the largest part of it, has
//!   another object's share above 10 %), **split** (its pixels spread over several clusters,
//!   none holding most), or **missed** (no cluster holds even 20 of its pixels);
//! - a **merged pair** is two objects that each give more than 10 % of one cluster, counted by
//!   the gap between their real shapes;
//! - a **touching pair** (shapes under 1 mm apart) is split when both are found, each in a
//!   cluster of its own;
//! - an object is **in pieces** when it is the largest part of more than one cluster, each
//!   holding at least 20 of its visible pixels: it is then more than one Gaussian (a teapot's
//!   spout in a cluster of its own counts; a cup's rim left in a neighbour's cluster is that
//!   cluster's impurity, scored as a merge).
//!
//! Objects with fewer than [`VISIBLE`] visible pixels are not asked for. An object that is not
//! found and has fewer resolvable pixels ([`resolvable`]) than a cluster needs is counted apart
//! as *unresolvable* and left out of the found rate: the camera does not measure it.

#![allow(dead_code)]

use std::collections::HashMap;

use nalgebra::{Isometry3, Point3, Vector3};
use rosie_drivers::RangeFrame;
use rosie_drivers::frames::FrameId;
use rosie_sim::geometry::{cast, gap, parts_aabb};
use rosie_sim::{Scene, Simulation};
use rosie_skills::perception::{LABEL_INVALID, LABEL_TABLE, Perception, PerceptionConfig};

/// Objects with at least this many visible pixels above the cut are asked for.
pub const VISIBLE: usize = 80;
/// An object's pixels count from this height (m) above the table: its lowest centimetre is
/// within the camera's ±1 cm accuracy (docs/hardware.md) of the table and cannot be asked of any
/// segmentation.
pub const CUT: f64 = 0.01;
/// A pixel is one of the object's points when its measured point lies within this distance (m)
/// of where the noise-free camera (with this unit's systematic range errors) puts it: 2.5 cm,
/// the camera's ±1 cm accuracy plus the noise of a dark surface at 1.5 m (sigma about 5 mm)
/// at three sigma. A pixel farther off is a mix of the object and what lies beside or behind
/// it, a point on no surface, which no segmentation can be asked to place.
pub const ON_SURFACE: f64 = 0.025;
/// Nearer than this (m), two objects' shapes touch.
pub const TOUCHING: f64 = 0.001;
/// Gap bins (m) of merged pairs: touching, then under 1 cm, 1-2, 2-3, 3-4 cm and beyond.
pub const GAP_BINS: [f64; 5] = [TOUCHING, 0.01, 0.02, 0.03, 0.04];
/// The objects that must come out as one Gaussian in every frame (issue 12): those with a
/// handle, a spout or a hollow that a segmentation can cut off.
pub const ONE_GAUSSIAN: [&str; 4] = [
    "white_porcelain_cup",
    "blue_porcelain_cup",
    "green_teapot",
    "paper_towel",
];

/// One rendered frame and its ground truth.
pub struct Rendered {
    /// What the camera gave.
    pub frame: RangeFrame,
    /// The camera's optical frame in the robot base, as the robot believes it.
    pub camera: Isometry3<f64>,
    /// The truth.
    pub truth: Truth,
}

/// Ground truth of one frame.
pub struct Truth {
    /// Per pixel the object seen (or -1).
    pub id: Vec<i32>,
    /// Noise-free hit point of every pixel with the unit's range errors, as the robot places it
    /// (robot base; NaN where nothing is hit).
    pub clean: Vec<Vector3<f64>>,
    /// Per object: its noise-free visible points above the cut (world frame).
    pub points: HashMap<i32, Vec<Vector3<f64>>>,
    /// Per object: its visible pixels: above [`CUT`], with a return in the frame within
    /// [`ON_SURFACE`] of the object's surface.
    pub visible: HashMap<i32, Vec<u32>>,
    /// Per object: its resolvable pixels (see [`resolvable`]).
    pub resolvable: HashMap<i32, usize>,
    /// Object names.
    pub names: Vec<String>,
    /// Library names (the name without a repeat's `_N`).
    pub kinds: Vec<String>,
    /// Per object: the centre of its parts' bounding box (world) and that box's half-diagonal.
    pub centres: Vec<(Vector3<f64>, f64)>,
    /// Gap (m) between the real shapes of every two objects, `gaps[a][b]`.
    pub gaps: Vec<Vec<f64>>,
    /// Distance (m) from the camera to each object's centre.
    pub distances: Vec<f64>,
    /// The true camera in the world and the believed one in the base.
    pub true_cam_in_world: Isometry3<f64>,
    /// The camera pose the robot believes.
    pub believed_cam_in_base: Isometry3<f64>,
}

impl Truth {
    /// How far the mount's calibration error moves world point `q` in the robot's view.
    pub fn mount_shift(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let in_camera = self.true_cam_in_world.inverse() * Point3::from(*q);
        (self.believed_cam_in_base * in_camera).coords - q
    }
}

/// Renders seed `seed`'s trial of `scene` and its truth.
pub fn render(scene: &Scene, seed: u64) -> Rendered {
    let sim = Simulation::new(scene, seed);
    let placed = sim.trial().apply(scene);
    let mut w = sim.world();
    let frame = w.capture();
    let camera = w
        .believed_frames()
        .frame_in(FrameId::Camera, FrameId::RobotBase)
        .expect("camera frame");
    let targets = w.targets();
    let pose = w.true_camera_in_world();
    let intr = w.camera.intrinsics.clone();
    let origin = Point3::from(pose.translation.vector.cast::<f32>());
    let bias = w.camera.range_bias;
    let cut = w.table.height + CUT;
    let n = frame.points.len();
    let mut id = vec![-1; n];
    let mut clean = vec![Vector3::repeat(f64::NAN); n];
    let mut points: HashMap<i32, Vec<Vector3<f64>>> = HashMap::new();
    let mut visible: HashMap<i32, Vec<u32>> = HashMap::new();
    let mut above = vec![false; n];
    for v in 0..intr.height {
        for u in 0..intr.width {
            let i = v * intr.width + u;
            let dir = (pose.rotation * intr.ray(u, v)).cast::<f32>();
            if let Some(hit) = cast(&targets, &origin, &dir, intr.max_range as f32) {
                let t = targets[hit.target].id;
                let r = hit.range as f64;
                let cos = hit.normal.dot(&dir).abs() as f64;
                let a = targets[hit.target].reflectivity as f64 * cos / (r * r);
                let measured = r + bias + w.camera.systematic_error(r, a);
                let local = intr.ray(u, v) * measured;
                clean[i] = (camera * Point3::from(local)).coords;
                if t >= 0 {
                    id[i] = t;
                    let p = (origin.coords + dir * hit.range).cast::<f64>();
                    if p.z > cut {
                        points.entry(t).or_default().push(p);
                        above[i] = true;
                        let m = frame.points[i];
                        let on_object = m[2].is_finite() && {
                            let q = camera * Point3::new(m[0] as f64, m[1] as f64, m[2] as f64);
                            (q.coords - clean[i]).norm() < ON_SURFACE
                        };
                        if on_object {
                            visible.entry(t).or_default().push(i as u32);
                        }
                    }
                }
            }
        }
    }
    let reach = w.camera.footprint_px.div_ceil(2) as usize + 1;
    let resolvable = resolvable(&frame, &id, &above, reach);
    let names: Vec<String> = w.bodies.iter().map(|b| b.name.clone()).collect();
    let kinds = names
        .iter()
        .map(|n| match n.rsplit_once('_') {
            Some((stem, k)) if k.chars().all(|c| c.is_ascii_digit()) => stem.to_string(),
            _ => n.clone(),
        })
        .collect();
    let centres: Vec<(Vector3<f64>, f64)> = w
        .bodies
        .iter()
        .map(|b| {
            let (lo, hi) = parts_aabb(&b.parts, &b.pose);
            ((lo + hi) * 0.5, (hi - lo).norm() * 0.5)
        })
        .collect();
    let gaps = placed
        .bodies
        .iter()
        .map(|a| placed.bodies.iter().map(|b| gap(a, b)).collect())
        .collect();
    let distances = centres
        .iter()
        .map(|(c, _)| (c - pose.translation.vector).norm())
        .collect();
    Rendered {
        frame,
        camera,
        truth: Truth {
            id,
            clean,
            points,
            visible,
            resolvable,
            names,
            kinds,
            centres,
            gaps,
            distances,
            true_cam_in_world: pose,
            believed_cam_in_base: camera,
        },
    }
}

/// Per object, its *resolvable* pixels: those above the height cut that return a range and
/// whose every neighbour within `reach` pixels sees the same object in the noise-free cast.
///
/// Why: the camera does not measure a pixel from its central ray. Its range is the phasor sum
/// over its footprint (`CameraModel::footprint_px` pitches, lens blur included), and its
/// confidence is computed from the local variation of the ranges of its neighbours. So a
/// pixel's range and confidence are the object's own only when the pixels within the
/// footprint's reach plus one all see it: 5 x 5 pixels with the default footprint. An object
/// seen only as a strip a few pixels wide, or as slivers around a nearer object, has none or a
/// handful of resolvable pixels: the camera shows where it is, not its surface.
pub fn resolvable(
    frame: &RangeFrame,
    id: &[i32],
    above: &[bool],
    reach: usize,
) -> HashMap<i32, usize> {
    let (w, h) = (frame.width, frame.height);
    let r = reach as isize;
    let mut out: HashMap<i32, usize> = HashMap::new();
    for v in 0..h {
        for u in 0..w {
            let i = v * w + u;
            let t = id[i];
            if t < 0 || !above[i] || !frame.points[i][2].is_finite() {
                continue;
            }
            let alone = (-r..=r).all(|dv| {
                (-r..=r).all(|du| {
                    let (uu, vv) = (u as isize + du, v as isize + dv);
                    uu >= 0
                        && vv >= 0
                        && (uu as usize) < w
                        && (vv as usize) < h
                        && id[vv as usize * w + uu as usize] == t
                })
            });
            if alone {
                *out.entry(t).or_default() += 1;
            }
        }
    }
    out
}

/// What became of one object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fate {
    /// One cluster holds most of it, nearly alone.
    Found(usize),
    /// Its cluster holds another object's pixels beyond 10 %.
    Merged,
    /// Spread over clusters, none holding most.
    Split,
    /// In no cluster.
    Missed,
    /// Not found, and the camera resolves too little of it to be asked.
    Unresolvable,
}

/// Scores over many frames.
#[derive(Default, Debug, Clone)]
pub struct Score {
    /// Frames scored.
    pub frames: usize,
    /// Frames with every object found and no spurious cluster.
    pub frames_exact: usize,
    /// Objects asked for (visible, resolvable or found).
    pub asked: usize,
    /// Found.
    pub found: usize,
    /// Merged with another.
    pub merged: usize,
    /// Split.
    pub split: usize,
    /// Missed.
    pub missed: usize,
    /// Unresolvable and not found (left out of `asked`).
    pub unresolvable: usize,
    /// Clusters whose majority is no object (the table, the robot, nothing).
    pub spurious: usize,
    /// Merged pairs per gap bin ([`GAP_BINS`]; the last bin is 4 cm and more).
    pub merges: [usize; 6],
    /// Pairs of asked objects per gap bin.
    pub pairs: [usize; 6],
    /// Touching pairs (both asked) ...
    pub touching_pairs: usize,
    /// ... of which split: both found, in clusters of their own.
    pub touching_split: usize,
    /// Per [`ONE_GAUSSIAN`] kind: frames seen, frames with more than one cluster of it.
    pub one_gaussian: HashMap<String, (usize, usize)>,
    /// Objects not found, per library kind.
    pub failures_by_kind: HashMap<String, usize>,
    /// Camera-to-object distances of the asked objects (m).
    pub distances: Vec<f64>,
    /// Error of a found object's mean against its visible surface's centroid (m).
    pub errors: Vec<f64>,
    /// The same with the mount error's known share taken out.
    pub own_errors: Vec<f64>,
    /// What the mount error alone moves the visible centroid by (m).
    pub mount_shifts: Vec<f64>,
    /// Error of a found object's mean against its true centre (m), and its horizontal part.
    pub centre_errors: Vec<f64>,
    /// Horizontal part of `centre_errors`.
    pub centre_xy_errors: Vec<f64>,
    /// Found objects whose mean lies outside the object's bounding sphere (grown by the
    /// mount's shift).
    pub outside_bound: usize,
    /// Error against the noise-free centroid of the cluster's own pixels.
    pub noise_errors: Vec<f64>,
    /// Debug lines for failures (printed with `PERCEPTION_DEBUG`).
    pub notes: Vec<String>,
}

fn bin(g: f64) -> usize {
    GAP_BINS
        .iter()
        .position(|b| g < *b)
        .unwrap_or(GAP_BINS.len())
}

impl Score {
    /// Adds another score's counts.
    pub fn add(&mut self, o: &Score) {
        self.frames += o.frames;
        self.frames_exact += o.frames_exact;
        self.asked += o.asked;
        self.found += o.found;
        self.merged += o.merged;
        self.split += o.split;
        self.missed += o.missed;
        self.unresolvable += o.unresolvable;
        self.spurious += o.spurious;
        for k in 0..6 {
            self.merges[k] += o.merges[k];
            self.pairs[k] += o.pairs[k];
        }
        self.touching_pairs += o.touching_pairs;
        self.touching_split += o.touching_split;
        for (k, (a, b)) in &o.one_gaussian {
            let e = self.one_gaussian.entry(k.clone()).or_default();
            e.0 += a;
            e.1 += b;
        }
        for (k, n) in &o.failures_by_kind {
            *self.failures_by_kind.entry(k.clone()).or_default() += n;
        }
        self.distances.extend(&o.distances);
        self.errors.extend(&o.errors);
        self.own_errors.extend(&o.own_errors);
        self.mount_shifts.extend(&o.mount_shifts);
        self.centre_errors.extend(&o.centre_errors);
        self.centre_xy_errors.extend(&o.centre_xy_errors);
        self.outside_bound += o.outside_bound;
        self.noise_errors.extend(&o.noise_errors);
        self.notes.extend(o.notes.iter().cloned());
    }

    /// Found share of the asked objects.
    pub fn found_rate(&self) -> f64 {
        self.found as f64 / self.asked.max(1) as f64
    }

    /// Merged pairs at 1 cm or more.
    pub fn merges_from_1cm(&self) -> usize {
        self.merges[2..].iter().sum()
    }

    /// Scores one perception of a rendered frame.
    pub fn frame(&mut self, r: &Rendered, out: &Perception, seed: u64) {
        let truth = &r.truth;
        self.frames += 1;
        let k_count = out.objects.len();
        // Per cluster, its pixels per object.
        let mut share: Vec<HashMap<i32, usize>> = vec![HashMap::new(); k_count];
        let mut size = vec![0usize; k_count];
        for (i, l) in out.labels.iter().enumerate() {
            let l = *l as usize;
            if l < k_count {
                size[l] += 1;
                *share[l].entry(truth.id[i]).or_default() += 1;
            }
        }
        // Issue 12: "no other object contributes more than 10 % of that cluster": other objects,
        // not the table or the background a cluster's edge pixels may see.
        let impure = |k: usize, me: i32| {
            share[k]
                .iter()
                .any(|(id, c)| *id >= 0 && *id != me && *c as f64 > 0.1 * size[k] as f64)
        };
        let mut exact = true;
        let mut fates: HashMap<i32, Fate> = HashMap::new();
        let mut ids: Vec<i32> = truth.visible.keys().copied().collect();
        ids.sort();
        for &id in &ids {
            let vis = &truth.visible[&id];
            if vis.len() < VISIBLE {
                continue;
            }
            // Its pixels per cluster.
            let mut held: HashMap<usize, usize> = HashMap::new();
            let mut dropped = [0usize; 3];
            for &i in vis {
                let l = out.labels[i as usize];
                if (l as usize) < k_count {
                    *held.entry(l as usize).or_default() += 1;
                } else if l == LABEL_INVALID {
                    dropped[0] += 1;
                } else if l == LABEL_TABLE {
                    dropped[1] += 1;
                } else {
                    dropped[2] += 1;
                }
            }
            let best = held.iter().max_by_key(|(k, c)| (**c, usize::MAX - **k));
            // Its Gaussians: the clusters it is the largest part of, holding at least 20 of its
            // visible pixels (a spout or a handle in a cluster of its own is one; a rim left in
            // a neighbour's cluster is that cluster's impurity, scored as a merge above).
            let pieces = held
                .iter()
                .filter(|(k, c)| {
                    **c >= 20
                        && share[**k]
                            .iter()
                            .filter(|(other, _)| **other >= 0)
                            .max_by_key(|(other, n)| (**n, -**other))
                            .is_some_and(|(other, _)| *other == id)
                })
                .count();
            let kind = &truth.kinds[id as usize];
            if let Some(e) = ONE_GAUSSIAN
                .contains(&kind.as_str())
                .then(|| self.one_gaussian.entry(kind.clone()).or_default())
            {
                e.0 += 1;
                if pieces > 1 {
                    e.1 += 1;
                    self.notes.push(format!(
                        "seed {seed}: {} ({} visible px, {:.2} m away) in {pieces} pieces: {held:?}",
                        truth.names[id as usize],
                        vis.len(),
                        truth.distances[id as usize],
                    ));
                }
            }
            let fate = match best {
                Some((k, c)) if 2 * c > vis.len() && !impure(*k, id) => Fate::Found(*k),
                Some((k, c)) if *c >= 20 && impure(*k, id) => Fate::Merged,
                Some((_, c)) if *c >= 20 => Fate::Split,
                _ => Fate::Missed,
            };
            let fate = match fate {
                Fate::Found(_) => fate,
                _ if truth.resolvable.get(&id).copied().unwrap_or(0)
                    < PerceptionConfig::default().min_cluster_size =>
                {
                    Fate::Unresolvable
                }
                _ => fate,
            };
            fates.insert(id, fate);
            if fate != Fate::Unresolvable {
                self.asked += 1;
                self.distances.push(truth.distances[id as usize]);
            }
            match fate {
                Fate::Found(k) => {
                    self.found += 1;
                    self.errors_of(r, out, id, k);
                }
                Fate::Merged => self.merged += 1,
                Fate::Split => self.split += 1,
                Fate::Missed => self.missed += 1,
                Fate::Unresolvable => self.unresolvable += 1,
            }
            if !matches!(fate, Fate::Found(_) | Fate::Unresolvable) {
                exact = false;
                *self.failures_by_kind.entry(kind.clone()).or_default() += 1;
                let composition: Vec<(String, usize)> = best
                    .map(|(k, _)| {
                        let mut v: Vec<(String, usize)> = share[*k]
                            .iter()
                            .map(|(id, c)| {
                                let name = if *id >= 0 {
                                    truth.names[*id as usize].clone()
                                } else {
                                    "background".into()
                                };
                                (name, *c)
                            })
                            .collect();
                        v.sort_by_key(|x| std::cmp::Reverse(x.1));
                        v
                    })
                    .unwrap_or_default();
                self.notes.push(format!(
                    "seed {seed}: {} ({} visible px, {:.2} m away) {fate:?}: composition {composition:?}; per cluster {:?}, invalid/table/none {dropped:?}",
                    truth.names[id as usize],
                    vis.len(),
                    truth.distances[id as usize],
                    held
                ));
            }
        }
        let spurious_before = self.spurious;
        self.spurious += share
            .iter()
            .zip(&size)
            .filter(|(s, n)| {
                s.iter()
                    .filter(|(id, _)| **id >= 0)
                    .map(|(_, c)| *c)
                    .sum::<usize>()
                    * 2
                    <= **n
            })
            .count();
        // Pairs of asked objects, and the merged ones. A cluster to which k objects each give
        // more than 10 % merged k - 1 pairs: the links of the minimum spanning tree of their
        // gaps (a chain cup - box - cup merges two close pairs, not the far cup pair).
        let asked: Vec<i32> = ids
            .iter()
            .copied()
            .filter(|id| matches!(fates.get(id), Some(f) if *f != Fate::Unresolvable))
            .collect();
        for k in 0..k_count {
            let t = 0.1 * size[k] as f64;
            let members: Vec<i32> = asked
                .iter()
                .copied()
                .filter(|x| share[k].get(x).is_some_and(|c| *c as f64 > t))
                .collect();
            let mut inside = vec![false; members.len()];
            if let Some(first) = inside.first_mut() {
                *first = true;
            }
            for _ in 1..members.len() {
                let mut best = (f64::INFINITY, 0, 0);
                for a in (0..members.len()).filter(|&a| inside[a]) {
                    for b in (0..members.len()).filter(|&b| !inside[b]) {
                        let g = truth.gaps[members[a] as usize][members[b] as usize];
                        if g < best.0 {
                            best = (g, a, b);
                        }
                    }
                }
                inside[best.2] = true;
                let (x, y) = (members[best.1], members[best.2]);
                self.merges[bin(best.0)] += 1;
                exact = false;
                self.notes.push(format!(
                    "seed {seed}: merged {} and {} ({:.1} mm apart)",
                    truth.names[x as usize],
                    truth.names[y as usize],
                    best.0 * 1000.0
                ));
            }
        }
        for (a, &x) in asked.iter().enumerate() {
            for &y in &asked[a + 1..] {
                let g = truth.gaps[x as usize][y as usize];
                self.pairs[bin(g)] += 1;
                if g < TOUCHING {
                    // Split: both found, each in a cluster of its own.
                    self.touching_pairs += 1;
                    let split = matches!(
                        (fates.get(&x), fates.get(&y)),
                        (Some(Fate::Found(a)), Some(Fate::Found(b))) if a != b
                    );
                    self.touching_split += usize::from(split);
                }
            }
        }
        exact &= self.spurious == spurious_before;
        self.frames_exact += usize::from(exact);
    }

    fn errors_of(&mut self, r: &Rendered, out: &Perception, id: i32, k: usize) {
        let truth = &r.truth;
        let g = &out.objects[k];
        let gt = &truth.points[&id];
        let c = gt.iter().sum::<Vector3<f64>>() / gt.len() as f64;
        self.errors.push((g.mean - c).norm());
        let shift = truth.mount_shift(&c);
        self.mount_shifts.push(shift.norm());
        self.own_errors.push((g.mean - (c + shift)).norm());
        let (centre, radius) = truth.centres[id as usize];
        let d = g.mean - centre;
        self.centre_errors.push(d.norm());
        self.centre_xy_errors.push(d.xy().norm());
        if d.norm() > radius + shift.norm() {
            self.outside_bound += 1;
        }
        let own: Vec<Vector3<f64>> = (0..out.labels.len())
            .filter(|&i| out.labels[i] == k as u32)
            .map(|i| truth.clean[i])
            .filter(|p| p.x.is_finite())
            .collect();
        if !own.is_empty() {
            let c_own = own.iter().sum::<Vector3<f64>>() / own.len() as f64;
            self.noise_errors.push((g.mean - c_own).norm());
        }
    }

    /// A one-paragraph report.
    pub fn report(&self, name: &str) -> String {
        let q = |v: &[f64], f: f64| {
            if v.is_empty() {
                return f64::NAN;
            }
            let mut v = v.to_vec();
            v.sort_by(f64::total_cmp);
            v[((v.len() - 1) as f64 * f) as usize]
        };
        let mut one: Vec<String> = self
            .one_gaussian
            .iter()
            .map(|(k, (n, s))| format!("{k} {s} split of {n}"))
            .collect();
        one.sort();
        let mut kinds: Vec<String> = self
            .failures_by_kind
            .iter()
            .map(|(k, n)| format!("{k} {n}"))
            .collect();
        kinds.sort();
        format!(
            "{name}: {} frames ({} exact), camera {:.2}-{:.2} m from the objects; found {} of {} ({:.1} %), merged {}, split {}, missed {}, unresolvable {} (not asked), spurious clusters {}; \
             merged pairs by gap touching {} / <1cm {} / 1-2cm {} / 2-3cm {} / 3-4cm {} / >=4cm {} (of {:?} pairs); touching pairs split {} of {}; \
             one Gaussian: {}; not found by kind: {}; \
             mean vs visible surface median {:.1} mm p95 {:.1}; own (mount share out) median {:.1} p95 {:.1}; mount share median {:.1}; vs true centre median {:.1} p95 {:.1} (horizontal median {:.1}); outside bound {}; noise-only median {:.1} max {:.1}",
            self.frames,
            self.frames_exact,
            q(&self.distances, 0.0),
            q(&self.distances, 1.0),
            self.found,
            self.asked,
            100.0 * self.found_rate(),
            self.merged,
            self.split,
            self.missed,
            self.unresolvable,
            self.spurious,
            self.merges[0],
            self.merges[1],
            self.merges[2],
            self.merges[3],
            self.merges[4],
            self.merges[5],
            self.pairs,
            self.touching_split,
            self.touching_pairs,
            one.join(", "),
            kinds.join(", "),
            q(&self.errors, 0.5) * 1e3,
            q(&self.errors, 0.95) * 1e3,
            q(&self.own_errors, 0.5) * 1e3,
            q(&self.own_errors, 0.95) * 1e3,
            q(&self.mount_shifts, 0.5) * 1e3,
            q(&self.centre_errors, 0.5) * 1e3,
            q(&self.centre_errors, 0.95) * 1e3,
            q(&self.centre_xy_errors, 0.5) * 1e3,
            self.outside_bound,
            q(&self.noise_errors, 0.5) * 1e3,
            q(&self.noise_errors, 1.0) * 1e3,
        )
    }
}

/// The benchmark's scene kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Six objects at least 4 cm apart.
    Spread,
    /// Objects 1-4 cm from a neighbour (before the trial's variation).
    Clutter(usize),
    /// Three touching pairs, the pairs 1-4 cm apart.
    Touching,
}

impl Kind {
    /// Name for reports.
    pub fn name(self) -> String {
        match self {
            Kind::Spread => "spread, 6 objects".into(),
            Kind::Clutter(n) => format!("clutter 1-4 cm, {n} objects"),
            Kind::Touching => "3 touching pairs in clutter".into(),
        }
    }
}

/// The benchmark's table and region for the objects' centres, and the head's tilt: a table
/// 1.1 m deep whose objects stand 0.55 to 1.35 m in front of the robot, seen with the head
/// tilted 0.75 rad (its view then spans 0.5 to 1.5 m in front at the objects' height), so the
/// camera sees them from about 0.8 to 1.5 m (issue 12).
///
/// The trial's variation is on (the camera mount's error, the object properties) except the
/// object poses: the generator already draws every object's position and yaw from the scene's
/// seed, and the trial's jitter on top (2 cm, any yaw) would move cluttered objects out of the
/// 1-4 cm gaps (or the contact) that define the scene kind.
pub const LAYOUT: &str = "table: { center: [0.95, 0.0], size: [1.1, 1.2], height: 0.75 }\n\
                          robot: { tilt: 0.75 }\n\
                          variation: { position_radius: 0.0, yaw_deg: 0.0 }\n";
/// The region (m, world) of the objects' centres.
pub const REGION: &str = "[0.55, -0.4, 1.35, 0.4]";

/// The first `n` generated scenes of `kind` (from seed `first`), each with its seed.
pub fn scenes(kind: Kind, first: u64, n: usize) -> Vec<(u64, Scene)> {
    let (count, layout) = match kind {
        Kind::Spread => (6, "clutter: false"),
        Kind::Clutter(c) => (c, "clutter: true"),
        Kind::Touching => (6, "clutter: true, touching: true"),
    };
    (first..first + 10 * n as u64)
        .filter_map(|seed| {
            let yaml = format!(
                "{LAYOUT}generate: {{ count: {count}, seed: {seed}, {layout}, region: {REGION} }}\n"
            );
            Scene::from_yaml(&yaml, "bench.yaml")
                .ok()
                .map(|s| (seed, s))
        })
        .take(n)
        .collect()
}
