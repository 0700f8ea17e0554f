//! Perception (seed paper, section IV): one time-of-flight frame becomes a supporting plane and
//! one Gaussian point distribution per object standing on it.
//!
//! The stages, each in its own file because each has its own failure mode to test:
//! [`jump_edges`] (flying pixels at depth discontinuities), [`plane`] (RANSAC with the
//! horizontal-plane prior), [`outline`] (the table's convex outline, so a wall or a person beside
//! the table is not an object), [`clusters`] (euclidean clustering on the pixel grid),
//! [`gaussian`] (mean, 1/N covariance, border and occlusion flags); [`pipeline`] strings them
//! together with the seed robot's parameters. [`cloud_io`] reads PCD and PLY files for
//! `rosie perceive` (through `rosie-cloud`) and writes the clusters.
//!
//! Why the pixel grid and not a kd-tree: the SR4000 frame is organised, so the points near a
//! pixel are the pixels near it. Looking at a 5 x 5 window is exact for every neighbour a kd-tree
//! radius search would return on a surface seen from the camera, and it costs a constant per
//! pixel with no tree to build. Unorganised clouds (from files) fall back to a voxel hash.

pub mod cloud_io;
pub mod clusters;
pub mod error;
pub mod gaussian;
pub mod jump_edges;
pub mod outline;
pub mod pipeline;
pub mod plane;
pub mod pose;

pub use cloud_io::{CloudFile, CloudIoError, ReadOptions, read_cloud, write_labelled_ply};
pub use error::PerceptionError;
pub use gaussian::ObjectGaussian;
pub use pipeline::{CloudView, Perception, PerceptionConfig, perceive, perceive_cloud};
pub use plane::{PlaneFit, TablePlane};
pub use pose::{camera_pose, nominal_camera_pose, pose_parts};
