//! How much of an object the camera saw, per Gaussian: a mean and covariance fitted to 40 points
//! of a can's rim is not the can, and the grasp planner and the supervisor need to know which
//! Gaussians rest on little. The fit's quality is the point count, the fraction of the cluster's
//! image silhouette that the cluster fills ([`visible_fraction`]), and the flags the extent may
//! be cut by (the image border, a nearer occluder); [`FitQuality`] gathers them.
//!
//! Why a silhouette fill: where the camera dropped pixels inside an object's image (a saturated
//! band, dark print, grazing faces) or something nearer covers part of it, the cluster has holes
//! and notches, and its covariance describes the pieces that were left. The silhouette is taken
//! per image row (the span between a row's leftmost and rightmost cluster pixel), which costs one
//! pass and sees the holes a row crosses; a concave object (a mug's handle with the table seen
//! through it) fills less than 1 for a reason that is the object's own, so the figure is a cue,
//! not a verdict.

use serde::{Deserialize, Serialize};

use super::gaussian::ObjectGaussian;

/// The quality of one object's Gaussian fit, as `rosie perceive` prints it per object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitQuality {
    /// Points the Gaussian was fitted to.
    pub points: usize,
    /// Of the pixels inside the cluster's image silhouette, the fraction that belong to the
    /// cluster (see [`visible_fraction`]); 1 on unorganised clouds, which have no image.
    pub visible_fraction: f64,
    /// A cluster pixel lies on the image border: the object may go on outside the view.
    pub touches_border: bool,
    /// A cluster pixel borders something nearer to the camera: part of the object is hidden.
    pub occluded: bool,
}

impl ObjectGaussian {
    /// What the fit rests on: its points, the silhouette it fills, and its extent flags.
    pub fn quality(&self) -> FitQuality {
        FitQuality {
            points: self.count,
            visible_fraction: self.visible_fraction,
            touches_border: self.touches_border,
            occluded: self.occluded,
        }
    }
}

/// The fraction of the cluster's image silhouette that the cluster fills, on an organised frame
/// `width` pixels wide: per image row, the silhouette is the span from the row's leftmost to its
/// rightmost `members` pixel, and the result is the members over the pixels of all spans. 1 for
/// a cluster without holes or notches across its rows, less where pixels inside it were dropped
/// or belong to something else (an occluder, the table seen through a handle). 1 for an empty
/// cluster or `width` 0 (nothing to measure). `members` are distinct pixel indices.
pub fn visible_fraction(members: &[u32], width: usize) -> f64 {
    if members.is_empty() || width == 0 {
        return 1.0;
    }
    // Pixel indices in increasing order are the pixels row by row, each row left to right:
    // members in that order (as the pipeline gives them) are read as they are, others sorted.
    let sorted;
    let pixels = if members.is_sorted() {
        members
    } else {
        let mut m = members.to_vec();
        m.sort_unstable();
        sorted = m;
        &sorted[..]
    };
    let mut span = 0usize;
    let mut k = 0;
    while k < pixels.len() {
        let first = pixels[k] as usize;
        let row_end = (first / width + 1) * width;
        let mut last = first;
        while k < pixels.len() && (pixels[k] as usize) < row_end {
            last = pixels[k] as usize;
            k += 1;
        }
        span += last - first + 1;
    }
    (members.len() as f64 / span as f64).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_rectangle_fills_its_silhouette_and_a_holed_one_does_not() {
        // 10 pixels wide; rows 1..4, columns 2..6 (4 x 4 = 16 pixels).
        let full: Vec<u32> = (1..5)
            .flat_map(|v| (2..6).map(move |u| v * 10 + u))
            .collect();
        assert_eq!(visible_fraction(&full, 10), 1.0);
        // The same with a 2 x 2 hole in the middle: 12 of 16.
        let holed: Vec<u32> = full
            .iter()
            .copied()
            .filter(|i| !matches!(i, 23 | 24 | 33 | 34))
            .collect();
        assert_eq!(visible_fraction(&holed, 10), 0.75);
        // A notch at a row's end shortens that row's span instead: still full.
        let notched: Vec<u32> = full.iter().copied().filter(|&i| i != 15).collect();
        assert_eq!(visible_fraction(&notched, 10), 1.0);
        // Order does not matter.
        let mut reversed = holed.clone();
        reversed.reverse();
        assert_eq!(visible_fraction(&reversed, 10), 0.75);
    }

    #[test]
    fn a_gaussian_written_before_the_field_existed_reads_as_fully_visible() {
        let old = r#"{"mean":[0.6,0.0,0.8],"covariance":[0,0,0,0,0,0,0,0,0],"count":40,
                      "frame":"robot_base","touches_border":false,"occluded":true}"#;
        let g: ObjectGaussian = serde_json::from_str(old).unwrap();
        assert_eq!(g.visible_fraction, 1.0);
        let q = g.quality();
        assert_eq!((q.points, q.occluded, q.touches_border), (40, true, false));
    }

    #[test]
    fn nothing_to_measure_is_one() {
        assert_eq!(visible_fraction(&[], 10), 1.0);
        assert_eq!(visible_fraction(&[3, 4], 0), 1.0);
    }
}
