//! `rosie perceive FILE`: the perception of `rosie-skills` on a point-cloud file (PCD, organised
//! or not, ascii, binary or binary_compressed; PLY), so users can try it on their own captures
//! and compare it with other tools. Prints the table plane and one Gaussian per object as JSON on
//! stdout; with `--clusters OUT.ply`, writes the points coloured by cluster (table grey). Files
//! larger than `--max-bytes` (1 GiB) are refused, as is anything that is not a regular file
//! (`/dev/zero`, a FIFO), with an error rather than a wait or a full memory.
//!
//! The camera pose (the sensor frame in the robot base) comes from `--pose`, from `--pan-tilt`
//! (the nominal robot's head at those angles), or from the file (PCD `VIEWPOINT`), in that order.
//! A VIEWPOINT that is the identity (`0 0 0 1 0 0 0`, PCD's default, which tools write when they
//! know no pose) is refused rather than used: it would put the camera at the robot base's origin
//! looking along its x axis, and perception would answer for a scene that is not there. The
//! error says so and gives the fix (`--pose 0 0 0 1 0 0 0` when the points really are in the
//! robot base).
//!
//! The JSON has a `warnings` array (always present, empty when nothing is suspect): what in the
//! result is probably wrong (a tilted table, an object the size of the table, nothing found, a
//! clustering tolerance under the camera's point spacing), each with its `kind`, a `message` and
//! its numbers; each is also printed to stderr as `warning: FILE: MESSAGE`. The exit status stays
//! 0 with warnings: they are results that may be wrong, not failures to give one (a script that
//! must not go on with them reads the array). Each object carries its fit's `quality` (points,
//! the fraction of its image silhouette it fills, the border and occlusion flags).
//!
//! With `--picture OUT.png` (organised clouds only), the frame's image is written with each
//! object's pixels in its colour (`perceive_picture.rs`).

use crate::output::{errln, outln};
use std::path::PathBuf;
use std::process::ExitCode;

use rosie_skills::perception::{
    CloudFile, CloudIoError, CloudView, PerceptionConfig, ReadOptions, camera_in_robot_base,
    nominal_camera_in_robot_base, perceive_cloud, pose_parts, write_labelled_ply,
};

use super::perceive_picture;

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
    /// Write the frame's image, each cluster's pixels tinted its colour, to this PNG file
    /// (organised clouds only).
    #[arg(long)]
    pub picture: Option<PathBuf>,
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

/// Why the command has no camera pose: none given and none usable in the file.
#[derive(Debug, thiserror::Error)]
pub enum NoPose {
    /// The file's VIEWPOINT is the identity, PCD's default.
    #[error(
        "{file}: no camera pose: the file's VIEWPOINT is the identity ({values}), PCD's \
         default, which does not place the camera; give --pose TX TY TZ QW QX QY QZ or \
         --pan-tilt PAN TILT (--pose 0 0 0 1 0 0 0 if the points really are in the robot base)"
    )]
    IdentityViewpoint {
        /// The file.
        file: String,
        /// The VIEWPOINT line's numbers as written.
        values: String,
    },
    /// The file has no VIEWPOINT line (or is a PLY, which has none).
    #[error(
        "{file}: no camera pose: give --pose TX TY TZ QW QX QY QZ or --pan-tilt PAN TILT (the \
         file has no VIEWPOINT line{ply})"
    )]
    NoViewpoint {
        /// The file.
        file: String,
        /// `"; PLY files never have one"` for a PLY, else empty.
        ply: &'static str,
    },
}

impl NoPose {
    fn of(file: &std::path::Path, cloud: &CloudFile) -> Self {
        let name = file.display().to_string();
        match cloud.viewpoint_values {
            Some(v) => NoPose::IdentityViewpoint {
                file: name,
                values: v.map(|x| x.to_string()).join(" "),
            },
            None => NoPose::NoViewpoint {
                file: name,
                ply: if file
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("ply"))
                {
                    "; PLY files never have one"
                } else {
                    ""
                },
            },
        }
    }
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
        (None, None, None) => return Err(NoPose::of(&args.file, &cloud).into()),
    };
    if args.picture.is_some() {
        // Refused before the work, not after it.
        perceive_picture::scale_for(cloud.width, cloud.height)?;
    }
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
    if let Some(path) = &args.picture {
        perceive_picture::write_picture(path, &cloud, &out.labels)?;
    }
    let mut warnings = Vec::with_capacity(out.warnings.len());
    for w in &out.warnings {
        errln!("warning: {}: {w}", args.file.display());
        let mut v = serde_json::to_value(w)?;
        if let Some(fields) = v.as_object_mut() {
            fields.insert("message".into(), w.to_string().into());
        }
        warnings.push(v);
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
            "quality": g.quality(),
        })).collect::<Vec<_>>(),
        "warnings": warnings,
    });
    outln!("{}", serde_json::to_string_pretty(&json)?)?;
    Ok(ExitCode::SUCCESS)
}
