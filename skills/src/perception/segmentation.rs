//! Objects on an organised frame: surface regions grown on the pixel grid, then the pieces of
//! one object joined.
//!
//! 1. Each pixel above the table that may link (the *core*: valid, confident, not mixed) gets a
//!    normal (`surfaces::normals`).
//! 2. Regions grow over links that pass the euclidean test of `clusters.rs` (within the
//!    tolerance, not along the viewing ray) *and* the surface test (`surfaces::SurfaceTest`: no
//!    depth step, no concave crease), so objects a centimetre apart or touching at a crease come
//!    apart wherever their distance alone would join them.
//! 3. Regions of one object join by what their boundary looks like (`regions.rs`): pieces
//!    of one surface, and a handle, a spout or a lid with its body.
//! 4. Clusters of fewer than `min_size` or more than `max_size` pixels are dropped.
//!
//! Pixels left out of the core join the object they touch afterwards (`attach.rs`).

use super::regions::{Joins, RegionSettings, angular_pitch, join_regions};
use super::clusters::{GridLinks, grid_clusters_where};
use super::plane::TablePlane;
use super::surfaces::{SurfaceTest, normals};

/// Settings of [`segment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSettings {
    /// The euclidean links.
    pub links: GridLinks,
    /// Half-width (pixels) of the window a normal is estimated in.
    pub normal_radius: usize,
    /// Largest step (m) of a link off the other pixel's tangent plane.
    pub step: f64,
    /// Largest angle (rad) between the normals of a concave link.
    pub crease: f64,
    /// Largest visible area (m^2) of a piece that joins the body it touches.
    pub appendage_area: f64,
    /// Regions of fewer pixels join their best-linked neighbour.
    pub tiny: usize,
    /// Largest step (m) between the boundary planes of two regions of one surface.
    pub region_step: f64,
    /// Largest angle (rad) between the boundary planes of two regions meeting concavely.
    pub region_crease: f64,
    /// Half-width (pixels) of the band along a boundary its planes are fitted to.
    pub band: usize,
    /// Fewest pixels of an object.
    pub min_size: usize,
    /// Most pixels of an object.
    pub max_size: usize,
}

/// What [`segment`] found: the objects' pixels (sorted), the pixels that linked (the core with
/// a normal), and how many pieces were joined.
pub struct Segments {
    /// Pixel indices of each object.
    pub clusters: Vec<Vec<u32>>,
    /// Pixels that took part in linking.
    pub linked: Vec<bool>,
    /// Regions joined to another, by rule.
    pub joined: Joins,
}

/// Segments the `core` pixels of an organised `width` x `height` frame (`points` in the robot
/// frame) standing on `plane`.
pub fn segment(
    points: &[[f32; 3]],
    core: &[bool],
    width: usize,
    height: usize,
    plane: &TablePlane,
    s: &SegmentSettings,
) -> Segments {
    let viewpoint = s.links.viewpoint;
    let normal = normals(points, core, width, height, s.links.tolerance, viewpoint, s.normal_radius);
    let linked: Vec<bool> = (0..points.len())
        .map(|i| core[i] && normal[i][0].is_finite())
        .collect();
    let test = SurfaceTest::new(viewpoint, s.step, s.crease);
    let regions = grid_clusters_where(
        points,
        &linked,
        width,
        height,
        &s.links,
        1,
        usize::MAX,
        |i, j| test.accepts(points, &normal, i, j),
    );
    let pitch = angular_pitch(points, width, height, viewpoint).unwrap_or(0.0);
    if let Some(path) = std::env::var_os("SEG_DUMP") {
        let mut lab = vec![u32::MAX; points.len()];
        for (k, m) in regions.iter().enumerate() {
            for &i in m {
                lab[i as usize] = k as u32;
            }
        }
        let bytes: Vec<u8> = lab.iter().flat_map(|l| l.to_le_bytes()).collect();
        std::fs::write(path, bytes).ok();
    }
    if std::env::var_os("SEG_DEBUG").is_some() {
        let mut sizes: Vec<usize> = regions.iter().map(Vec::len).collect();
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        eprintln!("pitch {pitch:.5}; {} regions: {:?}", sizes.len(), &sizes[..sizes.len().min(40)]);
    }
    let (mut clusters, joined) = join_regions(
        points,
        &regions,
        width,
        height,
        plane,
        &RegionSettings {
            radius: s.links.radius,
            tolerance: s.links.tolerance,
            min_angle: s.links.min_angle,
            viewpoint,
            pitch,
            tiny: s.tiny,
            step: s.region_step,
            crease: s.region_crease,
            appendage_area: s.appendage_area,
            band: s.band,
        },
    );
    if std::env::var_os("SEG_DEBUG").is_some() {
        let mut sizes: Vec<usize> = clusters.iter().map(Vec::len).collect();
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        eprintln!("joined {joined:?}; {} clusters: {:?}", sizes.len(), &sizes[..sizes.len().min(40)]);
    }
    clusters.retain(|m| (s.min_size..=s.max_size).contains(&m.len()));
    Segments {
        clusters,
        linked,
        joined,
    }
}
