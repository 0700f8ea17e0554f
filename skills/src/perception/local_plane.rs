//! A plane fitted to a handful of neighbouring points (principal components), and where a
//! viewing ray meets it: the local surface the gap bridging (`gaps.rs`) compares one side of a
//! run with, and the plane of a cut's patch (`convexity.rs`).

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// A point of a frame (f32, as the camera gives it) in the f64 the fits are made in.
pub fn point(p: &[f32; 3]) -> Vector3<f64> {
    Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

/// Two unit vectors that make a right-handed frame `(e1, e2, n)` with the unit vector `n`: the
/// axes of the plane across it (`e1` from whichever of x and y is further from `n`).
pub fn perpendicular_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let e1 = if n.x.abs() < 0.9 {
        Vector3::x().cross(n).normalize()
    } else {
        Vector3::y().cross(n).normalize()
    };
    (e1, n.cross(&e1))
}

/// A plane through `centre` with unit `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point of the plane: the centroid of the points it was fitted to.
    pub centre: Vector3<f64>,
    /// Unit normal (its sign is the eigen solver's: orient it before use).
    pub normal: Vector3<f64>,
}

/// A local plane seen closer than this (cosine of the angle between its normal and the ray, 80
/// degrees of incidence) to grazing predicts nothing: a millimetre of noise moves its
/// intersection by centimetres.
pub const MIN_INCIDENCE_COS: f64 = 0.17;

/// Fewest points a plane is fitted to.
pub const MIN_PLANE_POINTS: usize = 6;

impl Plane {
    /// The least-squares plane of `points`; `None` when they are fewer than
    /// [`MIN_PLANE_POINTS`] or lie on a line (a strip one pixel wide fixes no plane): their
    /// variance across the line must be at least `4` times their variance off the plane.
    pub fn fit(points: &[Vector3<f64>]) -> Option<Self> {
        Self::fit_spread(points, 4.0)
    }

    /// [`Plane::fit`] with the points' variance across the line at least `spread` times their
    /// variance off the plane.
    pub fn fit_spread(points: &[Vector3<f64>], spread: f64) -> Option<Self> {
        if points.len() < MIN_PLANE_POINTS {
            return None;
        }
        let centre = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
        let mut cov = Matrix3::zeros();
        for p in points {
            let d = p - centre;
            cov += d * d.transpose();
        }
        cov /= points.len() as f64;
        let eig = SymmetricEigen::new(cov);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let (small, middle) = (eig.eigenvalues[order[0]], eig.eigenvalues[order[1]]);
        // Spread across the line well beyond the spread off the plane: points that lie on a
        // line fix no plane.
        if middle < spread * small.max(0.0) || middle < 1e-6 {
            return None;
        }
        let normal = eig.eigenvectors.column(order[0]).into_owned();
        Some(Self { centre, normal })
    }

    /// The same plane with its normal on the side of `eye`.
    pub fn facing(self, eye: &Vector3<f64>) -> Self {
        if self.normal.dot(&(eye - self.centre)) < 0.0 {
            Self {
                normal: -self.normal,
                ..self
            }
        } else {
            self
        }
    }

    /// The distance (m) of `x` from the plane.
    pub fn distance(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(&(x - self.centre)).abs()
    }

    /// Range along the unit ray `dir` from `origin` to the plane; `None` when the ray runs
    /// within [`MIN_INCIDENCE_COS`] of the plane or meets it behind the origin.
    pub fn range(&self, origin: &Vector3<f64>, dir: &Vector3<f64>) -> Option<f64> {
        let c = self.normal.dot(dir);
        if c.abs() < MIN_INCIDENCE_COS {
            return None;
        }
        let t = self.normal.dot(&(self.centre - origin)) / c;
        (t > 0.0).then_some(t)
    }
}
