//! A picture of a scene from an onlooker's viewpoint: the table, the objects in their colours,
//! the robot's arm and hand, shaded by one light, ray-cast with the same geometry the camera and
//! the contacts use. Optionally with a camera frame drawn in, placed where the robot believes
//! its camera is, so the offset of the dots from the objects shows the calibration error and the
//! partial view. Points more than 1 cm above the table are red, the others a yellow wash.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::shape::SharedShape;
use rosie_drivers::RangeFrame;
use rosie_drivers::frames::FrameId;

use crate::camera::{Target, cast};
use crate::view::{FLOOR, ROBOT, TABLE};
use crate::world::World;

/// Where the onlooker stands.
#[derive(Debug, Clone, PartialEq)]
pub struct Viewpoint {
    /// The onlooker's eye (m, world frame).
    pub eye: Vector3<f64>,
    /// The point at the centre of the picture (m, world frame); the picture's up is world z, so
    /// it must not be straight above or below `eye`.
    pub look_at: Vector3<f64>,
    /// Vertical field of view, full angle (degrees).
    pub fov_y_deg: f64,
    /// Picture width (pixels).
    pub width: usize,
    /// Picture height (pixels).
    pub height: usize,
}

impl Default for Viewpoint {
    fn default() -> Self {
        Self {
            eye: Vector3::new(1.6, -1.2, 1.6),
            look_at: Vector3::new(0.4, -0.1, 1.0),
            fov_y_deg: 48.0,
            width: 960,
            height: 640,
        }
    }
}

const CAMERA_MARK: i32 = -4;
const BODYWORK: i32 = -5;

/// The robot's torso and camera mast: not simulated (nothing reaches them), drawn so the arm
/// and head do not float.
fn bodywork(world: &World) -> Vec<Target> {
    let base = world.believed.robot_base_in_world;
    let arm = world.believed.arm_base_in_robot_base.translation.vector;
    let head = world
        .believed
        .pan_tilt_base_in_robot_base
        .translation
        .vector;
    let top = head.z + world.believed.tilt_height;
    let boxes = [
        (
            Vector3::new(arm.x - 0.17, 0.0, arm.z / 2.0),
            Vector3::new(0.17, 0.3, arm.z / 2.0),
        ),
        (
            Vector3::new(head.x - 0.03, head.y, (arm.z + top) / 2.0),
            Vector3::new(0.03, 0.03, (top - arm.z) / 2.0),
        ),
    ];
    boxes
        .iter()
        .map(|(c, h)| {
            let pose = base * Isometry3::translation(c.x, c.y, c.z);
            Target {
                shape: SharedShape::cuboid(h.x as f32, h.y as f32, h.z as f32),
                pose: pose.cast::<f32>(),
                centre: pose.translation.vector.cast::<f32>(),
                radius: h.norm() as f32,
                reflectivity: 0.0,
                id: BODYWORK,
            }
        })
        .collect()
}

/// Render the world as an RGB image (row-major, 3 bytes a pixel), with `frame` drawn in if given.
pub fn render(world: &World, view: &Viewpoint, frame: Option<&RangeFrame>) -> Vec<u8> {
    let mut targets = world.targets();
    targets.extend(bodywork(world));
    let cam = world
        .believed_frames()
        .in_world(FrameId::Camera)
        .unwrap_or_else(|_| world.true_camera_in_world());
    let c = cam.translation.vector.cast::<f32>();
    targets.push(Target {
        shape: SharedShape::cuboid(0.03, 0.03, 0.025),
        pose: cam.cast::<f32>(),
        centre: c,
        radius: 0.06,
        reflectivity: 0.0,
        id: CAMERA_MARK,
    });
    let forward = (view.look_at - view.eye).normalize();
    let right = forward.cross(&Vector3::z()).normalize();
    let up = right.cross(&forward);
    let f = (view.height as f64 * 0.5) / (view.fov_y_deg.to_radians() * 0.5).tan();
    let light = Vector3::new(0.3f32, -0.5, 1.0).normalize();
    let origin = Point3::from(view.eye.cast::<f32>());
    let (w, h) = (view.width, view.height);
    let mut img = vec![0u8; w * h * 3];
    for v in 0..h {
        for u in 0..w {
            let x = (u as f64 + 0.5 - w as f64 * 0.5) / f;
            let y = (v as f64 + 0.5 - h as f64 * 0.5) / f;
            let dir = (forward + right * x - up * y).normalize().cast::<f32>();
            let rgb = match cast(&targets, &origin, &dir, 20.0) {
                None => [215, 225, 235],
                Some(hit) => {
                    let p = origin.coords + dir * hit.range;
                    let base = colour(world, targets[hit.target].id, &p);
                    let shade = 0.35 + 0.65 * hit.normal.dot(&light).abs();
                    base.map(|c| (c as f32 * shade).min(255.0) as u8)
                }
            };
            img[(v * w + u) * 3..(v * w + u) * 3 + 3].copy_from_slice(&rgb);
        }
    }
    if let Some(frame) = frame {
        let table_top = world.table.height;
        draw_frame(
            &mut img,
            view,
            &cam,
            frame,
            table_top,
            (&forward, &right, &up, f),
        );
    }
    img
}

fn colour(world: &World, id: i32, p: &Vector3<f32>) -> [u8; 3] {
    match id {
        FLOOR => {
            let checker =
                ((p.x / 0.5).floor() as i64 + (p.y / 0.5).floor() as i64).rem_euclid(2) == 0;
            if checker {
                [150, 150, 155]
            } else {
                [125, 125, 130]
            }
        }
        TABLE => world.table.colour,
        ROBOT => [235, 125, 35],
        CAMERA_MARK => [40, 40, 45],
        BODYWORK => [95, 105, 125],
        i if i >= 0 => world.bodies[i as usize].colour,
        _ => [200, 0, 200],
    }
}

fn draw_frame(
    img: &mut [u8],
    view: &Viewpoint,
    cam: &Isometry3<f64>,
    frame: &RangeFrame,
    table_top: f64,
    (forward, right, up, f): (&Vector3<f64>, &Vector3<f64>, &Vector3<f64>, f64),
) {
    let (w, h) = (view.width as i64, view.height as i64);
    for p in frame.points.iter().filter(|p| p[2].is_finite()) {
        let world_p = cam * Point3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let d = world_p.coords - view.eye;
        let z = d.dot(forward);
        if z <= 0.05 {
            continue;
        }
        let u = (d.dot(right) / z * f + w as f64 * 0.5) as i64;
        let v = (-d.dot(up) / z * f + h as f64 * 0.5) as i64;
        if (0..w).contains(&u) && (0..h).contains(&v) {
            let i = ((v * w + u) * 3) as usize;
            // Points above the table (what perception clusters) solid red, the rest a light wash.
            if world_p.z > table_top + 0.01 {
                img[i..i + 3].copy_from_slice(&[220, 20, 60]);
            } else {
                for (c, t) in img[i..i + 3].iter_mut().zip([255.0, 235.0, 60.0]) {
                    *c = (*c as f64 * 0.6 + t * 0.4) as u8;
                }
            }
        }
    }
}
