//! What a point-cloud file holds once read: the points and what perception uses of the rest.
//!
//! Only x, y, z and a `confidence` field (when there is one) are kept; a PCD's other fields
//! (rgb, normals, padding) and a PLY's other properties and elements are read past. The points
//! stay in the file's frame (the sensor's, for a camera capture); the file's sensor pose comes
//! along when it has one.

use nalgebra::Isometry3;

/// A cloud read from a file.
///
/// Invariants the reader guarantees: `points.len() == width * height`, `confidence` (when
/// present) has one value per point, and `viewpoint` is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudFile {
    /// The points in the file's frame (m for the files we write); NaN where a pixel of an
    /// organised cloud has no return.
    pub points: Vec<[f32; 3]>,
    /// The `confidence` field, one value per point, when the file has one.
    pub confidence: Option<Vec<f32>>,
    /// Points per row (PCD `WIDTH`; the point count for an unorganised cloud).
    pub width: usize,
    /// Rows: 1 for an unorganised cloud (PCD `HEIGHT`; always 1 for PLY).
    pub height: usize,
    /// The sensor pose from the file (PCD `VIEWPOINT`), if it is not the identity.
    pub viewpoint: Option<Isometry3<f64>>,
}

impl CloudFile {
    /// Whether the points form an image (more than one row and column).
    pub fn organised(&self) -> bool {
        self.height > 1 && self.width > 1
    }
}

/// The values a data reader produces, before the header's shape is put around them.
pub(crate) struct Points {
    pub points: Vec<[f32; 3]>,
    pub confidence: Option<Vec<f32>>,
}

impl Points {
    /// Room for `n` points; `n` must already be checked against the data's length.
    pub fn with_capacity(n: usize, confidence: bool) -> Self {
        Self {
            points: Vec::with_capacity(n),
            confidence: confidence.then(|| Vec::with_capacity(n)),
        }
    }

    #[inline]
    pub fn push(&mut self, xyz: [f32; 3], confidence: f32) {
        self.points.push(xyz);
        if let Some(c) = &mut self.confidence {
            c.push(confidence);
        }
    }
}
