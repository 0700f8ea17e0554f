//! What a ray can hit in the world, for the camera and for pictures: the floor, the table, every
//! object part and the robot's own pieces.

use nalgebra::{Isometry3, Translation3, Vector3};
use parry3d::shape::SharedShape;
use rosie_drivers::RangeFrame;

use crate::camera::Target;
use crate::world::World;

/// Target id of the floor. Ids of things that are not objects are negative; an object's id is
/// its index in [`World::bodies`].
pub const FLOOR: i32 = -1;
/// Target id of the table slab.
pub const TABLE: i32 = -2;
/// Target id of the robot's own pieces (arm links, hand, head), which the camera can see.
pub const ROBOT: i32 = -3;

/// Reflectivity of the floor and of the robot's links.
const FLOOR_REFLECTIVITY: f32 = 0.35;
const ROBOT_REFLECTIVITY: f32 = 0.5;

impl World {
    /// Everything a ray can hit, with bounding spheres for a quick reject.
    pub fn targets(&self) -> Vec<Target> {
        let mut t = Vec::with_capacity(self.bodies.len() * 2 + 24);
        let floor_half = Vector3::new(6.0f32, 6.0, 0.01);
        t.push(Target {
            shape: SharedShape::cuboid(floor_half.x, floor_half.y, floor_half.z),
            pose: Isometry3::from_parts(Translation3::new(0.0, 0.0, -0.01), Default::default()),
            centre: Vector3::new(0.0, 0.0, -0.01),
            radius: floor_half.norm(),
            reflectivity: FLOOR_REFLECTIVITY,
            id: FLOOR,
        });
        let tg = &self.table_geometry;
        t.push(Target {
            shape: tg.shape.clone(),
            pose: tg.pose,
            centre: tg.centre.cast::<f32>(),
            radius: tg.half_extents.norm() as f32,
            reflectivity: self.table.reflectivity as f32,
            id: TABLE,
        });
        for (i, b) in self.bodies.iter().enumerate() {
            for p in &b.parts {
                let pose = b.pose * p.local;
                let (lo, hi) = crate::shape::parts_aabb(std::slice::from_ref(p), &b.pose);
                t.push(Target {
                    shape: p.shape.clone(),
                    pose: pose.cast::<f32>(),
                    centre: ((lo + hi) * 0.5).cast::<f32>(),
                    radius: ((hi - lo).norm() * 0.5) as f32,
                    reflectivity: b.reflectivity as f32,
                    id: i as i32,
                });
            }
        }
        for p in &self.geometry.pieces {
            t.push(Target {
                shape: p.shape.clone(),
                pose: p.pose,
                centre: p.centre.cast::<f32>(),
                radius: p.radius as f32,
                reflectivity: ROBOT_REFLECTIVITY,
                id: ROBOT,
            });
        }
        t
    }

    /// Take a camera frame now, from the camera's true pose, with the camera's noise stream.
    pub fn capture(&mut self) -> RangeFrame {
        let targets = self.targets();
        let pose = self.true_camera_in_world();
        self.frames_taken += 1;
        self.camera
            .render(&targets, &pose, self.time, &mut self.camera_rng)
    }
}
