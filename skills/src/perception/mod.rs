//! Perception (seed paper, section IV): one time-of-flight frame becomes a supporting plane and
//! one Gaussian point distribution per object standing on it.
//!
//! The stages, each in its own file because each has its own failure mode to test:
//! - the jump-edge and confidence tests, the table plane (RANSAC with the horizontal-plane prior
//!   and adaptive termination, [`TablePlane`] and its [`PlaneFit`]) and the table's convex
//!   outline (so a wall or a person beside the table is not an object);
//! - an edge-preserving range filter over what stands above the table (the camera's own
//!   denoising, which the simulator's raw frames lack), then the mixed-pixel test;
//! - euclidean clustering on the pixel grid that does not link past a pixel seeing through a
//!   gap, each cluster cut at its narrowest neck between object-sized parts (a normalised cut
//!   of surface patches, weighed by a smoothness and convexity test between neighbours; never
//!   inside one cylinder's surface), and the small pieces (a handle, a spout) joined back;
//! - the joining of clusters that are one surface cut apart by missing ranges or an occluder (a
//!   saturated band across a carton's face), of the pieces standing on nothing with bare table
//!   under them (a teapot's spout seen in front of its body), of the pixels that could not be trusted to link to
//!   the object they touch, and of the pixels of a face seen near grazing to the cluster whose
//!   face they continue;
//! - one [`ObjectGaussian`] per cluster (mean, 1/N covariance, border and occlusion flags, and
//!   how much of its silhouette it fills: [`FitQuality`]).
//!
//! Last, the answer is checked against what a table scene can look like
//! ([`PerceptionWarning`]: a tilted table, an object the size of the table, nothing found, a
//! clustering tolerance under the camera's point spacing), since a wrong camera pose or setting
//! makes every stage succeed on the wrong input.
//! [`perceive`] (a camera frame) and [`perceive_cloud`] (any [`CloudView`]) string them together
//! with the seed robot's parameters ([`PerceptionConfig`]) into a [`Perception`].
//! [`read_cloud`] reads PCD and PLY files for `rosie perceive` (it is `rosie-cloud`'s, re-exported
//! here with its types) and [`write_labelled_ply`] writes the clusters.
//!
//! Why the pixel grid and not a kd-tree: the SR4000 frame is organised, so the points near a
//! pixel are the pixels near it. Looking at a small window (the eight neighbours by default) is
//! the neighbourhood a surface seen from the camera has, it costs a constant per pixel with no
//! tree to build, and unlike a radius search it never links two objects because one's edge
//! happens to lie within the tolerance of the other's behind it. Unorganised clouds (from files) fall back to a voxel hash and
//! plain euclidean clustering: the image-based stages need the image.

mod appendages;
mod attach;
mod checks;
mod cloud_io;
mod clusters;
mod config;
mod convexity;
mod cuts;
mod cylinder;
mod denoise;
mod error;
mod extent;
mod floating;
mod gaps;
mod gaussian;
mod grazing;
mod grid;
mod joins;
mod jump_edges;
mod lanes;
mod local_plane;
mod outline;
mod patches;
mod pipeline;
mod pitch;
mod plane;
mod pose;
mod quality;
mod seam;
mod segmentation;
mod surfaces;

pub use checks::{
    FLAT_MAX_THICKNESS_SD, FLAT_MIN_WIDTH_SD, MAX_OUTLINE_SHARE, MAX_TABLE_TILT_DEG,
    MIN_OVERSIZED_FOOTPRINT_M2, PerceptionWarning, SPACING_FACTOR, SpacingBasis, SpacingRange,
};
pub use cloud_io::{
    CloudFile, CloudIoError, ReadOptions, WriteError, object_colour, read_cloud, write_labelled_ply,
};
pub use config::PerceptionConfig;
pub use error::PerceptionError;
pub use extent::ViewExtent;
pub use gaussian::ObjectGaussian;
pub use pipeline::{
    CloudView, LABEL_INVALID, LABEL_NONE, LABEL_TABLE, Perception, perceive, perceive_cloud,
};
pub use plane::{PlaneFit, TablePlane};
pub use pose::{camera_in_robot_base, nominal_camera_in_robot_base, pose_parts};
pub use quality::{FitQuality, visible_fraction};
