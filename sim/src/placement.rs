//! The seeded scene generator: N library objects on the table, without overlap, either spread
//! over a region or in clutter (each new object a few centimetres from one already placed).

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use parry3d::query::ClosestPoints;

use crate::error::SimError;
use crate::library;
use crate::rng::SimRng;
use crate::scene::{BodySpec, Table, footprint, resting_pose};

/// What to place.
#[derive(Debug, Clone)]
pub struct PlacementRequest<'a> {
    /// Library names to draw from; each is used once before any repeats.
    pub objects: Vec<&'a str>,
    /// How many objects to place (names repeat, numbered, beyond `objects.len()`).
    pub count: usize,
    /// Seed of the draw: the same request and seed give the same scene.
    pub seed: u64,
    /// Clutter: each object after the first goes 1 to 4 cm ([`CLUTTER_GAP`]) from one already
    /// placed; otherwise objects spread over `region` at least [`SPREAD_GAP`] apart.
    pub clutter: bool,
    /// Touching pairs: each object at an odd index is placed against the one before it (their
    /// shapes [`TOUCH_GAP`] apart, which the trial's variation keeps as a contact), the pairs
    /// placed as `clutter` says.
    pub touching: bool,
    /// `[x_min, y_min, x_max, y_max]` for the objects' centres (m, world frame).
    pub region: [f64; 4],
    /// Objects already on the table, to keep clear of.
    pub avoid: Vec<BodySpec>,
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

/// Smallest gap (m) between spread-out neighbours: 4 cm between their shapes.
pub const SPREAD_GAP: f64 = 0.04;
/// Range `(min, max)` (m) of the gap between a cluttered object and its chosen neighbour:
/// 1 to 4 cm, drawn per object.
pub const CLUTTER_GAP: (f64, f64) = (0.01, 0.04);
/// Gap (m) between the two objects of a touching pair: 0.05 mm, in contact for the simulator
/// and the trial (which counts shapes 0.1 mm apart as touching), yet not overlapping, which the
/// rigid-body solver would resolve with a jolt.
pub const TOUCH_GAP: f64 = 5e-5;

/// The smallest distance (m) between the shapes of two bodies at their poses; 0 when they touch
/// or overlap.
pub fn gap(a: &BodySpec, b: &BodySpec) -> f64 {
    let mut best = f64::INFINITY;
    for pa in &a.parts {
        let ia = (a.pose * pa.local).cast::<f32>();
        for pb in &b.parts {
            let ib = (b.pose * pb.local).cast::<f32>();
            // Every shape the library builds (boxes, cylinders, spheres, their compounds' parts)
            // is convex, which parry's closest points support; anything else counts as touching.
            // Not `query::distance`: for two cuboids parry 0.25's SAT shortcut overestimates the
            // gap, depending on the argument order (dimforge/parry#431).
            let d = match parry3d::query::closest_points(
                &ia,
                pa.shape.as_ref(),
                &ib,
                pb.shape.as_ref(),
                f32::MAX,
            ) {
                Ok(ClosestPoints::WithinMargin(p, q)) => f64::from((p - q).norm()),
                _ => 0.0,
            };
            best = best.min(d);
        }
    }
    best
}

/// The body moved to `(x, y)` on the table along its frame, at rest.
fn at(body: &BodySpec, x: f64, y: f64, table: &Table) -> BodySpec {
    BodySpec {
        pose: resting_pose(&body.parts, x, y, body.pose.rotation, table.height),
        ..body.clone()
    }
}

/// Place the objects; fails when they do not fit after a bounded number of tries.
pub fn place(req: &PlacementRequest<'_>, table: &Table) -> Result<Vec<BodySpec>, SimError> {
    let mut rng = SimRng::new(req.seed, 0x91ac_e000);
    let mut order: Vec<&str> = req.objects.clone();
    // Fisher-Yates so the choice of objects is seeded too.
    for i in (1..order.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut placed: Vec<BodySpec> = req.avoid.clone();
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
            let upright = BodySpec {
                name: String::new(),
                parts: parts.clone(),
                mass: lib.mass,
                material: lib.material.clone(),
                reflectivity: lib.reflectivity,
                colour: lib.colour,
                pose: Isometry3::from_parts(Translation3::identity(), rotation),
            };
            // The second of a touching pair goes against the first; everything else as the
            // layout says.
            let partner = (req.touching && k % 2 == 1).then(|| out.len() - 1);
            let (mut probe, min_gap) = if partner.is_some() || (req.clutter && !placed.is_empty()) {
                let (neighbour, want) = match partner {
                    Some(p) => (&out[p], TOUCH_GAP),
                    None => (
                        &placed[(rng.next_u64() % placed.len() as u64) as usize],
                        rng.range(CLUTTER_GAP.0, CLUTTER_GAP.1),
                    ),
                };
                let a = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
                let (c, (ca, sa)) = (neighbour.pose.translation.vector, (a.cos(), a.sin()));
                let along = |d: f64| at(&upright, c.x + d * ca, c.y + d * sa, table);
                // Out along the direction, the gap grows from 0 (overlapping) to at least `want`
                // at the circumscribed distance: bisect for the distance that leaves `want`.
                let (mut lo, mut hi) = (0.0, footprint(neighbour) + footprint(&upright) + want);
                for _ in 0..24 {
                    let mid = 0.5 * (lo + hi);
                    if gap(&along(mid), neighbour) < want {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let min_gap = if req.clutter {
                    CLUTTER_GAP.0 * 0.999
                } else {
                    SPREAD_GAP
                };
                (along(hi), min_gap)
            } else {
                (
                    at(&upright, rng.range(x0, x1), rng.range(y0, y1), table),
                    SPREAD_GAP,
                )
            };
            let (x, y) = (probe.pose.translation.x, probe.pose.translation.y);
            let inside = x >= x0 && x <= x1 && y >= y0 && y <= y1 && table.covers(x, y);
            let partner_name = partner.map(|p| out[p].name.as_str());
            let clear = placed.iter().all(|b| {
                if Some(b.name.as_str()) == partner_name {
                    gap(&probe, b) >= TOUCH_GAP * 0.999
                } else {
                    gap(&probe, b) >= min_gap
                }
            });
            if inside && clear {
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
                placed.push(probe.clone());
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
            touching: false,
            region: default_region(&Table::default()),
            avoid: vec![],
            taken_names: vec![],
        }
    }

    fn min_gap(bodies: &[BodySpec]) -> f64 {
        let mut g = f64::INFINITY;
        for (i, a) in bodies.iter().enumerate() {
            for b in &bodies[i + 1..] {
                g = g.min(gap(a, b));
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
            let near = bodies
                .iter()
                .enumerate()
                .any(|(j, b)| j != i && gap(a, b) <= CLUTTER_GAP.1 + 1e-4);
            assert!(near, "{} is alone", a.name);
        }
    }

    #[test]
    fn touching_pairs_touch_and_keep_their_distance_from_the_other_pairs() {
        for (seed, clutter) in [(3, false), (4, true), (5, false)] {
            let req = PlacementRequest {
                touching: true,
                ..request(seed, clutter, 6)
            };
            let bodies = place(&req, &Table::default()).unwrap();
            for (i, a) in bodies.iter().enumerate() {
                for (j, b) in bodies.iter().enumerate().skip(i + 1) {
                    let g = gap(a, b);
                    if i % 2 == 0 && j == i + 1 {
                        assert!(g > 0.0 && g < 1e-4, "seed {seed}: pair {i} is {g} m apart");
                    } else {
                        let least = if clutter { CLUTTER_GAP.0 } else { SPREAD_GAP };
                        assert!(
                            g >= least * 0.999,
                            "seed {seed}: {i} and {j} are {g} m apart"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_gap_is_the_distance_between_the_faces() {
        let block = |x: f64, y: f64, yaw_deg: f64, size: [f64; 3]| {
            let parts = crate::shape::ShapeSpec::Box { size }.parts();
            let rotation = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_deg.to_radians());
            BodySpec {
                name: String::new(),
                pose: resting_pose(&parts, x, y, rotation, 0.75),
                parts,
                mass: 1.0,
                material: crate::Material::uniform("test", 0.5),
                reflectivity: 0.5,
                colour: [0; 3],
            }
        };
        // A long box beside a tall one, 1.5 cm face to face; their circles would overlap.
        let (long, tall) = (
            block(0.6, 0.0, 0.0, [0.22, 0.07, 0.04]),
            block(0.6, 0.1, 0.0, [0.10, 0.10, 0.27]),
        );
        for (a, b) in [(&long, &tall), (&tall, &long)] {
            assert!((gap(a, b) - 0.015).abs() < 1e-5, "gap {}", gap(a, b));
        }
        // Turned 90 degrees, the long box's end faces the tall one: 0.1 - 0.11 - 0.05 < 0.
        let turned = block(0.6, 0.0, 90.0, [0.22, 0.07, 0.04]);
        assert_eq!(gap(&turned, &tall), 0.0);
        // Corner to corner, diagonally: sqrt(2) * 0.02.
        let (a, b) = (
            block(0.5, 0.0, 0.0, [0.1, 0.1, 0.1]),
            block(0.62, 0.12, 0.0, [0.1, 0.1, 0.1]),
        );
        assert!((gap(&a, &b) - 0.02 * 2f64.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn clutter_gaps_are_measured_face_to_face_over_many_seeds() {
        let (mut below_circles, mut pairs) = (0, 0);
        for seed in 0..40 {
            let bodies = place(&request(seed, true, 6), &Table::default()).unwrap();
            for (i, a) in bodies.iter().enumerate() {
                // Its closest neighbour, between the real shapes: 1 to 4 cm, never touching.
                let (closest, circles) = bodies
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, b)| {
                        let centres = (a.pose.translation.vector - b.pose.translation.vector)
                            .xy()
                            .norm();
                        (gap(a, b), centres - footprint(a) - footprint(b))
                    })
                    .fold(
                        (f64::INFINITY, 0.0),
                        |best, g| if g.0 < best.0 { g } else { best },
                    );
                assert!(
                    (CLUTTER_GAP.0 - 1e-3..=CLUTTER_GAP.1 + 1e-3).contains(&closest),
                    "seed {seed}: {} is {closest} m from its nearest neighbour",
                    a.name
                );
                pairs += 1;
                // The circles about the frames overlap where the faces are a few cm apart.
                if circles < 0.0 {
                    below_circles += 1;
                }
            }
        }
        assert!(
            below_circles * 4 > pairs,
            "only {below_circles} of {pairs} neighbours closer than their circles allow"
        );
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
