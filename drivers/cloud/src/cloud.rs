//! What a point-cloud file holds once read: the points and what perception uses of the rest.
//!
//! Only x, y, z, a `confidence` field and an `amplitude` (or `intensity`) field (when there are
//! ones) are kept; a PCD's other fields (rgb, normals, padding) and a PLY's other properties and
//! elements are read past. The points stay in the file's frame (the sensor's, for a camera
//! capture); the file's sensor pose comes along when it has one, and so does what its
//! `VIEWPOINT` line said, so a caller can tell a file without one from a file whose line is the
//! identity (PCD's default, which places nothing).

use nalgebra::Isometry3;

/// A cloud read from a file.
///
/// Invariants the reader guarantees: `points.len() == width * height`, `confidence` (when
/// present) has one value per point, so does `amplitude`, and `viewpoint` and
/// `viewpoint_values` are finite.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudFile {
    /// The points in the file's frame (m for the files we write); NaN where a pixel of an
    /// organised cloud has no return.
    pub points: Vec<[f32; 3]>,
    /// The `confidence` field, one value per point, when the file has one.
    pub confidence: Option<Vec<f32>>,
    /// The returned signal's strength, one value per point: the `amplitude` field (the SR4000's
    /// name), else the `intensity` field (PCL's, and what `rosie sim frame` writes), when the
    /// file has one. In the file's units (the SR4000's are arbitrary).
    pub amplitude: Option<Vec<f32>>,
    /// Points per row (PCD `WIDTH`; the point count for an unorganised cloud).
    pub width: usize,
    /// Rows: 1 for an unorganised cloud (PCD `HEIGHT`; always 1 for PLY).
    pub height: usize,
    /// The sensor pose from the file (PCD `VIEWPOINT`), if it is not the identity: the
    /// identity is PCD's default, written by tools that know no pose, so it places nothing.
    pub viewpoint: Option<Isometry3<f64>>,
    /// The numbers of the PCD `VIEWPOINT` line as written, `[tx, ty, tz, qw, qx, qy, qz]`
    /// (checked finite, the quaternion not zero); `None` when the file has no such line (a PLY
    /// never has). With `viewpoint` `None`, a `Some` here is an identity VIEWPOINT.
    pub viewpoint_values: Option<[f64; 7]>,
}

impl CloudFile {
    /// Whether the points form an image (more than one row and column).
    pub fn organised(&self) -> bool {
        self.height > 1 && self.width > 1
    }

    /// Whether the file has a `VIEWPOINT` line that is the identity pose (PCD's default, which
    /// places nothing), so [`CloudFile::viewpoint`] is `None` although a line was there.
    pub fn viewpoint_is_identity(&self) -> bool {
        self.viewpoint.is_none() && self.viewpoint_values.is_some()
    }
}

/// The values a data reader produces, before the header's shape is put around them.
pub(crate) struct Points {
    pub points: Vec<[f32; 3]>,
    pub confidence: Option<Vec<f32>>,
    pub amplitude: Option<Vec<f32>>,
}

impl Points {
    /// Room for `n` points, with or without confidence and amplitude columns; `n` must already
    /// be checked against the data's length.
    pub fn with_capacity(n: usize, confidence: bool, amplitude: bool) -> Self {
        Self {
            points: Vec::with_capacity(n),
            confidence: confidence.then(|| Vec::with_capacity(n)),
            amplitude: amplitude.then(|| Vec::with_capacity(n)),
        }
    }

    /// One point; `confidence` and `amplitude` are dropped when the cloud has no such column.
    #[inline]
    pub fn push(&mut self, xyz: [f32; 3], confidence: f32, amplitude: f32) {
        self.points.push(xyz);
        if let Some(c) = &mut self.confidence {
            c.push(confidence);
        }
        if let Some(a) = &mut self.amplitude {
            a.push(amplitude);
        }
    }
}
