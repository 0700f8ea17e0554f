//! The points of a cloud coloured by what they were found to be, as a PLY a person opens in
//! MeshLab or CloudCompare to see the clusters: each object its own colour, the supporting
//! surface grey, the rest dark; a `label` property carries the object's index.

use std::path::Path;

use crate::error::WriteError;
use crate::write::{Column, PointTable, Values, write_ply};

/// What a point was found to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointLabel {
    /// Part of the object with this index.
    Object(u32),
    /// On the surface the objects stand on (the table).
    Support,
    /// A valid point in no object.
    Unassigned,
    /// Not written (no return, or dropped as unreliable).
    Omit,
}

/// Eight colours far apart, for objects 0, 1, ... (repeating).
const PALETTE: [[u8; 3]; 8] = [
    [230, 25, 75],
    [60, 180, 75],
    [255, 225, 25],
    [0, 130, 200],
    [245, 130, 48],
    [145, 30, 180],
    [70, 240, 240],
    [240, 50, 230],
];
const SUPPORT_GREY: [u8; 3] = [150, 150, 150];

/// The colour of object `k` in a labelled cloud (eight colours far apart, repeating), so a
/// picture of the same clusters (`rosie perceive --picture`) gives each object the colour its
/// points have in the PLY.
pub fn object_colour(k: u32) -> [u8; 3] {
    PALETTE[k as usize % PALETTE.len()]
}
const UNASSIGNED_DARK: [u8; 3] = [60, 60, 60];

/// Writes the points whose `labels` entry is not [`PointLabel::Omit`] and whose coordinates are
/// finite as an ASCII PLY with `red`, `green`, `blue` and `label` (the object index, -1 for
/// the others). A point without a label counts as unassigned.
pub fn write_labelled_ply(
    path: &Path,
    points: &[[f32; 3]],
    labels: &[PointLabel],
    comment: &str,
) -> Result<(), WriteError> {
    let mut kept = Vec::with_capacity(points.len());
    let (mut red, mut green, mut blue) = (Vec::new(), Vec::new(), Vec::new());
    let mut label = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let l = labels.get(i).copied().unwrap_or(PointLabel::Unassigned);
        let (colour, index) = match l {
            PointLabel::Omit => continue,
            PointLabel::Object(k) => (object_colour(k), i32::try_from(k).unwrap_or(-1)),
            PointLabel::Support => (SUPPORT_GREY, -1),
            PointLabel::Unassigned => (UNASSIGNED_DARK, -1),
        };
        // A point without finite coordinates stays: `write_ply` leaves it out with its row.
        kept.push(*p);
        red.push(colour[0]);
        green.push(colour[1]);
        blue.push(colour[2]);
        label.push(index);
    }
    let columns = [
        Column {
            name: "red",
            values: Values::U8(&red),
        },
        Column {
            name: "green",
            values: Values::U8(&green),
        },
        Column {
            name: "blue",
            values: Values::U8(&blue),
        },
        Column {
            name: "label",
            values: Values::I32(&label),
        },
    ];
    let table = PointTable {
        width: kept.len(),
        height: 1,
        points: &kept,
        columns: &columns,
        comment,
    };
    write_ply(path, &table)
}
