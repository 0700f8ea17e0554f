//! The seeded scene generator: N library objects on the table, without overlap, either spread
//! over a region or in clutter (each new object a few centimetres from one already placed).
//! Footprints are circles about each object's frame, so "no overlap" is conservative.

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::error::SimError;
use crate::library;
use crate::rng::SimRng;
use crate::scene::{BodySpec, Table, footprint, resting_pose};

/// What to place.
#[derive(Debug, Clone)]
pub struct PlacementRequest<'a> {
    /// Library names to draw from; each is used once before any repeats.
    pub objects: Vec<&'a str>,
    pub count: usize,
    pub seed: u64,
    pub clutter: bool,
    /// `[x_min, y_min, x_max, y_max]` for the objects' centres.
    pub region: [f64; 4],
    /// Objects already on the table: centre and footprint radius.
    pub avoid: Vec<(Vector3<f64>, f64)>,
    /// Names already used in the scene; a placed object repeating one gets a numbered name.
    pub taken_names: Vec<String>,
}

/// The part of the table in front of the robot that the arm reaches and the camera sees.
pub fn default_region(table: &Table) -> [f64; 4] {
    let (cx, cy) = (table.center[0], table.center[1]);
    let (hx, hy) = (table.size[0] / 2.0, table.size[1] / 2.0);
    [
        (cx - hx + 0.08).max(0.42),
        (cy - hy + 0.08).max(-0.42),
        (cx + hx - 0.08).min(0.88),
        (cy + hy - 0.08).min(0.32),
    ]
}

/// Gaps between neighbours: spread-out objects keep at least 4 cm, clutter 1 to 4 cm.
const SPREAD_GAP: f64 = 0.04;
const CLUTTER_GAP: (f64, f64) = (0.01, 0.04);

/// Place the objects; fails when they do not fit after a bounded number of tries.
pub fn place(req: &PlacementRequest<'_>, table: &Table) -> Result<Vec<BodySpec>, SimError> {
    let mut rng = SimRng::new(req.seed, 0x91ac_e000);
    let mut order: Vec<&str> = req.objects.clone();
    // Fisher-Yates so the choice of objects is seeded too.
    for i in (1..order.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut placed: Vec<(Vector3<f64>, f64)> = req.avoid.clone();
    let mut out: Vec<BodySpec> = Vec::new();
    let [x0, y0, x1, y1] = req.region;
    for k in 0..req.count {
        let name = order[k % order.len()];
        let lib = library::object(name).ok_or(SimError::Placement {
            count: req.count,
            placed: k,
        })?;
        let parts = lib.shape.parts();
        let mut done = false;
        for _ in 0..2000 {
            let yaw = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let rotation = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
            let mut probe = BodySpec {
                name: String::new(),
                parts: parts.clone(),
                mass: lib.mass,
                friction: lib.friction,
                reflectivity: lib.reflectivity,
                colour: lib.colour,
                pose: nalgebra::Isometry3::from_parts(Translation3::identity(), rotation),
            };
            let r = footprint(&probe);
            let (x, y, min_gap) = if req.clutter && !placed.is_empty() {
                let (c, rc) = placed[(rng.next_u64() % placed.len() as u64) as usize];
                let gap = rng.range(CLUTTER_GAP.0, CLUTTER_GAP.1);
                let a = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
                let d = rc + r + gap;
                (c.x + d * a.cos(), c.y + d * a.sin(), CLUTTER_GAP.0 * 0.999)
            } else {
                (rng.range(x0, x1), rng.range(y0, y1), SPREAD_GAP)
            };
            let inside = x >= x0 && x <= x1 && y >= y0 && y <= y1 && table.covers(x, y);
            let clear = placed
                .iter()
                .all(|(c, rc)| ((c.x - x).powi(2) + (c.y - y).powi(2)).sqrt() >= rc + r + min_gap);
            if inside && clear {
                probe.pose = resting_pose(&parts, x, y, rotation, table.height);
                let taken = |n: &str| {
                    out.iter().any(|b| b.name == n) || req.taken_names.iter().any(|t| t == n)
                };
                probe.name = if taken(name) {
                    (k + 1..)
                        .map(|i| format!("{name}_{i}"))
                        .find(|n| !taken(n))
                        .unwrap_or_default()
                } else {
                    name.to_string()
                };
                placed.push((probe.pose.translation.vector, r));
                out.push(probe);
                done = true;
                break;
            }
        }
        if !done {
            return Err(SimError::Placement {
                count: req.count,
                placed: k,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(seed: u64, clutter: bool, count: usize) -> PlacementRequest<'static> {
        PlacementRequest {
            objects: library::names(),
            count,
            seed,
            clutter,
            region: default_region(&Table::default()),
            avoid: vec![],
            taken_names: vec![],
        }
    }

    fn min_gap(bodies: &[BodySpec]) -> f64 {
        let mut g = f64::INFINITY;
        for (i, a) in bodies.iter().enumerate() {
            for b in &bodies[i + 1..] {
                let d = (a.pose.translation.vector - b.pose.translation.vector)
                    .xy()
                    .norm();
                g = g.min(d - footprint(a) - footprint(b));
            }
        }
        g
    }

    #[test]
    fn spread_objects_do_not_overlap_and_rest_on_the_table() {
        let table = Table::default();
        let bodies = place(&request(11, false, 5), &table).unwrap();
        assert_eq!(bodies.len(), 5);
        assert!(min_gap(&bodies) >= SPREAD_GAP - 1e-9);
        for b in &bodies {
            let (lo, _) = crate::shape::parts_aabb(&b.parts, &b.pose);
            assert!(
                (lo.z - table.height).abs() < 1e-5,
                "{} floats or sinks",
                b.name
            );
        }
    }

    #[test]
    fn clutter_puts_objects_a_few_centimetres_apart() {
        let bodies = place(&request(5, true, 6), &Table::default()).unwrap();
        let g = min_gap(&bodies);
        assert!((0.0..0.05).contains(&g), "closest pair {g} m apart");
        // Every object has a neighbour within the clutter gap.
        for (i, a) in bodies.iter().enumerate() {
            let near = bodies.iter().enumerate().any(|(j, b)| {
                j != i
                    && (a.pose.translation.vector - b.pose.translation.vector)
                        .xy()
                        .norm()
                        - footprint(a)
                        - footprint(b)
                        <= CLUTTER_GAP.1 + 1e-9
            });
            assert!(near, "{} is alone", a.name);
        }
    }

    #[test]
    fn the_same_seed_places_the_same_scene() {
        let t = Table::default();
        let a = place(&request(3, true, 6), &t).unwrap();
        let b = place(&request(3, true, 6), &t).unwrap();
        let c = place(&request(4, true, 6), &t).unwrap();
        let poses = |v: &[BodySpec]| {
            v.iter()
                .map(|b| (b.name.clone(), b.pose))
                .collect::<Vec<_>>()
        };
        assert_eq!(poses(&a), poses(&b));
        assert_ne!(poses(&a), poses(&c));
    }

    #[test]
    fn too_many_objects_is_an_error_not_a_hang() {
        let mut r = request(1, false, 60);
        r.region = [0.5, 0.0, 0.6, 0.1];
        assert!(matches!(
            place(&r, &Table::default()),
            Err(SimError::Placement { .. })
        ));
    }
}
