//! `rosie sim ...`: looking at the simulated world, so a person can see what the robot sees.
//!
//! - `rosie sim frame`: one SR4000 frame of a scene file or a Table-I object on the table, saved
//!   as a point cloud (PLY or PCD) and depth and amplitude PNGs.
//! - `rosie sim scene`: a picture of the scene, optionally with that frame drawn in.
//! - `rosie sim objects`: the Table-I library that scenes can name.

use std::path::PathBuf;

use rosie_sim::export::CloudFormat;
use rosie_sim::picture::Viewpoint;
use rosie_sim::tools;

/// Where the scene comes from.
#[derive(clap::Args, Debug)]
pub struct SceneSource {
    /// A scene file (YAML).
    #[arg(long, conflicts_with = "object")]
    pub scene: Option<PathBuf>,
    /// A Table-I library object on the default table (default: white_porcelain_cup).
    #[arg(long)]
    pub object: Option<String>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Format {
    Ply,
    Pcd,
}

#[derive(clap::Subcommand, Debug)]
pub enum SimCommand {
    /// Save one camera frame as a point cloud plus depth and amplitude PNGs.
    Frame {
        #[command(flatten)]
        source: SceneSource,
        /// Directory to write into.
        #[arg(long, default_value = ".")]
        out: PathBuf,
        /// File name stem (default: the object's or the scene file's name).
        #[arg(long)]
        name: Option<String>,
        #[arg(long, value_enum, default_value = "ply")]
        format: Format,
        /// Upscale the PNGs this many times (1-8).
        #[arg(long, default_value_t = 3)]
        scale: usize,
    },
    /// Render a picture of the scene.
    Scene {
        #[command(flatten)]
        source: SceneSource,
        /// The PNG to write.
        #[arg(long, default_value = "scene.png")]
        out: PathBuf,
        /// Draw the camera's points in, where the robot believes its camera is.
        #[arg(long)]
        with_frame: bool,
        #[arg(long, default_value_t = 960)]
        width: usize,
        #[arg(long, default_value_t = 640)]
        height: usize,
    },
    /// List the Table-I objects scenes can name.
    Objects,
}

pub fn run(cmd: SimCommand) -> Result<(), Box<dyn std::error::Error>> {
    match cmd {
        SimCommand::Frame {
            source,
            out,
            name,
            format,
            scale,
        } => {
            let scene = tools::scene_from(source.scene.as_deref(), source.object.as_deref())?;
            let stem = name.unwrap_or_else(|| stem_of(&source));
            let format = match format {
                Format::Ply => CloudFormat::Ply,
                Format::Pcd => CloudFormat::Pcd,
            };
            let files = tools::save_frame(&scene, source.seed, &out, &stem, format, scale)?;
            println!(
                "{} ({} of {} pixels returned)\n{}\n{}",
                files.cloud.display(),
                files.valid_pixels,
                176 * 144,
                files.depth.display(),
                files.amplitude.display()
            );
        }
        SimCommand::Scene {
            source,
            out,
            with_frame,
            width,
            height,
        } => {
            if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
                return Err("picture size must be 16..4096 pixels a side".into());
            }
            let scene = tools::scene_from(source.scene.as_deref(), source.object.as_deref())?;
            let view = Viewpoint {
                width,
                height,
                ..Viewpoint::default()
            };
            tools::save_picture(&scene, source.seed, &out, with_frame, &view)?;
            println!("{}", out.display());
        }
        SimCommand::Objects => {
            for o in rosie_sim::library::table1() {
                println!(
                    "{:22} mass {:5.2} kg  friction {:4.2}  reflectivity {:4.2}",
                    o.name, o.mass, o.friction, o.reflectivity
                );
            }
        }
    }
    Ok(())
}

fn stem_of(source: &SceneSource) -> String {
    match (&source.scene, &source.object) {
        (Some(p), _) => p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "frame".into()),
        (None, Some(o)) => o.clone(),
        (None, None) => "white_porcelain_cup".into(),
    }
}
