//! Point-cloud files for `rosie perceive`: reading is `rosie-cloud`'s (PCD and PLY, hardened
//! against hostile files), re-exported here under the names perception has always used; what
//! stays is the one thing only perception knows, which of its labels means what when the
//! clusters are written as a coloured PLY.

use std::path::Path;

use rosie_cloud::PointLabel;
pub use rosie_cloud::{
    CloudFile, ReadError as CloudIoError, ReadOptions, WriteError, object_colour, read_cloud,
};

use super::pipeline::{LABEL_INVALID, LABEL_NONE, LABEL_TABLE};

/// Write `points` (any frame) as an ASCII PLY coloured by `labels` (the pipeline's: object
/// index, [`LABEL_TABLE`] grey, [`LABEL_NONE`] dark), leaving out [`LABEL_INVALID`] points and
/// points without coordinates.
pub fn write_labelled_ply(
    path: &Path,
    points: &[[f32; 3]],
    labels: &[u32],
) -> Result<(), WriteError> {
    let labels: Vec<PointLabel> = labels
        .iter()
        .map(|&l| match l {
            LABEL_INVALID => PointLabel::Omit,
            LABEL_TABLE => PointLabel::Support,
            LABEL_NONE => PointLabel::Unassigned,
            k => PointLabel::Object(k),
        })
        .collect();
    rosie_cloud::write_labelled_ply(
        path,
        points,
        &labels,
        "rosie perceive: clusters coloured, table grey",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perception_labels_become_colours_and_invalid_points_are_left_out() {
        let path = std::env::temp_dir().join(format!("rosie-labels-{}.ply", std::process::id()));
        let points = [
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [2.0, 0.0, 1.0],
            [3.0, 0.0, 1.0],
        ];
        write_labelled_ply(&path, &points, &[2, LABEL_TABLE, LABEL_INVALID, LABEL_NONE]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let body: Vec<&str> = text.split("end_header\n").nth(1).unwrap().lines().collect();
        assert_eq!(
            body,
            [
                "0 0 1 255 225 25 2",
                "1 0 1 150 150 150 -1",
                "3 0 1 60 60 60 -1"
            ]
        );
        let _ = std::fs::remove_file(path);
    }
}
