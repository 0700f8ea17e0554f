//! `rosie perceive FILE`: the perception of `rosie-skills` on a point-cloud file (PCD, organised
//! or not, ascii, binary or binary_compressed; PLY), so users can try it on their own captures
//! and compare it with other tools. Prints the table plane and one Gaussian per object as JSON on
//! stdout; with `--clusters OUT.ply`, writes the points coloured by cluster (table grey). Files
//! larger than `--max-bytes` (1 GiB) are refused, as is anything that is not a regular file
//! (`/dev/zero`, a FIFO), with an error rather than a wait or a full memory.
//!
//! The camera pose (the sensor frame in the robot base) comes from `--pose`, from `--pan-tilt`
//! (the nominal robot's head at those angles), or from the file (PCD `VIEWPOINT`), in that order.

use crate::output::outln;
use std::path::PathBuf;
use std::process::ExitCode;

use rosie_skills::perception::{
    CloudIoError, CloudView, PerceptionConfig, ReadOptions, camera_in_robot_base,
    nominal_camera_in_robot_base, perceive_cloud, pose_parts, write_labelled_ply,
};

/// Arguments of `rosie perceive`.
#[derive(clap::Args, Debug)]
pub struct PerceiveArgs {
    /// The point cloud (.pcd or .ply), points in the camera (sensor) frame.
    pub file: PathBuf,
    /// Camera pose in the robot base: TX TY TZ QW QX QY QZ (m, unit quaternion).
    #[arg(long, num_args = 7, value_names = ["TX", "TY", "TZ", "QW", "QX", "QY", "QZ"], allow_negative_numbers = true)]
    pub pose: Option<Vec<f64>>,
    /// Camera pose of the nominal robot at these pan and tilt angles (rad).
    #[arg(long, num_args = 2, value_names = ["PAN", "TILT"], conflicts_with = "pose", allow_negative_numbers = true)]
    pub pan_tilt: Option<Vec<f64>>,
    /// Write the points, coloured by cluster, to this PLY file (robot base frame).
    #[arg(long)]
    pub clusters: Option<PathBuf>,
    /// Perception settings as JSON (any subset of the fields of `PerceptionConfig`).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Clustering tolerance (m), overriding the config.
    #[arg(long)]
    pub cluster_tolerance: Option<f64>,
    /// Fewest points of an object, overriding the config.
    #[arg(long)]
    pub min_cluster_size: Option<usize>,
    /// Plane distance threshold (m), overriding the config.
    #[arg(long)]
    pub plane_threshold: Option<f64>,
    /// Refuse cloud files larger than this many bytes.
    #[arg(long, default_value_t = ReadOptions::default().max_bytes)]
    pub max_bytes: u64,
}

/// Run `rosie perceive`.
pub fn run(args: PerceiveArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let mut config: PerceptionConfig = match &args.config {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?
        }
        None => PerceptionConfig::default(),
    };
    if let Some(v) = args.cluster_tolerance {
        config.cluster_tolerance = v;
    }
    if let Some(v) = args.min_cluster_size {
        config.min_cluster_size = v;
    }
    if let Some(v) = args.plane_threshold {
        config.plane_threshold = v;
    }
    let options = ReadOptions {
        max_bytes: args.max_bytes,
    };
    let cloud = options.read(&args.file).map_err(|e| match e {
        CloudIoError::TooLarge { .. } => format!("{e} (--max-bytes raises the limit)").into(),
        e => Box::<dyn std::error::Error>::from(e),
    })?;
    let (pose, source) = match (&args.pose, &args.pan_tilt, &cloud.viewpoint) {
        (Some(p), _, _) => (
            camera_in_robot_base([p[0], p[1], p[2]], [p[3], p[4], p[5], p[6]])?,
            "--pose",
        ),
        (None, Some(pt), _) => (nominal_camera_in_robot_base(pt[0], pt[1]), "--pan-tilt"),
        (None, None, Some(v)) => (*v, "VIEWPOINT"),
        (None, None, None) => {
            return Err(format!(
                "{}: no camera pose: give --pose TX TY TZ QW QX QY QZ or --pan-tilt PAN TILT \
                 (the file has no VIEWPOINT)",
                args.file.display()
            )
            .into());
        }
    };
    let view = CloudView {
        points: &cloud.points,
        confidence: cloud.confidence.as_deref(),
        width: cloud.width,
        height: cloud.height,
    };
    let out = perceive_cloud(view, &pose, &config)?;
    if let Some(path) = &args.clusters {
        let base: Vec<[f32; 3]> = cloud
            .points
            .iter()
            .map(|p| {
                let q = pose.transform_point(&[p[0] as f64, p[1] as f64, p[2] as f64].into());
                [q.x as f32, q.y as f32, q.z as f32]
            })
            .collect();
        write_labelled_ply(path, &base, &out.labels)?;
    }
    let (t, q) = pose_parts(&pose);
    let plane = &out.plane;
    let json = serde_json::json!({
        "file": args.file.display().to_string(),
        "points": cloud.points.len(),
        "organised": view.organised(),
        "width": cloud.width,
        "height": cloud.height,
        "valid_points": out.valid_points,
        "camera_in_robot_base": { "source": source, "translation": t, "quaternion_wxyz": q },
        "plane": {
            "normal": [plane.plane.normal.x, plane.plane.normal.y, plane.plane.normal.z],
            "offset": plane.plane.offset,
            "height_at_origin": plane.plane.z_at(0.0, 0.0),
            "inliers": plane.inliers,
            "inlier_fraction": plane.inlier_fraction,
            "rms": plane.rms,
            "tilt_rad": plane.tilt,
        },
        "objects": out.objects.iter().map(|g| serde_json::json!({
            "mean": [g.mean.x, g.mean.y, g.mean.z],
            "covariance": (0..3).map(|r| [g.covariance[(r, 0)], g.covariance[(r, 1)], g.covariance[(r, 2)]]).collect::<Vec<_>>(),
            "count": g.count,
            "frame": g.frame,
            "touches_border": g.touches_border,
            "occluded": g.occluded,
        })).collect::<Vec<_>>(),
    });
    outln!("{}", serde_json::to_string_pretty(&json)?)?;
    Ok(ExitCode::SUCCESS)
}
