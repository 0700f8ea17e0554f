//! The perception settings, their defaults and their check: one place that says, per field,
//! what it does, where its value comes from, and what a user may set it to.

use serde::{Deserialize, Serialize};

use super::error::PerceptionError;

/// Perception settings.
///
/// Where our defaults differ from the seed's, the field says why. Nothing is downsampled: every
/// pixel of the 176 x 144 frame is used. The segmentation's values (from `denoise_radius` to
/// `appendage_reach`) were chosen over the clutter benchmark's 120 frames (spread, 1-4 cm
/// clutter of 6 and 12 objects, touching pairs; camera 0.8-1.5 m, noise, calibration error and
/// variation on), never on one frame: the sweep, its command and the alternatives' figures are
/// in BENCHMARKS.md ("Perception in clutter").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionConfig {
    /// Half-width (pixels) of the edge-preserving range filter applied to organised frames
    /// first (`denoise.rs`); 0 turns it off (for a camera that filters on board, as the
    /// SR4000's `AM_DENOISE_ANF` mode does).
    pub denoise_radius: usize,
    /// The filter's range scale (m): a neighbour this much nearer or farther weighs (8/9)^2 of
    /// one at the same range, one three times as far off nothing (Tukey's biweight).
    pub denoise_range_sigma: f64,
    /// Jump-edge test: a neighbour pair whose difference is within this angle of the viewing
    /// ray is a depth discontinuity (docs/hardware.md: keep 10..170 degrees).
    pub jump_edge_min_angle_deg: f64,
    /// A pixel whose confidence is under this neither fits the plane nor links (0 turns it
    /// off; see `jump_edges::drop_low_confidence`); it may still join the object it touches
    /// (`attach.rs`). The camera's confidence falls as the expected spread of the pixel's range
    /// (its noise and the local variation of the range) grows; 0.2 is where that spread reaches
    /// 2 cm on the simulator's model of the map, `1 / (1 + spread² / (1 cm)²)`, the ±1 cm of
    /// the datasheet's accuracy
    /// (`perception_sim::the_confidence_threshold_keeps_object_surfaces_and_drops_mixed_pixels`
    /// measures it). On the real camera, check it against a frame.
    pub min_confidence: f64,
    /// Mixed-pixel test on the pixels above the table (organised frames): a pixel whose range
    /// lies between those of its two row (or column) neighbours while they are farther apart
    /// than `mixed_step`, and whose range does not go on at that slope beyond them, does not
    /// link (see `jump_edges::mixed_pixels` for why); it may still join the object it touches.
    pub drop_mixed_pixels: bool,
    /// The mixed-pixel test's step (m). 2 cm: at 1.5 cm the test also takes the noisy faces of
    /// far objects and splits them (BENCHMARKS.md).
    pub mixed_step: f64,
    /// Merge clusters that are one surface cut apart by pixels without a usable range (a
    /// saturated band across a face, a dropped join) or hidden behind something nearer (an
    /// occluder in front of the middle): organised frames only, see `gaps::bridge_gaps` for the
    /// test and what it can get wrong.
    pub bridge_gaps: bool,
    /// Fewest image rows and columns on which the two pieces must continue each other's local
    /// plane for [`PerceptionConfig::bridge_gaps`] to merge them (and more of them must agree
    /// than disagree). One line can be a coincidence of noise. Five, chosen on the clutter
    /// benchmark (BENCHMARKS.md): with three, the end of a lying roll and the face of a box
    /// 2 cm behind and beside it, two pixels apart across a jump edge, continued each other's
    /// plane on four lines and merged; five cost three objects in 794 (the sweep's
    /// `bridge_min_lines=3` row).
    pub bridge_min_lines: usize,
    /// RANSAC inlier distance (m). The seed used 0.03 m, 0.01-0.02 for a clean frame; 0.02 is
    /// 4 sigma of the SR4000's noise at table range.
    pub plane_threshold: f64,
    /// RANSAC three-point hypotheses drawn per frame (at least 1).
    pub ransac_iterations: usize,
    /// Points each RANSAC hypothesis is scored on (the winner is refined on all of them).
    pub ransac_score_sample: usize,
    /// Horizontal prior: the plane's normal may tilt this far from the robot's z axis.
    pub max_plane_tilt_deg: f64,
    /// Fewest inliers for a plane to count as the table.
    pub min_plane_inliers: usize,
    /// Seed of RANSAC's sampler: the same frame and seed always give the same plane.
    pub seed: u64,
    /// Points are objects from the plane's noise band ([`PerceptionConfig::noise_band`] times
    /// the fit's RMS) up, or from this height (m) if that is higher, so an object keeps its
    /// lowest visible points wherever the table's own noise allows: 1.2 cm on the simulator's
    /// frames (RMS about 4 mm), where a fixed cut was 1.5 cm (the seed kept 0.01-0.03 m).
    pub min_height: f64,
    /// The noise band above the plane, in RMS of the plane's inliers: 3, where a table pixel
    /// rises above it once in 700.
    pub noise_band: f64,
    /// ... up to this height (m).
    pub max_height: f64,
    /// Keep only clusters over the table's outline (the hull of the plane's inliers).
    pub table_outline: bool,
    /// Growth of the outline (m).
    pub outline_margin: f64,
    /// A cluster is an object on the table when at least this fraction of its points is over
    /// the outline.
    pub outline_min_fraction: f64,
    /// A cluster on the image border may instead come this close to the outline (m): the table
    /// in front of it can be out of view.
    pub outline_border_margin: f64,
    /// Clustering tolerance (m): two pixels within `grid_radius` of each other link when their
    /// points are nearer than this. The seed used 0.03 m with a radius search over unorganised
    /// points; on the pixel grid, with the range filter, neighbours on a surface are 4-12 mm
    /// apart (12 on a far top seen near grazing), and 1.5 cm keeps objects 1-2 cm apart from
    /// linking across the camera's two-pitch footprint, which 2 cm did not (BENCHMARKS.md).
    pub cluster_tolerance: f64,
    /// Neighbours on an organised frame link only when their difference is further than this
    /// from the viewing ray (see `clusters::GridLinks::min_angle`).
    pub link_min_angle_deg: f64,
    /// Half-width of the pixel window searched for neighbours (organised frames). 1, the eight
    /// neighbours: with the range filter, the pixels set aside (a third of a small object's at
    /// 1.3-1.5 m) no longer cut objects apart, and 2 (which bridges a set-aside pixel) merged
    /// more pairs 1-2 cm apart (BENCHMARKS.md) and looks at 24 neighbours instead of 8.
    pub grid_radius: usize,
    /// With `grid_radius` 2 or more, a link that skips pixels is refused when one of them sees
    /// farther than both its ends by more than this (m): the camera looks through a gap there,
    /// the table between two objects. (At the default radius of 1 no link skips a pixel.)
    pub gap_depth: f64,
    /// Half-width (pixels) of the window each pixel's normal is estimated in (organised
    /// frames; `surfaces.rs`).
    pub normal_radius: usize,
    /// Surface test (`surfaces.rs`): two neighbours are on one surface when each lies within
    /// this distance (m) of the other's tangent plane, along its viewing ray (twice that for a
    /// clearly convex pair, an edge of one object) ...
    pub surface_step: f64,
    /// ... and their normals do not turn toward each other (a concave crease, where two
    /// touching objects meet) by more than this angle (degrees).
    pub crease_deg: f64,
    /// A cluster is cut where its neck (the link weight across over the smaller side's width in
    /// pixels, the square root of a quarter of its summed link weights; `cuts.rs`) is under
    /// this; 0 cuts nothing.
    pub max_neck: f64,
    /// ... and both sides show the camera at least this area (m^2): 10 cm², set equal to the
    /// default bound of the appendage rule (`appendage_area`; the two are set apart), so that
    /// by default a piece is either small enough to join the cluster it touches or large enough
    /// to be cut off as an object (the settled seams then move a few pixels either way), under
    /// what the seed's objects show wherever they stand, unless another hides most of one. The
    /// teapot's spout seen side-on (7.5 x 2 cm) shows more than that; the valleys, the resting
    /// test and the settled seams keep it on its body as often as 15 cm² did, and where 10 cm²
    /// was chosen (3ac419b) 15 cm² kept a tape roll in the cluster of the shower gel 11 mm
    /// behind it (BENCHMARKS.md).
    pub min_object_area: f64,
    /// Weight of a link the surface test rejects, against 1 for one it accepts.
    pub rejected_link_weight: f64,
    /// Side (pixels) of the tiles the cut's surface patches are seeded in (`patches.rs`).
    pub patch_size: usize,
    /// Distance (m) over which a pixel's 3-D offset from a patch centre is weighed.
    pub patch_spread: f64,
    /// Angle (degrees) between a pixel's normal and a patch's mean normal that weighs as much in
    /// the pixel's choice of patch as a 3-D offset of `patch_spread` (`patches.rs`, after VCCS:
    /// the patches follow a crease instead of straddling it, so the valley test below sees two
    /// faces, not their blend); 0 weighs no normals, and an angle under 1 degree is refused (it
    /// would weigh normals over every offset). 13 was chosen on six sets of frames of the
    /// clutter benchmark and checked on three more (BENCHMARKS.md).
    pub patch_normal_deg: f64,
    /// Two of the cut's patches that meet in a valley with their planes more than this angle
    /// (degrees) apart (LCCP's convexity test, `convexity.rs`: where a can touches a box, the
    /// crease the pixel test cannot see) have every link between them weighed as a link the
    /// surface test rejects (`rejected_link_weight`, which so weighs both); 0 (and 180) weighs no
    /// valley, and so does a `patch_size` of 3 or less (no patch has the 12 pixels a plane is
    /// trusted on). 18 was chosen on the clutter benchmark (BENCHMARKS.md).
    pub patch_crease_deg: f64,
    /// No cut is made where one side rests on the other: its lowest point stands higher above
    /// the table than the other side's lowest by more than this share of the other side's
    /// height span (`cuts.rs`; a teapot's lid and shoulder on its body). The price: an object
    /// stacked on another is never cut from it (the seed's set has none), nor one standing
    /// right behind a shorter one and linked to it, seen only above it. 0.7 was chosen on the
    /// clutter benchmark (BENCHMARKS.md); 0 refuses every cut between sides that do not reach
    /// equally low, infinity refuses none.
    pub resting_share: f64,
    /// Where a cut parts a cluster, each pixel of the patches along it goes to the side whose
    /// patch plane it lies nearest (`seam.rs`), not with its whole patch: the patches straddle
    /// the contact, and a cut between whole patches runs up to half a patch off it.
    pub settle_seams: bool,
    /// No cut is made in a part of a cluster whose pixels lie on one cylinder of the seed's
    /// radii (1.5-6 cm) within this RMS distance (m): a paper towel lying on its side, narrowed
    /// by an object in front, is one object (`cylinder.rs`); 0 turns the test off. 4 mm, the
    /// camera's noise on a bright face at 1.3 m: over nine sets of the clutter benchmark it
    /// left a cup, the teapot or the towel in pieces in 60 frames, not 73, and found as many
    /// objects (3 mm: 64 frames; 5 and 6 mm: 58 and 57, but 4 and 10 objects fewer;
    /// BENCHMARKS.md).
    pub cylinder_rms: f64,
    /// A cluster showing the camera less than this area (m^2) joins the cluster it touches
    /// (a handle, a spout; `appendages.rs`) ...
    pub appendage_area: f64,
    /// ... when it has a pixel within this distance (m) of that cluster's.
    pub appendage_reach: f64,
    /// A cluster showing the camera less than this area (m^2) that stands on nothing joins the
    /// cluster it touches (`floating.rs`); 0 turns the rule off. 30 cm^2, a cup's top (a 6 cm
    /// circle, 28 cm^2): a piece larger than an object's top is an object. The figures below are
    /// over nine sets of the clutter benchmark, each setting changed alone (BENCHMARKS.md): with
    /// 20 or 40 cm^2, 1 object fewer is found and 82 or 81 frames are in pieces, against 82.
    pub floating_area: f64,
    /// Such a piece has every point at least this high (m) above the table: 2 cm, the table
    /// band (`plane_threshold`), so no point of it can be the table or touch it. 1.5 cm found
    /// 15 objects fewer, merged 1 pair more and split 3 touching pairs fewer; 2.5 and 3 cm left
    /// 1 and 6 frames more in pieces.
    pub floating_clearance: f64,
    /// ... and the camera sees a table point within this distance (m) of its centroid's foot:
    /// 1 cm, two to three pixels at the benchmark's range (1.5 cm found 2 objects fewer, 2 cm 6
    /// fewer and merged 3 pairs more) ...
    pub floating_foot: f64,
    /// ... among the pixels within this many of its pixel nearest its centroid: 25 (a point
    /// 10 cm up is about 20 pixels from its foot in the image, seen from 0.8 m at the
    /// benchmark's tilt; 8 left 13 frames more in pieces, 15 found 1 object fewer).
    pub floating_search: usize,
    /// Half-width (pixels) of the window in which a piece touches its body: 2, across the band
    /// of set-aside pixels a depth step leaves (1 left 6 frames more in pieces; 3 and 5 gave
    /// the same figures) ...
    pub floating_radius: usize,
    /// ... with a pixel within this distance (m) of the body's: 1.5 cm, the appendage rule's
    /// (`appendage_reach`). 2 and 3 cm leave 6 and 10 frames fewer in pieces, but merge 2 and 5
    /// pairs more 1 cm or more apart, which issue 12 asks none of.
    pub floating_reach: f64,
    /// Passes (each one pixel deep) in which the pixels of a face seen near grazing join the
    /// cluster whose surface they continue along a row or column (`grazing.rs`: a far box's
    /// side or top, whose pixels step 2-4 cm along the ray and link to nothing); 0 joins none.
    /// 8 covers the widest such face the benchmark's frames show; more found no more objects.
    pub grazing_passes: usize,
    /// Longest step (m) between two pixels of such a face: 4 cm, twice the mixed-pixel test's
    /// step, the steps of a face at a few degrees at 1.5 m (5 cm joined more pixels of what
    /// lies behind, and merged 2 pairs more over nine sets of frames).
    pub grazing_max_step: f64,
    /// A pixel with pixels of another cluster within this many pixels joins neither: 6 (over
    /// nine sets of frames 4 found 10 objects fewer and merged 5 pairs more, 8 found as many
    /// as 6; BENCHMARKS.md).
    pub grazing_exclusion: usize,
    /// Only pixels at least this confident join a face: under 0.05 the SR4000's pixel is mostly
    /// a mix with what lies behind it. Without the floor the growth took such pixels, whose
    /// noise-free point is metres behind, into the cluster of the object in front: as many
    /// objects found, but a Gaussian's mean up to 35 mm from its pixels' noise-free centroid,
    /// not 13 (BENCHMARKS.md).
    pub grazing_min_confidence: f64,
    /// Fewest points of an object (seed: 30).
    pub min_cluster_size: usize,
    /// Most points of an object; larger clusters are dropped (default: a whole frame, so none).
    pub max_cluster_size: usize,
    /// Occlusion flag: a pixel of something else within this many pixels (1..20) ...
    pub occlusion_window: usize,
    /// ... nearer to the camera by more than this (m).
    pub occlusion_jump: f64,
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        Self {
            denoise_radius: 2,
            denoise_range_sigma: 0.01,
            jump_edge_min_angle_deg: 10.0,
            min_confidence: 0.2,
            drop_mixed_pixels: true,
            mixed_step: 0.02,
            bridge_gaps: true,
            bridge_min_lines: 5,
            plane_threshold: 0.02,
            ransac_iterations: 200,
            ransac_score_sample: 1000,
            max_plane_tilt_deg: 15.0,
            min_plane_inliers: 500,
            seed: 1,
            min_height: 0.005,
            noise_band: 3.0,
            max_height: 0.6,
            table_outline: true,
            outline_margin: 0.02,
            outline_min_fraction: 0.1,
            outline_border_margin: 0.1,
            cluster_tolerance: 0.015,
            link_min_angle_deg: 15.0,
            grid_radius: 1,
            gap_depth: 0.01,
            normal_radius: 1,
            surface_step: 0.008,
            crease_deg: 30.0,
            max_neck: 1.0,
            min_object_area: 0.001,
            rejected_link_weight: 0.1,
            patch_size: 7,
            patch_spread: 0.01,
            patch_normal_deg: 13.0,
            patch_crease_deg: 18.0,
            resting_share: 0.7,
            settle_seams: true,
            cylinder_rms: 0.004,
            appendage_area: 0.001,
            appendage_reach: 0.015,
            floating_area: 0.003,
            floating_clearance: 0.02,
            floating_foot: 0.01,
            floating_search: 25,
            floating_radius: 2,
            floating_reach: 0.015,
            grazing_passes: 8,
            grazing_max_step: 0.04,
            grazing_exclusion: 6,
            grazing_min_confidence: 0.05,
            min_cluster_size: 30,
            max_cluster_size: 176 * 144,
            occlusion_window: 3,
            occlusion_jump: 0.03,
        }
    }
}

impl PerceptionConfig {
    /// The first unusable setting.
    pub fn check(&self) -> Result<(), PerceptionError> {
        let bad = |field: &'static str, reason: &str| {
            Err(PerceptionError::BadConfig {
                field,
                reason: reason.to_string(),
            })
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        let pixels = |v: usize, most: usize| (1..=most).contains(&v);
        if self.denoise_radius > 5 || !pos(self.denoise_range_sigma) {
            return bad(
                "denoise_radius",
                "must be 0..5 pixels, with a positive denoise_range_sigma",
            );
        }
        if !(0.0..90.0).contains(&self.jump_edge_min_angle_deg) {
            return bad("jump_edge_min_angle_deg", "must be in 0..90");
        }
        if !(0.0..1.0).contains(&self.min_confidence) {
            return bad("min_confidence", "must be in 0..1");
        }
        if !pos(self.mixed_step) {
            return bad("mixed_step", "must be positive");
        }
        if !pos(self.plane_threshold) {
            return bad("plane_threshold", "must be positive");
        }
        if self.ransac_iterations == 0 || self.ransac_score_sample < 3 {
            return bad(
                "ransac_iterations",
                "needs at least one iteration on 3 points",
            );
        }
        if !(0.0..90.0).contains(&self.max_plane_tilt_deg) {
            return bad("max_plane_tilt_deg", "must be in 0..90");
        }
        if !(self.min_height.is_finite() && self.max_height > self.min_height) {
            return bad("min_height", "must be finite and below max_height");
        }
        if !nonneg(self.noise_band) {
            return bad("noise_band", "must be 0 or more");
        }
        if !pos(self.cluster_tolerance) {
            return bad("cluster_tolerance", "must be positive");
        }
        if !pixels(self.grid_radius, 10) {
            return bad("grid_radius", "must be 1..10 pixels");
        }
        if !pos(self.gap_depth) {
            return bad("gap_depth", "must be positive");
        }
        if !pixels(self.normal_radius, 5) {
            return bad("normal_radius", "must be 1..5 pixels");
        }
        if !pos(self.surface_step) {
            return bad("surface_step", "must be positive");
        }
        if !(0.0..=180.0).contains(&self.crease_deg) {
            return bad("crease_deg", "must be in 0..180");
        }
        if !nonneg(self.max_neck) {
            return bad("max_neck", "must be 0 or more");
        }
        if !nonneg(self.min_object_area) {
            return bad("min_object_area", "must be 0 or more");
        }
        if !(self.rejected_link_weight > 0.0 && self.rejected_link_weight <= 1.0) {
            return bad("rejected_link_weight", "must be in (0, 1]");
        }
        if !pixels(self.patch_size, 20) || !pos(self.patch_spread) {
            return bad(
                "patch_size",
                "must be 1..20 pixels, with a positive patch_spread",
            );
        }
        if !(self.patch_normal_deg == 0.0 || (1.0..=90.0).contains(&self.patch_normal_deg)) {
            return bad("patch_normal_deg", "must be 0 (no normals) or in 1..90");
        }
        if !(0.0..=180.0).contains(&self.patch_crease_deg) {
            return bad("patch_crease_deg", "must be in 0..180");
        }
        if self.resting_share.is_nan() || self.resting_share < 0.0 {
            return bad("resting_share", "must be 0 or more");
        }
        if !(self.appendage_area.is_finite()
            && self.appendage_area >= 0.0
            && pos(self.appendage_reach))
        {
            return bad(
                "appendage_area",
                "must be 0 or more, with a positive appendage_reach",
            );
        }
        if !nonneg(self.floating_area) {
            return bad("floating_area", "must be 0 or more");
        }
        if !nonneg(self.floating_clearance) {
            return bad("floating_clearance", "must be 0 or more");
        }
        if !pos(self.floating_foot) {
            return bad("floating_foot", "must be positive");
        }
        if !pixels(self.floating_search, 50) {
            return bad("floating_search", "must be 1..50 pixels");
        }
        if !pixels(self.floating_radius, 10) || !pos(self.floating_reach) {
            return bad(
                "floating_radius",
                "must be 1..10 pixels, with a positive floating_reach",
            );
        }
        if !nonneg(self.cylinder_rms) {
            return bad("cylinder_rms", "must be 0 or more");
        }
        if !pos(self.grazing_max_step) {
            return bad("grazing_max_step", "must be positive");
        }
        if self.grazing_passes > 100 {
            return bad("grazing_passes", "must be at most 100");
        }
        if self.grazing_exclusion > 20 {
            return bad("grazing_exclusion", "must be at most 20 pixels");
        }
        if !(0.0..1.0).contains(&self.grazing_min_confidence) {
            return bad("grazing_min_confidence", "must be in 0..1");
        }
        if self.min_cluster_size == 0 || self.max_cluster_size < self.min_cluster_size {
            return bad(
                "min_cluster_size",
                "must be at least 1 and at most max_cluster_size",
            );
        }
        if self.bridge_min_lines == 0 {
            return bad("bridge_min_lines", "must be at least 1");
        }
        if !pixels(self.occlusion_window, 20) {
            return bad("occlusion_window", "must be 1..20 pixels");
        }
        if !(self.outline_margin.is_finite() && self.occlusion_jump.is_finite()) {
            return bad("outline_margin", "must be finite");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_each_bound_is_checked() {
        assert!(PerceptionConfig::default().check().is_ok());
        let bad: [fn(&mut PerceptionConfig); 45] = [
            |c| c.denoise_radius = 6,
            |c| c.denoise_range_sigma = 0.0,
            |c| c.mixed_step = f64::NAN,
            |c| c.noise_band = -1.0,
            |c| c.grid_radius = 0,
            |c| c.grid_radius = 11,
            |c| c.gap_depth = 0.0,
            |c| c.normal_radius = 6,
            |c| c.crease_deg = 181.0,
            |c| c.max_neck = f64::INFINITY,
            |c| c.rejected_link_weight = 0.0,
            |c| c.patch_size = 21,
            |c| c.patch_spread = -0.01,
            |c| c.patch_normal_deg = f64::NAN,
            |c| c.patch_normal_deg = -1.0,
            |c| c.patch_normal_deg = 91.0,
            |c| c.patch_normal_deg = 0.01,
            |c| c.patch_crease_deg = f64::NAN,
            |c| c.patch_crease_deg = -1.0,
            |c| c.patch_crease_deg = 181.0,
            |c| c.resting_share = f64::NAN,
            |c| c.resting_share = -0.1,
            |c| c.appendage_reach = 0.0,
            |c| c.floating_area = f64::NAN,
            |c| c.floating_area = -0.001,
            |c| c.floating_clearance = f64::NAN,
            |c| c.floating_foot = f64::NAN,
            |c| c.floating_foot = -0.01,
            |c| c.floating_reach = 0.0,
            |c| c.floating_clearance = -0.01,
            |c| c.floating_foot = 0.0,
            |c| c.floating_search = 0,
            |c| c.floating_search = 51,
            |c| c.floating_radius = 0,
            |c| c.floating_radius = 11,
            |c| c.floating_reach = f64::NAN,
            |c| c.cylinder_rms = -0.001,
            |c| c.cylinder_rms = f64::NAN,
            |c| c.grazing_max_step = 0.0,
            |c| c.grazing_max_step = f64::NAN,
            |c| c.grazing_passes = 101,
            |c| c.grazing_exclusion = 21,
            |c| c.grazing_min_confidence = 1.0,
            |c| c.occlusion_window = 0,
            |c| c.occlusion_window = usize::MAX,
        ];
        for (k, change) in bad.iter().enumerate() {
            let mut c = PerceptionConfig::default();
            change(&mut c);
            assert!(c.check().is_err(), "setting {k} passed");
        }
        let good: [fn(&mut PerceptionConfig); 13] = [
            |c| c.denoise_radius = 0,
            |c| c.grid_radius = 10,
            |c| c.max_neck = 0.0,
            |c| c.rejected_link_weight = 1.0,
            |c| c.patch_size = 1,
            |c| c.appendage_area = 0.0,
            |c| c.grazing_passes = 0,
            |c| c.cylinder_rms = 0.0,
            |c| c.grazing_exclusion = 0,
            |c| c.floating_area = 0.0,
            |c| c.floating_clearance = 0.0,
            |c| c.floating_search = 50,
            |c| c.floating_radius = 10,
        ];
        for (k, change) in good.iter().enumerate() {
            let mut c = PerceptionConfig::default();
            change(&mut c);
            assert!(c.check().is_ok(), "setting {k} refused");
        }
    }
}
