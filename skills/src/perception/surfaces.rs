//! Surfaces on the pixel grid: a normal per pixel, and the test that keeps two neighbouring
//! pixels on one smooth or convex surface (region growing with a smoothness constraint, and the
//! convexity idea of LCCP, done on the organised image instead of on supervoxels).
//!
//! Distance alone cannot tell two objects a centimetre apart from one object's far, grazing face:
//! at 1.4 m two rows of a box top seen at 60 degrees are 12 mm apart, more than the gap between
//! two cartons. What does tell them apart is the surface: a neighbour on the same surface lies on
//! the pixel's tangent plane (along its own ray, within the noise), whichever the spacing; a
//! neighbour across a depth step lies before or behind it by the step. And where two touching
//! objects meet, the surfaces meet at a *concave* crease (the valley between two cans, the corner
//! between a box's top and the side of a taller one), while one object's faces meet at convex
//! edges (a carton's top and front, a can's rim). So a link needs both: the step test (each
//! pixel within `step` of the other's tangent plane, measured along the viewing ray) and the
//! crease test (normals within `crease` of each other, unless the pair turns convex).
//!
//! The normal is the cross product of the pixel's row and column tangents, each the sum of its
//! neighbours' differences (within the link tolerance) weighted by their column or row offset
//! over the window: the average 3-D gradient of PCL's integral-image normal estimation, without
//! the integral image (the window is small). A pixel whose neighbours lie on a line gets no
//! normal, and a pair without both normals has nothing to say: the test accepts it.
//!
//! How it is used: not to link pixels (pixel by pixel it also cuts faces of one object apart
//! wherever the noise makes a pair look like a crease; measured in BENCHMARKS.md), but to weigh
//! the links the normalised cut (`cuts.rs`) sums along a boundary, where a crease between two
//! touching objects shows as a line of rejected links and the noise does not.

use super::convexity::is_crease;
use super::grid::{column_row, for_each_neighbour, set_flags, window};

/// Normals of the `core` pixels of an organised `width` x `height` frame (`points` in the robot
/// frame), from the core neighbours within `radius` pixels. `tolerance` (m) per pixel of offset
/// bounds the differences used; `viewpoint` is the camera's centre. The normals of the core
/// pixels are worked out when the field is made, in one pass over them: the core is the pixels
/// of the clusters that may be cut, whose every normal the cut's patches and its surface test
/// ask for, and no one asks for the rest of the frame. (A memo filled on first asking, as
/// before, did the same work behind a check on every ask: bench-12's frame took 0.12 M
/// instructions and about 1 % of its time more, results bit for bit the same.)
pub struct NormalField {
    /// Per pixel its normal (NaN where it has none).
    normals: Vec<[f32; 3]>,
}

/// What a normal is worked out from: the frame and the field's settings, for the time
/// [`NormalField::new`] takes.
struct NormalInputs<'a> {
    points: &'a [[f32; 3]],
    core: &'a [bool],
    width: usize,
    height: usize,
    lim2: f32,
    viewpoint: [f32; 3],
    radius: usize,
}

impl NormalField {
    /// The field over a frame (see the type's docs).
    pub fn new(
        points: &[[f32; 3]],
        core: &[bool],
        width: usize,
        height: usize,
        tolerance: f64,
        viewpoint: [f32; 3],
        radius: usize,
    ) -> Self {
        // A neighbour `radius` pixels off may be that many link tolerances away.
        let lim = tolerance * radius.max(1) as f64;
        let inputs = NormalInputs {
            points,
            core,
            width,
            height,
            lim2: (lim * lim) as f32,
            viewpoint,
            radius,
        };
        let mut normals = vec![[f32::NAN; 3]; points.len()];
        // A frame whose sizes do not agree has no normals (checked once, here).
        if width.checked_mul(height) == Some(points.len()) && core.len() == points.len() {
            for i in set_flags(core) {
                normals[i] = inputs.compute(i);
            }
        }
        Self { normals }
    }

    /// The unit normal of pixel `i`, turned to the camera; NaN where it has none (not a core
    /// pixel, neighbours on a line, or a frame whose size does not match).
    pub fn at(&self, i: usize) -> [f32; 3] {
        self.normals.get(i).copied().unwrap_or([f32::NAN; 3])
    }
}

impl NormalInputs<'_> {
    /// The normal of core pixel `i` of a frame whose sizes agree (`new` asks only those).
    fn compute(&self, i: usize) -> [f32; 3] {
        let none = [f32::NAN; 3];
        let (width, height) = (self.width, self.height);
        let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let norm2 = |d: [f32; 3]| d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let p = self.points[i];
        // The average gradient along the rows and the columns: the sum of each usable
        // neighbour's difference weighted by its column (row) offset.
        let mut tu = [0.0f32; 3];
        let mut tv = [0.0f32; 3];
        let (u, v) = column_row(i, width);
        let mut add = |du: isize, dv: isize, j: usize| {
            if !self.core[j] {
                return;
            }
            let d = sub(self.points[j], p);
            if norm2(d) >= self.lim2 {
                return;
            }
            let (a, b) = (du as f32, dv as f32);
            tu = [tu[0] + a * d[0], tu[1] + a * d[1], tu[2] + a * d[2]];
            tv = [tv[0] + b * d[0], tv[1] + b * d[1], tv[2] + b * d[2]];
        };
        if self.radius == 1 {
            // The 3 x 3 window, which is every normal the cut and its patches ask for by
            // default: its eight neighbours at fixed offsets off the border (`grid.rs`), in the
            // window's order, so the sums are the window's bit for bit.
            for_each_neighbour(i, (u, v), width, height, &mut add);
        } else {
            window(u, v, self.radius, width, height).for_each(|(du, dv, j)| {
                if (du, dv) != (0, 0) {
                    add(du, dv, j);
                }
            });
        }
        let c = [
            tu[1] * tv[2] - tu[2] * tv[1],
            tu[2] * tv[0] - tu[0] * tv[2],
            tu[0] * tv[1] - tu[1] * tv[0],
        ];
        let len = norm2(c).sqrt();
        // Degenerate (neighbours on one line, or none): no normal.
        if len.is_nan() || len <= 1e-12 {
            return none;
        }
        let to_camera = sub(self.viewpoint, p);
        let s = if c[0] * to_camera[0] + c[1] * to_camera[1] + c[2] * to_camera[2] < 0.0 {
            -1.0 / len
        } else {
            1.0 / len
        };
        [c[0] * s, c[1] * s, c[2] * s]
    }
}

/// The surface test between two neighbouring pixels (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceTest {
    /// The camera's centre, in the points' frame.
    pub viewpoint: [f32; 3],
    /// Largest distance (m) of a pixel from the other's tangent plane, along its viewing ray.
    pub step: f32,
    /// Cosine of the largest angle between the two normals of a concave pair.
    pub cos_crease: f32,
    /// Its sine, squared: how far a pair must turn convex to skip the step test.
    pub sin2_crease: f32,
}

impl SurfaceTest {
    /// The test for a camera at `viewpoint`, a `step` (m) and a `crease` angle (rad).
    pub fn new(viewpoint: [f32; 3], step: f64, crease: f64) -> Self {
        Self {
            viewpoint,
            step: step as f32,
            cos_crease: crease.cos() as f32,
            sin2_crease: (crease.sin() * crease.sin()) as f32,
        }
    }
}

impl SurfaceTest {
    /// Whether pixels `i` and `j` lie on one smooth or convex surface; `true` when either has
    /// no normal (no evidence against).
    #[inline]
    pub fn accepts(
        &self,
        points: &[[f32; 3]],
        normal: impl Fn(usize) -> [f32; 3],
        i: usize,
        j: usize,
    ) -> bool {
        let (p, q) = (points[i], points[j]);
        let (m, n) = (normal(i), normal(j));
        if !(m[0].is_finite() && n[0].is_finite()) {
            return true;
        }
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        // Along q's ray, from m's plane through p to q: |m.d| / |m.ray_q|; and back.
        let o = self.viewpoint;
        let ray = |x: [f32; 3]| {
            let r = [x[0] - o[0], x[1] - o[1], x[2] - o[2]];
            let l = dot(r, r).sqrt();
            [r[0] / l, r[1] / l, r[2] / l]
        };
        let (rp, rq) = (ray(p), ray(q));
        let (md, nd) = (dot(m, d), dot(n, d));
        // Convex: the normals turn away from each other along d. Clearly convex (by more than
        // the crease angle's sine per unit of d) is an edge of one object, where a pixel may lie
        // off the other's plane by up to a pitch: it has twice the step.
        let turn = nd - md;
        let convex = turn * turn > self.sin2_crease * dot(d, d) && turn > 0.0;
        let step = if convex { 2.0 * self.step } else { self.step };
        // A plane seen edge-on (|m.ray| near 0) bounds little: clamp its cosine.
        let along = |normal_dot_d: f32, normal: [f32; 3], r: [f32; 3]| {
            let c = dot(normal, r).abs().max(0.1);
            normal_dot_d.abs() / c
        };
        if along(md, m, rq) > step || along(nd, n, rp) > step {
            return false;
        }
        !is_crease(turn, dot(m, n), self.cos_crease)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 9 x 9 grid of points on z = f(x, y), 5 mm apart, seen from 1 m above.
    fn grid(f: impl Fn(f32, f32) -> f32) -> Vec<[f32; 3]> {
        let mut pts = Vec::new();
        for v in 0..9 {
            for u in 0..9 {
                let (x, y) = (u as f32 * 0.005 - 0.02, v as f32 * 0.005 - 0.02);
                pts.push([x, y, f(x, y)]);
            }
        }
        pts
    }

    fn test() -> SurfaceTest {
        SurfaceTest::new([0.0, 0.0, 1.0], 0.006, 30f64.to_radians())
    }

    #[test]
    fn the_fixed_offsets_sum_what_the_window_sums_bit_for_bit() {
        // A noisy, bumpy surface with a seventh of its pixels outside the core: every interior
        // normal at radius 1 (the fixed offsets) against the same sums taken through the
        // window, as the border and other radii take them.
        let (w, h) = (31, 23);
        let pts: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                let (u, v) = ((i % w) as f32, (i / w) as f32);
                let bump = 0.003 * ((i * 7919) % 13) as f32 / 13.0;
                [u * 0.005, v * 0.005, 1.0 + 0.01 * (0.3 * u).sin() + bump]
            })
            .collect();
        let core: Vec<bool> = (0..w * h).map(|i| (i * 31) % 7 != 0).collect();
        let field = NormalField::new(&pts, &core, w, h, 0.02, [0.0, 0.0, 0.0], 1);
        // The field's bound on a neighbour's distance, squared: its tolerance times the radius.
        let lim2 = (0.02f64 * 0.02f64) as f32;
        let by_window = |i: usize| {
            let p = pts[i];
            let (mut tu, mut tv) = ([0.0f32; 3], [0.0f32; 3]);
            let (u, v) = column_row(i, w);
            window(u, v, 1, w, h).for_each(|(du, dv, j)| {
                if (du, dv) == (0, 0) || !core[j] {
                    return;
                }
                let d = [pts[j][0] - p[0], pts[j][1] - p[1], pts[j][2] - p[2]];
                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= lim2 {
                    return;
                }
                let (a, b) = (du as f32, dv as f32);
                tu = [tu[0] + a * d[0], tu[1] + a * d[1], tu[2] + a * d[2]];
                tv = [tv[0] + b * d[0], tv[1] + b * d[1], tv[2] + b * d[2]];
            });
            let c = [
                tu[1] * tv[2] - tu[2] * tv[1],
                tu[2] * tv[0] - tu[0] * tv[2],
                tu[0] * tv[1] - tu[1] * tv[0],
            ];
            let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            let s = if c[0] * -p[0] + c[1] * -p[1] + c[2] * -p[2] < 0.0 {
                -1.0 / len
            } else {
                1.0 / len
            };
            [c[0] * s, c[1] * s, c[2] * s]
        };
        let mut compared = 0;
        for v in 1..h - 1 {
            for u in 1..w - 1 {
                let i = v * w + u;
                if !core[i] {
                    continue;
                }
                let (got, want) = (field.at(i), by_window(i));
                if want.iter().all(|x| x.is_finite()) {
                    assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits), "pixel {i}");
                    compared += 1;
                }
            }
        }
        assert!(compared > 400, "{compared} normals compared");
    }

    #[test]
    fn a_plane_has_its_normal_turned_to_the_camera() {
        let pts = grid(|x, _| 0.2 * x);
        let core = [true; 81];
        let n = NormalField::new(&pts, &core, 9, 9, 0.02, [0.0, 0.0, 1.0], 1);
        let c = n.at(4 * 9 + 4);
        let want = [-0.2f32, 0.0, 1.0];
        let l = (want[0] * want[0] + 1.0f32).sqrt();
        for k in 0..3 {
            assert!((c[k] - want[k] / l).abs() < 1e-4, "{c:?}");
        }
        let on_border = n.at(0);
        for k in 0..3 {
            assert!((on_border[k] - want[k] / l).abs() < 1e-4, "{on_border:?}");
        }
        assert_eq!(n.at(0), on_border, "a normal asked for twice is the same");
        let sparse = [false, true, false].repeat(27);
        let alone = NormalField::new(&pts, &sparse, 9, 9, 0.02, [0.0; 3], 1);
        assert!(
            alone.at(1)[0].is_nan(),
            "a pixel whose neighbours lie on one line has none"
        );
        assert!(alone.at(0)[0].is_nan(), "a pixel outside the core has none");
    }

    #[test]
    fn a_ridge_links_a_valley_does_not_and_a_step_does_not() {
        let t = test();
        let core = [true; 81];
        // Pixel (4, 4) is on the crease x = 0; (3, 4) and (5, 4) beside it.
        let (left, mid, right) = (4 * 9 + 3, 4 * 9 + 4, 4 * 9 + 5);
        // A roof (convex ridge along x = 0) and a valley, 45 degrees each side.
        let roof = grid(|x, _| -x.abs());
        let n = NormalField::new(&roof, &core, 9, 9, 0.02, t.viewpoint, 1);
        let at = |k| n.at(k);
        assert!(t.accepts(&roof, at, left, mid) && t.accepts(&roof, at, mid, right));
        assert!(
            t.accepts(&roof, at, left - 2, left - 1),
            "one face is smooth"
        );
        let valley = grid(|x, _| x.abs());
        let n = NormalField::new(&valley, &core, 9, 9, 0.02, t.viewpoint, 1);
        let at = |k| n.at(k);
        assert!(!t.accepts(&valley, at, left, mid) && !t.accepts(&valley, at, mid, right));
        assert!(
            t.accepts(&valley, at, left - 2, left - 1),
            "one face is smooth"
        );
        // A 1 cm step between two flat halves, with the normals there flat.
        let pts = grid(|x, _| if x > 0.0 { 0.01 } else { 0.0 });
        let n = NormalField::new(&pts, &core, 9, 9, 0.02, t.viewpoint, 1);
        let flat = |k| {
            if k == mid || k == right {
                [0.0, 0.0, 1.0]
            } else {
                n.at(k)
            }
        };
        assert!(!t.accepts(&pts, flat, mid, right));
        assert!(t.accepts(&pts, flat, mid - 1, mid));
        // Without a normal on either side there is no evidence against a link.
        assert!(t.accepts(&pts, |_| [f32::NAN; 3], mid, right));
    }
}
