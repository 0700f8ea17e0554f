//! The SR4000's own axes and the optical camera frame of [`RangeFrame`](rosie_drivers::RangeFrame).
//!
//! `SR_CoordTrfFlt` returns Cartesian points in metres (libMesaSR.h: "The result values are in
//! m") in the camera's own right-handed frame: **z along the optical axis, out of the front
//! face; y up; x to the left** as seen from behind the camera looking into the scene. Two public
//! drivers that read the real camera agree on this: the ROS `swissranger_camera` driver
//! (TRACLabs, `dev_sr.cpp`) publishes `(-x, -y, z)` to get the ROS optical frame, and MRPT's
//! `CSwissRanger3DCamera` maps SR (z, x, y) onto its (forward, left, up) axes.
//!
//! The images are row-major, `rows x cols`, row 0 at the top of the scene and column 0 at its
//! left as seen from behind the camera, the order of a conventional camera image; both drivers
//! above use the image buffers and the point arrays in that order without reordering. So pixel
//! `(u, v)` is element `v * cols + u` of every buffer, already the [`RangeFrame`] order, and the
//! only change needed is a half turn about the optical axis:
//!
//! | optical frame | from the SR4000 frame |
//! |---|---|
//! | x (right in the image) | -x |
//! | y (down in the image) | -y |
//! | z (along the view) | z |
//!
//! [`RangeFrame`]: rosie_drivers::RangeFrame

/// A point from `SR_CoordTrfFlt` (x left, y up, z forward) in the optical frame (x right,
/// y down, z forward).
pub fn sr_to_optical([x, y, z]: [f32; 3]) -> [f32; 3] {
    [-x, -y, z]
}

/// The inverse of [`sr_to_optical`] (it is its own inverse: a half turn about z), for a
/// simulator that wants to hand points to code written for the camera's axes.
pub fn optical_to_sr([x, y, z]: [f32; 3]) -> [f32; 3] {
    [-x, -y, z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_and_up_become_minus_x_and_minus_y() {
        // 10 cm to the camera's left and 20 cm up, 1 m ahead: in the optical frame that is to
        // the left of the image centre (negative x) and above it (negative y).
        assert_eq!(sr_to_optical([0.1, 0.2, 1.0]), [-0.1, -0.2, 1.0]);
        assert_eq!(optical_to_sr([-0.1, -0.2, 1.0]), [0.1, 0.2, 1.0]);
    }

    #[test]
    fn the_mapping_is_a_proper_rotation() {
        // x_opt × y_opt must equal z_opt (right-handed in, right-handed out).
        let x = sr_to_optical([1.0, 0.0, 0.0]);
        let y = sr_to_optical([0.0, 1.0, 0.0]);
        let z = sr_to_optical([0.0, 0.0, 1.0]);
        let cross = [
            x[1] * y[2] - x[2] * y[1],
            x[2] * y[0] - x[0] * y[2],
            x[0] * y[1] - x[1] * y[0],
        ];
        assert_eq!(cross, z);
    }
}
