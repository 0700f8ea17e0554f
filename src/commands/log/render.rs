//! `rosie log render`: a mission log's 3-D scene at one moment as a PNG, seen from above and
//! behind the robot: the camera's last frame before that moment in the robot base (coloured by
//! height), the table's grid, each object's 2-sigma ellipsoid, the grasp candidates and the
//! chosen hand's ten model points — what Foxglove's 3-D panel shows, for the README and for a
//! terminal without Foxglove.
//!
//! A small software renderer (perspective projection, a depth buffer for the points, lines and
//! dots on top): a picture is all it makes, so a 3-D library would be more than the job.

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};
use rosie_record::messages::{PointCloud, SceneUpdate};
use rosie_record::{Decode, read_messages};
use rosie_skills::recording::PerceptionRecord;

/// Picture size (pixels).
const WIDTH: usize = 960;
const HEIGHT: usize = 720;

/// The virtual camera: where it is, what it looks at (robot base, m), its focal length (pixels).
struct View {
    world_in_view: Isometry3<f64>,
    focal: f64,
}

impl View {
    fn new(eye: Point3<f64>, target: Point3<f64>) -> Self {
        // Looking along +z of the view frame, x right, y down.
        let forward = (target - eye).normalize();
        let right = forward.cross(&Vector3::z()).normalize();
        let down = forward.cross(&right);
        let r = Matrix3::from_rows(&[right.transpose(), down.transpose(), forward.transpose()]);
        let rotation = UnitQuaternion::from_matrix(&r);
        let translation = -(rotation * eye.coords);
        Self {
            world_in_view: Isometry3::from_parts(translation.into(), rotation),
            focal: 900.0,
        }
    }

    /// Pixel and depth of a point, if in front of the camera.
    fn project(&self, p: &Vector3<f64>) -> Option<(f64, f64, f64)> {
        let q = self.world_in_view * Point3::from(*p);
        (q.z > 0.05).then(|| {
            (
                WIDTH as f64 / 2.0 + self.focal * q.x / q.z,
                HEIGHT as f64 / 2.0 + self.focal * q.y / q.z,
                q.z,
            )
        })
    }
}

struct Canvas {
    rgb: Vec<u8>,
    depth: Vec<f64>,
}

impl Canvas {
    fn new() -> Self {
        let mut rgb = vec![0u8; WIDTH * HEIGHT * 3];
        for (i, px) in rgb.chunks_exact_mut(3).enumerate() {
            // A dark gradient, lighter toward the bottom.
            let v = 24 + (24 * (i / WIDTH) / HEIGHT) as u8;
            px.copy_from_slice(&[v, v, v + 6]);
        }
        Self {
            rgb,
            depth: vec![f64::INFINITY; WIDTH * HEIGHT],
        }
    }

    fn put(&mut self, x: i64, y: i64, z: f64, c: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || x >= WIDTH as i64 || y >= HEIGHT as i64 {
            return;
        }
        let i = y as usize * WIDTH + x as usize;
        if z > self.depth[i] {
            return;
        }
        if alpha >= 1.0 {
            self.depth[i] = z;
        }
        for (px, new) in self.rgb[3 * i..3 * i + 3].iter_mut().zip(c) {
            let old = f64::from(*px);
            *px = (old + (f64::from(new) - old) * alpha).round() as u8;
        }
    }

    fn splat(&mut self, view: &View, p: &Vector3<f64>, radius: i64, c: [u8; 3], alpha: f64) {
        if let Some((x, y, z)) = view.project(p) {
            let (x, y) = (x.round() as i64, y.round() as i64);
            for dy in -radius..=radius {
                for dx in -radius..=radius {
                    if dx * dx + dy * dy <= radius * radius {
                        self.put(x + dx, y + dy, z, c, alpha);
                    }
                }
            }
        }
    }

    /// A line on top of everything (no depth test), in `steps` pieces.
    fn line(&mut self, view: &View, a: &Vector3<f64>, b: &Vector3<f64>, c: [u8; 3]) {
        let steps = 200;
        for k in 0..=steps {
            let p = a + (b - a) * (f64::from(k) / f64::from(steps));
            if let Some((x, y, _)) = view.project(&p) {
                self.put(x.round() as i64, y.round() as i64, 0.0, c, 1.0);
            }
        }
    }
}

fn colour(c: &Option<rosie_record::messages::Color>) -> ([u8; 3], f64) {
    let c = c.unwrap_or_default();
    let byte = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    ([byte(c.r), byte(c.g), byte(c.b)], c.a.clamp(0.05, 1.0))
}

fn position(p: &Option<rosie_record::messages::Pose>) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let p = p.unwrap_or_default();
    let v = p.position.unwrap_or_default();
    let q = p.orientation.unwrap_or_default();
    let rotation = if q.w == 0.0 && q.x == 0.0 && q.y == 0.0 && q.z == 0.0 {
        UnitQuaternion::identity()
    } else {
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
    };
    (Vector3::new(v.x, v.y, v.z), rotation)
}

/// Render the log at `file` as it stood at run-clock time `at` (s) into `out`; what was drawn.
pub fn render(file: &Path, at: f64, out: &Path) -> Result<String, String> {
    let wanted = |t: &str| {
        matches!(
            t,
            "/camera/points" | "/perception/result" | "/perception/scene" | "/grasp/scene"
        )
    };
    let (messages, _) = read_messages(file, &wanted).map_err(|e| e.to_string())?;
    let start = rosie_record::read_summary(file)
        .ok()
        .and_then(|s| s.span)
        .map(|(first, _)| first)
        .or_else(|| messages.first().map(|m| m.time))
        .ok_or("the log holds nothing to draw")?;
    let until = start.saturating_add((at.max(0.0) * 1e9) as u64);
    let last = |topic: &str| {
        messages
            .iter()
            .rfind(|m| m.topic == topic && m.time <= until)
    };
    let seen = last("/perception/result")
        .and_then(|m| serde_json::from_slice::<PerceptionRecord>(&m.data).ok());
    let cloud = last("/camera/points").and_then(|m| PointCloud::decode(&m.data[..]).ok());
    let objects = last("/perception/scene").and_then(|m| SceneUpdate::decode(&m.data[..]).ok());
    let grasp = last("/grasp/scene").and_then(|m| SceneUpdate::decode(&m.data[..]).ok());

    let table_z = seen
        .as_ref()
        .map_or(0.75, |s| -s.plane.offset / s.plane.normal.z.max(0.5));
    let view = View::new(
        Point3::new(0.05, -0.6, table_z + 0.55),
        Point3::new(0.6, 0.0, table_z),
    );
    let mut canvas = Canvas::new();
    let mut drawn = Vec::new();
    // The table's grid, every 10 cm.
    for k in 0..=12 {
        let u = 0.2 + 0.07 * f64::from(k);
        let v = -0.6 + 0.1 * f64::from(k);
        let brown = [110, 92, 70];
        canvas.line(
            &view,
            &Vector3::new(u, -0.6, table_z),
            &Vector3::new(u, 0.6, table_z),
            brown,
        );
        canvas.line(
            &view,
            &Vector3::new(0.2, v, table_z),
            &Vector3::new(1.04, v, table_z),
            brown,
        );
    }
    // The robot base's axes at its origin.
    let o = Vector3::zeros();
    canvas.line(&view, &o, &Vector3::new(0.2, 0.0, 0.0), [220, 60, 60]);
    canvas.line(&view, &o, &Vector3::new(0.0, 0.2, 0.0), [60, 220, 60]);
    canvas.line(&view, &o, &Vector3::new(0.0, 0.0, 0.2), [60, 90, 230]);
    if let (Some(cloud), Some(seen)) = (&cloud, &seen) {
        let mut n = 0;
        for px in cloud.data.chunks_exact(cloud.point_stride.max(12) as usize) {
            let f = |k: usize| {
                f32::from_le_bytes([px[4 * k], px[4 * k + 1], px[4 * k + 2], px[4 * k + 3]])
            };
            let p = Vector3::new(f64::from(f(0)), f64::from(f(1)), f64::from(f(2)));
            if !p.iter().all(|v| v.is_finite()) {
                continue;
            }
            let w = seen.camera_in_robot_base * Point3::from(p);
            let h = ((w.z - table_z) / 0.25).clamp(0.0, 1.0);
            let c = [
                (90.0 + 150.0 * h) as u8,
                (110.0 + 100.0 * h) as u8,
                (140.0 - 60.0 * h) as u8,
            ];
            canvas.splat(&view, &w.coords, 1, c, 1.0);
            n += 1;
        }
        drawn.push(format!("{n} points"));
    }
    if let Some(scene) = &objects {
        let mut n = 0;
        for e in scene
            .entities
            .iter()
            .filter(|e| e.id.starts_with("object/"))
        {
            for s in &e.spheres {
                let (centre, rotation) = position(&s.pose);
                let size = s.size.unwrap_or_default();
                let (c, alpha) = colour(&s.color);
                // The surface, sampled: half-axes are half the size.
                for i in 0..40 {
                    for j in 0..20 {
                        let (th, ph) = (
                            std::f64::consts::TAU * f64::from(i) / 40.0,
                            std::f64::consts::PI * (f64::from(j) + 0.5) / 20.0,
                        );
                        let local = Vector3::new(
                            size.x / 2.0 * ph.sin() * th.cos(),
                            size.y / 2.0 * ph.sin() * th.sin(),
                            size.z / 2.0 * ph.cos(),
                        );
                        canvas.splat(&view, &(centre + rotation * local), 1, c, alpha);
                    }
                }
                n += 1;
            }
        }
        drawn.push(format!("{n} Gaussians"));
    }
    if let Some(scene) = &grasp {
        for e in &scene.entities {
            for a in &e.arrows {
                let (start, rotation) = position(&a.pose);
                let (c, _) = colour(&a.color);
                let tip = start + rotation * Vector3::new(a.shaft_length + a.head_length, 0.0, 0.0);
                canvas.line(&view, &start, &tip, c);
            }
            for s in &e.spheres {
                let (centre, _) = position(&s.pose);
                let (c, _) = colour(&s.color);
                canvas.splat(&view, &centre, 4, c, 1.0);
            }
        }
        let candidates: usize = scene.entities.iter().map(|e| e.arrows.len()).sum();
        drawn.push(format!("{candidates} grasp candidates and the chosen hand"));
    }
    super::super::perceive_picture::write_rgb(out, WIDTH as u32, HEIGHT as u32, &canvas.rgb)
        .map_err(|e| e.to_string())?;
    Ok(if drawn.is_empty() {
        "the table only: nothing was seen by then".to_string()
    } else {
        drawn.join(", ")
    })
}
