//! The MESA SR4000 model: every one of the 176 x 144 pixels ray-cast through parry3d into the
//! table, the floor, the objects and the robot itself (an arm in view hides what is behind it).

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::query::Ray;
use parry3d::shape::SharedShape;
use rosie_drivers::{CameraIntrinsics, RangeFrame};
use serde::{Deserialize, Serialize};

use crate::rng::SimRng;

/// The camera's error model and timing.
///
/// What makes the real camera hard, and is therefore on by default:
/// - **Range noise** from the returned amplitude `A ~ rho cos(theta) / r^2` (reflectivity,
///   incidence, range): `sigma = sigma_ref sqrt(A_ref / A)`, with `sigma_ref` = 4 mm for a bright
///   (rho 0.9), frontal surface at 1.3 m. Noise thus grows with range, darkness and grazing.
/// - **Range bias**: the datasheet's absolute accuracy is about ±10 mm, so every simulated unit
///   has its own offset, drawn once from the seed with a magnitude in `unit_range_bias` (5 to
///   10 mm by default) and a random sign, plus a small offset shared by all pixels of one frame
///   and redrawn each frame (`frame_range_bias_sigma`, 1.5 mm): averaging many pixels of one frame,
///   or many frames, does not average the error away. `range_bias` adds a fixed offset on top.
/// - **No return** beyond the unambiguous range, at incidence beyond `max_incidence_deg`, or where
///   the amplitude falls under the threshold.
/// - **Flying pixels**: where a pixel's neighbour jumps in depth, the pixel sees both surfaces
///   and reports a range in between, with some probability.
/// - Only the faces that face the camera are hit (it is a ray cast), so objects are seen from one
///   side only; the camera's pose is the *true* pose, calibration error included.
///
/// Not modelled: multipath in concave corners, scattering from bright foreground, motion blur.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraModel {
    /// Resolution, field of view and unambiguous range (default: the SR4000 at 30 MHz).
    pub intrinsics: CameraIntrinsics,
    /// Turn all noise and artefacts on (default) or off (for geometry checks).
    pub noise: bool,
    /// Range noise, 1 sigma (m), of a bright frontal surface at `reference_range`.
    pub range_sigma: f64,
    /// Range (m) of the reference surface at which `range_sigma` holds (default 1.3 m).
    pub reference_range: f64,
    /// Reflectivity of the reference surface (0-1], which with `reference_range` fixes the
    /// reference amplitude.
    pub reference_reflectivity: f64,
    /// Fixed range offset (m), on top of the unit's drawn one.
    pub range_bias: f64,
    /// Bounds `[min, max]` (m) of the magnitude of this unit's own range offset, drawn once per
    /// camera from the seed with a random sign (the datasheet's absolute accuracy is ±10 mm).
    /// `[0, 0]` for none. Part of the noise: off with `noise: false`.
    pub unit_range_bias: [f64; 2],
    /// 1 sigma (m) of a range offset common to all pixels of a frame and redrawn every frame.
    /// Part of the noise: off with `noise: false`.
    pub frame_range_bias_sigma: f64,
    /// Steepest incidence (deg from the surface normal) that still returns.
    pub max_incidence_deg: f64,
    /// Weakest return, as a fraction of the reference amplitude.
    pub min_relative_amplitude: f64,
    /// Depth jump to a neighbour (m) that makes a pixel a candidate for mixing.
    pub flying_pixel_jump: f64,
    /// Probability that such an edge pixel is a mixed ("flying") pixel.
    pub flying_pixel_probability: f64,
    /// Time from a capture request to the frame (s).
    pub frame_period: f64,
}

impl Default for CameraModel {
    fn default() -> Self {
        Self {
            intrinsics: CameraIntrinsics::sr4000(),
            noise: true,
            range_sigma: 0.004,
            reference_range: 1.3,
            reference_reflectivity: 0.9,
            range_bias: 0.0,
            unit_range_bias: [0.005, 0.010],
            frame_range_bias_sigma: 0.0015,
            max_incidence_deg: 82.0,
            min_relative_amplitude: 0.01,
            flying_pixel_jump: 0.04,
            flying_pixel_probability: 0.6,
            frame_period: 1.0 / 30.0,
        }
    }
}

/// A camera setting that cannot be used: which field and why.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidSetting {
    /// The field as a scene file spells it, e.g. `reference_reflectivity` or `intrinsics.fov_x`.
    pub field: &'static str,
    /// What the value must be, e.g. `must be in (0, 1]`.
    pub message: String,
}

impl CameraModel {
    /// Which setting is unusable, if one is. NaN and infinities fail every check.
    pub fn check(&self) -> Result<(), InvalidSetting> {
        let fail = |field: &'static str, message: &str| {
            Err(InvalidSetting {
                field,
                message: message.to_string(),
            })
        };
        let within = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
        let i = &self.intrinsics;
        if i.width == 0 || i.height == 0 || i.width > 4096 || i.height > 4096 {
            return fail("intrinsics.width/height", "must be 1..4096 pixels a side");
        }
        for (field, fov) in [("intrinsics.fov_x", i.fov_x), ("intrinsics.fov_y", i.fov_y)] {
            if !(fov.is_finite() && fov > 0.0 && fov < 3.0) {
                return fail(field, "must be in (0, 3) rad");
            }
        }
        if !(i.max_range.is_finite() && i.max_range > 0.0) {
            return fail("intrinsics.max_range", "must be a positive range (m)");
        }
        if !within(self.range_sigma, 0.0, 1.0) {
            return fail("range_sigma", "must be in 0..1 m");
        }
        if !(self.reference_range.is_finite() && self.reference_range > 0.0) {
            return fail("reference_range", "must be a positive range (m)");
        }
        // The noise model divides by the reference amplitude: zero reflectivity has none.
        if !(self.reference_reflectivity.is_finite()
            && self.reference_reflectivity > 0.0
            && self.reference_reflectivity <= 1.0)
        {
            return fail("reference_reflectivity", "must be in (0, 1]");
        }
        if !within(self.range_bias, -0.1, 0.1) {
            return fail("range_bias", "must be within ±0.1 m");
        }
        let [b0, b1] = self.unit_range_bias;
        if !(within(b0, 0.0, 0.1) && within(b1, b0, 0.1)) {
            return fail(
                "unit_range_bias",
                "must be [min, max] with 0 <= min <= max <= 0.1 m",
            );
        }
        if !within(self.frame_range_bias_sigma, 0.0, 0.1) {
            return fail("frame_range_bias_sigma", "must be in 0..0.1 m");
        }
        if !(self.max_incidence_deg.is_finite()
            && self.max_incidence_deg > 0.0
            && self.max_incidence_deg <= 90.0)
        {
            return fail("max_incidence_deg", "must be in (0, 90] degrees");
        }
        if !within(self.min_relative_amplitude, 0.0, 1.0) {
            return fail("min_relative_amplitude", "must be in 0..1");
        }
        if !(self.flying_pixel_jump.is_finite() && self.flying_pixel_jump > 0.0) {
            return fail("flying_pixel_jump", "must be a positive distance (m)");
        }
        if !within(self.flying_pixel_probability, 0.0, 1.0) {
            return fail("flying_pixel_probability", "must be in 0..1");
        }
        if !(self.frame_period.is_finite() && self.frame_period > 0.0 && self.frame_period < 10.0) {
            return fail("frame_period", "must be in (0, 10) s");
        }
        Ok(())
    }
}

/// One thing the rays can hit.
#[derive(Clone)]
pub struct Target {
    /// The collision shape, in its own frame.
    pub shape: SharedShape,
    /// The shape's pose in the world.
    pub pose: Isometry3<f32>,
    /// Centre of a sphere bounding the shape (m, world frame), for the quick reject.
    pub centre: Vector3<f32>,
    /// Radius of that bounding sphere (m).
    pub radius: f32,
    /// Diffuse reflectivity (0-1) that scales the returned amplitude; 0 for things only pictures
    /// draw.
    pub reflectivity: f32,
    /// Index of the object (or a negative tag for table, floor, robot) for pictures.
    pub id: i32,
}

/// A ray hit.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    /// Distance from the ray's origin to the hit along the unit direction (m).
    pub range: f32,
    /// Surface normal at the hit, in the world frame (unit).
    pub normal: Vector3<f32>,
    /// Index of the target hit in the slice cast against.
    pub target: usize,
}

/// The nearest hit of the ray `origin + t dir` (unit `dir`) among `targets` within `max_range`.
pub fn cast(
    targets: &[Target],
    origin: &Point3<f32>,
    dir: &Vector3<f32>,
    max_range: f32,
) -> Option<Hit> {
    cast_among(targets, 0..targets.len(), origin, dir, max_range)
}

/// [`cast`] over the targets with the given indices only.
pub fn cast_among(
    targets: &[Target],
    indices: impl IntoIterator<Item = usize>,
    origin: &Point3<f32>,
    dir: &Vector3<f32>,
    max_range: f32,
) -> Option<Hit> {
    let ray = Ray::new(*origin, *dir);
    let mut best: Option<Hit> = None;
    let mut limit = max_range;
    for i in indices {
        let t = &targets[i];
        let oc = t.centre - origin.coords;
        let along = oc.dot(dir);
        if along + t.radius < 0.0 || along - t.radius > limit {
            continue;
        }
        if oc.norm_squared() - along * along > t.radius * t.radius {
            continue;
        }
        // Long capsules (the arm's links) have loose bounding spheres: test the distance from
        // the ray to the capsule's axis before the (iterative) exact cast.
        if let Some(c) = t.shape.as_capsule() {
            let (a, b) = (t.pose * c.segment.a, t.pose * c.segment.b);
            let end = origin + dir * limit;
            if segment_distance_squared(origin, &end, &a, &b) > c.radius * c.radius {
                continue;
            }
        }
        if let Some(hit) = t.shape.cast_ray_and_get_normal(&t.pose, &ray, limit, true) {
            limit = hit.time_of_impact;
            best = Some(Hit {
                range: hit.time_of_impact,
                normal: hit.normal,
                target: i,
            });
        }
    }
    best
}

/// Squared distance between the segments `p1 q1` and `p2 q2` (Ericson, Real-Time Collision
/// Detection, 5.1.9).
fn segment_distance_squared(
    p1: &Point3<f32>,
    q1: &Point3<f32>,
    p2: &Point3<f32>,
    q2: &Point3<f32>,
) -> f32 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let eps = 1e-12;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm_squared()
}

/// Side of an image tile (pixels) for binning targets.
const TILE: usize = 8;

/// For each `TILE` x `TILE` tile of the image, the targets whose bounding sphere may project
/// into it: the 8 corners of the sphere's bounding cube, projected, bound its silhouette.
fn bin_targets(
    targets: &[Target],
    pose: &Isometry3<f64>,
    intr: &CameraIntrinsics,
) -> (usize, Vec<Vec<usize>>) {
    let (w, h) = (intr.width, intr.height);
    let (cols, rows) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let mut tiles = vec![Vec::new(); cols * rows];
    let (fx, fy) = intr.focal();
    let inv = pose.inverse().cast::<f32>();
    for (i, t) in targets.iter().enumerate() {
        let c = inv * Point3::from(t.centre);
        let r = t.radius;
        if c.z + r <= 0.0 {
            continue;
        }
        let (mut u0, mut u1, mut v0, mut v1) = (0usize, cols - 1, 0usize, rows - 1);
        if c.z - r > 1e-3 {
            let (mut umin, mut umax, mut vmin, mut vmax) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
            for k in 0..8 {
                let s = |bit: usize| if k & bit == 0 { -r } else { r };
                let (x, y, z) = (c.x + s(1), c.y + s(2), c.z + s(4));
                let u = x / z * fx as f32 + w as f32 * 0.5 - 0.5;
                let v = y / z * fy as f32 + h as f32 * 0.5 - 0.5;
                umin = umin.min(u);
                umax = umax.max(u);
                vmin = vmin.min(v);
                vmax = vmax.max(v);
            }
            if umax < -1.0 || vmax < -1.0 || umin > w as f32 || vmin > h as f32 {
                continue;
            }
            let tile = |p: f32, n: usize| ((p.max(0.0) as usize) / TILE).min(n - 1);
            (u0, u1, v0, v1) = (
                tile(umin - 1.0, cols),
                tile(umax + 1.0, cols),
                tile(vmin - 1.0, rows),
                tile(vmax + 1.0, rows),
            );
        }
        for tv in v0..=v1 {
            for tu in u0..=u1 {
                tiles[tv * cols + tu].push(i);
            }
        }
    }
    (cols, tiles)
}

impl CameraModel {
    /// The model of one physical unit: its own range offset drawn from `rng` and folded into
    /// `range_bias` (so the returned model says what this camera's offset is).
    pub(crate) fn unit(&self, rng: &mut SimRng) -> CameraModel {
        let mut unit = self.clone();
        if self.noise {
            let [lo, hi] = self.unit_range_bias;
            let magnitude = rng.range(lo, hi);
            let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            unit.range_bias += sign * magnitude;
        }
        unit.unit_range_bias = [0.0, 0.0];
        unit
    }

    fn reference_amplitude(&self) -> f64 {
        self.reference_reflectivity / (self.reference_range * self.reference_range)
    }

    /// Render one frame from the camera's true optical pose `pose` (world), drawing noise from
    /// `rng`. Amplitudes are scaled so a bright frontal surface at 1 m reads about 20000.
    pub(crate) fn render(
        &self,
        targets: &[Target],
        pose: &Isometry3<f64>,
        stamp: std::time::Duration,
        rng: &mut SimRng,
    ) -> RangeFrame {
        let intr = &self.intrinsics;
        let (w, h) = (intr.width, intr.height);
        let n = w * h;
        let origin = Point3::from(pose.translation.vector.cast::<f32>());
        let rot = pose.rotation.cast::<f32>();
        let cos_max = self.max_incidence_deg.to_radians().cos() as f32;
        let a_ref = self.reference_amplitude();
        let a_min = a_ref * self.min_relative_amplitude;
        // True range and amplitude per pixel (NaN: no return).
        let mut range = vec![f64::NAN; n];
        let mut amp = vec![0.0f64; n];
        let mut rays = Vec::with_capacity(n);
        let (fx, fy) = intr.focal();
        let (cols, tiles) = bin_targets(targets, pose, intr);
        for v in 0..h {
            for u in 0..w {
                // The same pinhole ray as `CameraIntrinsics::ray`, with the focal lengths hoisted.
                let x = (u as f64 + 0.5 - w as f64 * 0.5) / fx;
                let y = (v as f64 + 0.5 - h as f64 * 0.5) / fy;
                let local = Vector3::new(x, y, 1.0).normalize().cast::<f32>();
                rays.push(local);
                let dir = rot * local;
                let i = v * w + u;
                let candidates = tiles[(v / TILE) * cols + u / TILE].iter().copied();
                if let Some(hit) =
                    cast_among(targets, candidates, &origin, &dir, intr.max_range as f32)
                {
                    let cos = hit.normal.dot(&dir).abs();
                    let r = hit.range as f64;
                    let a = targets[hit.target].reflectivity as f64 * cos as f64 / (r * r);
                    if cos >= cos_max && a >= a_min {
                        range[i] = r;
                        amp[i] = a;
                    }
                }
            }
        }
        let mut confidence_scale = vec![1.0f64; n];
        if self.noise && self.flying_pixel_probability > 0.0 {
            let (r0, a0) = (range.clone(), amp.clone());
            for v in 0..h {
                for u in 0..w {
                    let i = v * w + u;
                    if r0[i].is_nan() {
                        continue;
                    }
                    let mut far: Option<usize> = None;
                    let mut jump = self.flying_pixel_jump;
                    let neighbours = [
                        (u > 0, i.wrapping_sub(1)),
                        (u + 1 < w, i + 1),
                        (v > 0, i.wrapping_sub(w)),
                        (v + 1 < h, i + w),
                    ];
                    for (ok, j) in neighbours {
                        if ok && !r0[j].is_nan() && (r0[j] - r0[i]).abs() > jump {
                            jump = (r0[j] - r0[i]).abs();
                            far = Some(j);
                        }
                    }
                    if let Some(j) = far
                        && rng.uniform() < self.flying_pixel_probability
                    {
                        let m = rng.range(0.15, 0.85);
                        range[i] = r0[i] + m * (r0[j] - r0[i]);
                        amp[i] = a0[i] * (1.0 - m) + a0[j] * m;
                        confidence_scale[i] = 0.4;
                    }
                }
            }
        }
        let bias = if self.noise {
            self.range_bias + self.frame_range_bias_sigma * rng.gaussian()
        } else {
            self.range_bias
        };
        let mut points = vec![[f32::NAN; 3]; n];
        let mut amplitude = vec![0.0f32; n];
        let mut confidence = vec![0.0f32; n];
        for i in 0..n {
            let r = range[i];
            if r.is_nan() {
                continue;
            }
            let a = amp[i];
            let measured = if self.noise {
                let sigma = self.range_sigma * (a_ref / a).sqrt();
                r + bias + sigma * rng.gaussian()
            } else {
                r + bias
            };
            if measured <= 0.0 || measured > intr.max_range {
                continue;
            }
            let p = rays[i] * measured as f32;
            points[i] = [p.x, p.y, p.z];
            let noisy_a = if self.noise {
                a * (1.0 + 0.02 * rng.gaussian())
            } else {
                a
            };
            amplitude[i] = (noisy_a.max(0.0) * 20000.0 / self.reference_reflectivity) as f32;
            confidence[i] = ((a / (a + 0.1 * a_ref)) * confidence_scale[i]) as f32;
        }
        RangeFrame {
            stamp,
            width: w,
            height: h,
            points,
            amplitude,
            confidence,
        }
    }
}
