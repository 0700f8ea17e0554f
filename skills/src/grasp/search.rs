//! The search over (alpha, beta, delta) and the ranked, reachability-checked candidates.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector2, Vector3};
use rosie_drivers::JointVector;
use serde::{Deserialize, Serialize};

use super::cost::{CostTerms, CostWeights, Density, hand_axes, hand_point};
use super::error::GraspError;
use super::feasibility;
use super::hand_model::HandModel;
use super::params::{GraspParams, wrap_beta};
use super::relevance::{Relevance, top_delta_min, top_only};
use crate::perception::ObjectGaussian;

/// Is a palm pose reachable, and with which arm joints. The motion code implements it with the
/// arm's inverse kinematics; the planner only asks.
pub trait Reachability {
    /// `palm` is the palm frame (drivers' hand convention) in the robot base.
    fn reach(&self, palm: &Isometry3<f64>) -> Option<JointVector>;
}

/// Every pose is reachable (planning without an arm, tests).
#[derive(Debug, Clone, Copy, Default)]
pub struct AnyPose;

impl Reachability for AnyPose {
    fn reach(&self, _palm: &Isometry3<f64>) -> Option<JointVector> {
        Some(JointVector::zeros())
    }
}

/// How to search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchMode {
    /// The paper's: descend from the start to the first local minimum.
    FirstLocalMinimum,
    /// Every point of the fine grid.
    Global,
}

/// A contact point felt during an approach (robot base frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Where the hand touched something (m, robot base frame): per eq. (13), the position of the
    /// finger that collided, at the time of the collision. It joins the obstacles as `Q_j` with
    /// the fixed covariance `contact_sigma^2 I` (`GraspConfig::contact_sigma`).
    pub point: Vector3<f64>,
}

/// Planner settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GraspConfig {
    /// The ten-point hand model (Fig. 7) and the hand's finger length and palm width.
    pub hand: HandModel,
    /// Enclosure reward factor (the seed implementation's 60).
    pub enclosure_weight: f64,
    /// a_delta per hand point and metre of delta.
    pub delta_charge: f64,
    /// beta steps over half a turn (12: pi/12 = 0.083 pi, the seed's "about 0.087 pi"); the
    /// search steps the whole turn at this spacing.
    pub beta_steps: usize,
    /// delta steps (seed: 20).
    pub delta_steps: usize,
    /// beta steps over half a turn in the grid of [`SearchMode::Global`] (at least 2), which
    /// covers the whole turn.
    pub fine_beta_steps: usize,
    /// delta steps in the grid of [`SearchMode::Global`] (at least 2).
    pub fine_delta_steps: usize,
    /// How to search: the paper's first local minimum, or the whole fine grid.
    pub mode: SearchMode,
    /// Horizontal direction (robot base, x and y) from the object toward where the hand comes
    /// from: the planning frame's y axis, so beta in [-pi/2, pi/2) keeps side approaches on the
    /// robot's side (the descent starts there). Default: from the robot (-x).
    pub approach_from: [f64; 2],
    /// Standard deviation of a contact obstacle (m), the same in every direction.
    pub contact_sigma: f64,
    /// Most candidates given to the reachability check before giving up.
    pub max_reach_checks: usize,
    /// Which obstacles count: eq. (11) as printed, or those that can touch the hand (default).
    pub relevance: Relevance,
}

impl Default for GraspConfig {
    fn default() -> Self {
        Self {
            hand: HandModel::default(),
            enclosure_weight: 60.0,
            delta_charge: 10.0,
            beta_steps: 12,
            delta_steps: 20,
            fine_beta_steps: 72,
            fine_delta_steps: 60,
            mode: SearchMode::FirstLocalMinimum,
            approach_from: [-1.0, 0.0],
            contact_sigma: 0.01,
            max_reach_checks: 64,
            relevance: Relevance::default(),
        }
    }
}

/// One evaluated grasp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The grasp (alpha, beta, delta); beta is in the planning frame.
    pub params: GraspParams,
    /// Its cost, term by term.
    pub terms: CostTerms,
    /// The hand centre (where the object should end up), robot base.
    pub hand_centre: Vector3<f64>,
    /// The palm frame (drivers' hand convention) in the robot base: the goal for the arm.
    pub palm_in_robot_base: Isometry3<f64>,
    /// `None` until the reachability check was asked, then whether it accepted the grasp.
    pub reachable: Option<bool>,
    /// The arm joints (rad) the reachability check found for `palm_in_robot_base`; `Some` exactly when
    /// `reachable` is `Some(true)`.
    pub joints: Option<JointVector>,
}

/// The planner's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspPlan {
    /// The grasp to execute: the first candidate, in the order of `candidates`, that the
    /// reachability check accepted.
    pub chosen: Candidate,
    /// The local minima in order of cost, followed (when none of them was reachable) by the grid
    /// in order of cost; the chosen one is among them.
    pub candidates: Vec<Candidate>,
    /// Indices (into the obstacles given) of the obstacles that passed (10)-(11).
    pub relevant_obstacles: Vec<usize>,
    /// Whether the table rule (9) forced a top grasp.
    pub top_only: bool,
    /// Grasps whose cost was evaluated.
    pub evaluations: usize,
}

/// The grasp planner.
///
/// The paper: "the optimization process should best start at a beta corresponding to the
/// smallest extension of the object and at the smallest possible distance delta, searching for
/// the first local minimum". [`SearchMode::FirstLocalMinimum`] does that on the seed's steps
/// (beta by about 0.087 pi, delta in 20 steps) by steepest descent from that start, once per
/// allowed alpha; [`SearchMode::Global`] evaluates a finer grid everywhere, for comparison. The
/// start beta turns the hand's closing axis (its x, thumb to fingers) across the object's
/// smallest horizontal extension.
///
/// **Deviation:** the seed's grid covers half a turn of beta (eq. 8's symmetry) and the descent
/// stops at its end. Ours covers the whole turn with wrapping neighbours and descends from both
/// start betas (the thumb on either side of the smallest extension), each minimum offered with
/// its twin half a turn on: the hand (one thumb, two fingers), the neighbours and the arm are
/// not symmetric, so a neighbour on the fingers' side can turn the hand past the half turn's
/// end, and the arm often reaches only one of two twins.
///
/// Candidates are ranked by cost, each with its terms; the first one the [`Reachability`] check
/// accepts is chosen. When every local minimum is out of reach, the whole grid is tried in order
/// of cost ("can look for other grasp positions until it finds an appropriate one").
///
/// Contacts felt during an approach join the obstacles with a fixed covariance (eq. 13: "the
/// added Q_j would be the finger position at the time of collision and Sigma_j the uncertainty of
/// the hand obstacle relation at this time, which we assumed constant"). They skip the relevance
/// test: a contact is evidence of material exactly where the hand went.
#[derive(Debug, Clone, Default)]
pub struct GraspPlanner {
    /// The planner's settings, checked at each [`GraspPlanner::plan`].
    pub config: GraspConfig,
}

/// A prepared problem in the planning frame.
struct Problem<'a> {
    hand: &'a HandModel,
    objects: Vec<Density>,
    weights: CostWeights,
    /// Base <- planning rotation.
    rotation: Rotation3<f64>,
    q: Vector3<f64>,
}

impl Problem<'_> {
    /// Costs of one (alpha, beta) for every delta, with (3) written as `b_i + delta u` so each
    /// density is `exp` of a quadratic in delta.
    fn row(&self, alpha: f64, beta: f64, deltas: &[f64]) -> Vec<CostTerms> {
        let (u, x, y) = hand_axes(alpha, beta);
        let mut out = vec![CostTerms::default(); deltas.len()];
        for h in self.hand.collision_points() {
            let b = self.q - u * h.z + x * h.x + y * h.y;
            for (j, o) in self.objects.iter().enumerate() {
                let a = b - o.mean;
                let sa = o.inverse * a;
                let su = o.inverse * u;
                let (ca, cb, cc) = (a.dot(&sa), u.dot(&sa), u.dot(&su));
                for (k, d) in deltas.iter().enumerate() {
                    let m = ca + 2.0 * cb * d + cc * d * d;
                    if m < 80.0 {
                        let f = o.scale * (-0.5 * m).exp();
                        if j == 0 {
                            out[k].target_collision += f;
                        } else {
                            out[k].obstacle_collision += f;
                        }
                    }
                }
            }
        }
        let t = &self.objects[0];
        let cu = u.dot(&(t.inverse * u));
        let n = self.hand.points.len() as f64;
        for (k, d) in deltas.iter().enumerate() {
            let c = &mut out[k];
            c.enclosure = self.weights.enclosure * t.scale * (-0.5 * cu * d * d).exp();
            c.delta_charge = self.weights.delta_charge * n * d;
            c.total = c.target_collision + c.obstacle_collision - c.enclosure + c.delta_charge;
        }
        out
    }

    fn candidate(&self, params: GraspParams, terms: CostTerms) -> Candidate {
        let (u, x, y) = hand_axes(params.alpha, params.beta);
        let r = self.rotation;
        let centre = r * hand_point(&Vector3::zeros(), &params, &self.q);
        let palm = r * hand_point(&self.hand.points[0], &params, &self.q);
        let m = Matrix3::from_columns(&[r * x, r * y, -(r * u)]);
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
        Candidate {
            params,
            terms,
            hand_centre: centre,
            palm_in_robot_base: Isometry3::from_parts(Translation3::from(palm), rot),
            reachable: None,
            joints: None,
        }
    }
}

/// `n` values from `lo` to `hi`.
fn steps(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

impl GraspPlanner {
    /// A planner with these settings (checked when planning, not here).
    pub fn new(config: GraspConfig) -> Self {
        Self { config }
    }

    fn check(&self) -> Result<(), GraspError> {
        let c = &self.config;
        let bad = |field: &'static str, reason: &str| {
            Err(GraspError::BadConfig {
                field,
                reason: reason.to_string(),
            })
        };
        if c.beta_steps < 2 || c.delta_steps < 2 || c.fine_beta_steps < 2 || c.fine_delta_steps < 2
        {
            return bad("beta_steps", "every grid needs at least 2 steps a side");
        }
        if !(c.enclosure_weight.is_finite() && c.delta_charge.is_finite()) {
            return bad("enclosure_weight", "weights must be finite");
        }
        if !(c.contact_sigma.is_finite() && c.contact_sigma > 0.0) {
            return bad("contact_sigma", "must be positive");
        }
        let a = Vector2::from(c.approach_from);
        if !(a.norm() > 1e-9 && a.iter().all(|v| v.is_finite())) {
            return bad("approach_from", "must be a non-zero horizontal direction");
        }
        Ok(())
    }

    /// Plan a grasp of `target` among `obstacles` (robot base frame) on a table at height
    /// `table_z`, with the contacts felt so far, keeping the first candidate `reach` accepts.
    pub fn plan(
        &self,
        target: &ObjectGaussian,
        obstacles: &[ObjectGaussian],
        contacts: &[Contact],
        table_z: f64,
        reach: &dyn Reachability,
    ) -> Result<GraspPlan, GraspError> {
        self.check()?;
        let c = &self.config;
        let hand = &c.hand;
        let a = Vector2::from(c.approach_from).normalize();
        let y_p = Vector3::new(a.x, a.y, 0.0);
        let x_p = y_p.cross(&Vector3::z());
        let rotation =
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x_p, y_p, Vector3::z()]));
        let to_plan = |m: &Vector3<f64>, s: &Matrix3<f64>| {
            let r = rotation.matrix();
            (r.transpose() * m, r.transpose() * s * r)
        };
        let (q, sigma) = to_plan(&target.mean, &target.covariance);
        let t = Density::new(&q, &sigma).ok_or(GraspError::NotFinite {
            what: "mean or covariance",
        })?;
        if !table_z.is_finite() {
            return Err(GraspError::NotFinite {
                what: "table height",
            });
        }
        let mut objects = vec![t];
        let mut relevant = Vec::new();
        for (k, o) in obstacles.iter().enumerate() {
            if !c
                .relevance
                .counts(&target.mean, &o.mean, &o.covariance, hand)
            {
                continue;
            }
            let (m, s) = to_plan(&o.mean, &o.covariance);
            if let Some(d) = Density::new(&m, &s) {
                objects.push(d);
                relevant.push(k);
            }
        }
        let contact_cov = Matrix3::identity() * (c.contact_sigma * c.contact_sigma);
        for ct in contacts {
            let (m, s) = to_plan(&ct.point, &contact_cov);
            if let Some(d) = Density::new(&m, &s) {
                objects.push(d);
            }
        }
        let problem = Problem {
            hand,
            objects,
            weights: CostWeights {
                enclosure: c.enclosure_weight,
                delta_charge: c.delta_charge,
            },
            rotation,
            q,
        };

        // The ranges: delta from the smallest extent to the largest plus the finger length
        // (extents as standard deviations along the axes, sqrt of Sigma's diagonal).
        let s = Vector3::from_fn(|i, _| sigma[(i, i)].max(0.0).sqrt());
        let top = top_only(&target.mean, table_z, hand);
        let alphas: Vec<f64> = if top {
            vec![FRAC_PI_2]
        } else {
            vec![0.0, FRAC_PI_2]
        };
        let delta_range = |alpha: f64| {
            let mut lo = s.min();
            let mut hi = s.max() + hand.finger_length;
            if top && alpha == FRAC_PI_2 {
                lo = top_delta_min(&target.mean, table_z, hand);
                hi = hi.max(lo + hand.finger_length);
            }
            (lo, hi)
        };
        // Start beta: the hand's x (closing) axis across the smallest horizontal extension.
        let h2 = sigma.fixed_view::<2, 2>(0, 0).into_owned();
        let e = nalgebra::SymmetricEigen::new(h2);
        let minor = e.eigenvectors.column(e.eigenvalues.imin()).into_owned();
        // X = [cos b, -sin b]: beta = atan2(-X_y, X_x).
        let beta0 = wrap_beta((-minor.y).atan2(minor.x));

        // beta over the whole turn, in steps of half a turn / n: ring index k is beta0 + pi k / n
        // and its neighbours are k +- 1 modulo 2n. Eq. (8)'s symmetry of the Gaussian halves
        // beta's range for the target's terms, and the seed's grid stops there, but the hand is
        // not symmetric (one thumb, two fingers), nor are the neighbours or the arm: the descent
        // goes on past the half turn, where the hand's twin (the same pinch line, thumb and
        // fingers swapped) begins, instead of stopping at the grid's end.
        let (nb, nd) = match c.mode {
            SearchMode::FirstLocalMinimum => (c.beta_steps, c.delta_steps),
            SearchMode::Global => (c.fine_beta_steps, c.fine_delta_steps),
        };
        let ring = BetaRing::new(beta0, nb);

        let mut evaluations = 0;
        let mut minima: Vec<Candidate> = Vec::new();
        let mut grid: Vec<Candidate> = Vec::new();
        for &alpha in &alphas {
            let (lo, hi) = delta_range(alpha);
            let deltas = steps(lo, hi, nd);
            let params = |bi: usize, di: usize| GraspParams {
                alpha,
                beta: ring.beta(bi),
                delta: deltas[di],
            };
            match c.mode {
                SearchMode::FirstLocalMinimum => {
                    let mut rows: Vec<Option<Vec<CostTerms>>> = vec![None; ring.len()];
                    let mut row = |bi: usize, evaluations: &mut usize| -> Vec<CostTerms> {
                        rows[bi]
                            .get_or_insert_with(|| {
                                *evaluations += nd;
                                problem.row(alpha, ring.beta(bi), &deltas)
                            })
                            .clone()
                    };
                    // Steepest descent from the smallest delta and each start beta: the closing
                    // axis across the smallest extension gives two on the whole turn, the thumb
                    // on either side. Each minimum comes with its twin, half a turn on: often
                    // the one of the two the arm reaches (the wrist at its limit for the other).
                    let mut found: Vec<(usize, usize)> = Vec::new();
                    for start in [0, ring.twin(0)] {
                        let (mut bi, mut di) = (start, 0usize);
                        loop {
                            let here = row(bi, &mut evaluations)[di].total;
                            let mut best = (here, bi, di);
                            let mut look = |b: usize, d: usize, evaluations: &mut usize| {
                                let v = row(b, evaluations)[d].total;
                                if v < best.0 {
                                    best = (v, b, d);
                                }
                            };
                            let (before, after) = ring.neighbours(bi);
                            look(before, di, &mut evaluations);
                            look(after, di, &mut evaluations);
                            if di > 0 {
                                look(bi, di - 1, &mut evaluations);
                            }
                            if di + 1 < nd {
                                look(bi, di + 1, &mut evaluations);
                            }
                            if (best.1, best.2) == (bi, di) {
                                break;
                            }
                            (bi, di) = (best.1, best.2);
                        }
                        for k in [bi, ring.twin(bi)] {
                            if !found.contains(&(k, di)) {
                                found.push((k, di));
                            }
                        }
                    }
                    for (k, di) in found {
                        let terms = row(k, &mut evaluations)[di];
                        minima.push(problem.candidate(params(k, di), terms));
                    }
                }
                SearchMode::Global => {
                    let all: Vec<Vec<CostTerms>> = (0..ring.len())
                        .map(|bi| problem.row(alpha, ring.beta(bi), &deltas))
                        .collect();
                    evaluations += ring.len() * nd;
                    for (bi, row) in all.iter().enumerate() {
                        let (before, after) = ring.neighbours(bi);
                        for (di, terms) in row.iter().enumerate() {
                            let v = terms.total;
                            let mut lower = [all[before][di].total, all[after][di].total]
                                .into_iter()
                                .chain(di.checked_sub(1).map(|d| row[d].total))
                                .chain(row.get(di + 1).map(|t| t.total));
                            let cand = problem.candidate(params(bi, di), *terms);
                            if lower.all(|w| w >= v) {
                                minima.push(cand.clone());
                            }
                            grid.push(cand);
                        }
                    }
                }
            }
        }
        // The candidate itself must clear the table and fit the object in the hand
        // (`feasibility.rs`); the narrowest width seen says why when nothing fits.
        let opening = feasibility::opening(hand);
        let narrowest = std::cell::Cell::new(f64::INFINITY);
        let feasible = |c: &Candidate| {
            let width = feasibility::width_across(&c.params, &sigma);
            narrowest.set(narrowest.get().min(width));
            width <= opening && feasibility::clears_table(hand, &c.params, &q, table_z)
        };
        minima.retain(|c| feasible(c));
        let by_cost = |a: &Candidate, b: &Candidate| a.terms.total.total_cmp(&b.terms.total);
        minima.sort_by(by_cost);
        let best_cost = minima.first().map_or(f64::INFINITY, |m| m.terms.total);
        let mut checked = 0;
        let mut candidates = minima;
        let mut found = accept(&mut candidates, reach, &mut checked, c.max_reach_checks);
        // Every local minimum is out of reach: try the coarse grid over the whole turn in order
        // of cost, without the poses already checked.
        if found.is_none() && grid.is_empty() {
            let ring = BetaRing::new(beta0, c.beta_steps);
            for &alpha in &alphas {
                let (lo, hi) = delta_range(alpha);
                let deltas = steps(lo, hi, c.delta_steps);
                for bi in 0..ring.len() {
                    let beta = ring.beta(bi);
                    let row = problem.row(alpha, beta, &deltas);
                    evaluations += deltas.len();
                    for (di, terms) in row.into_iter().enumerate() {
                        let p = GraspParams {
                            alpha,
                            beta,
                            delta: deltas[di],
                        };
                        grid.push(problem.candidate(p, terms));
                    }
                }
            }
        }
        if found.is_none() {
            grid.retain(|g| {
                feasible(g) && !candidates.iter().any(|m| same_pose(&m.params, &g.params))
            });
            grid.sort_by(by_cost);
            candidates.extend(grid);
            found = accept(&mut candidates, reach, &mut checked, c.max_reach_checks);
        }
        if let Some(k) = found {
            let chosen = candidates[k].clone();
            return Ok(GraspPlan {
                chosen,
                candidates,
                relevant_obstacles: relevant,
                top_only: top,
                evaluations,
            });
        }
        if checked == 0 && narrowest.get() > opening {
            return Err(GraspError::TooWide {
                width: narrowest.get(),
                opening,
            });
        }
        Err(GraspError::Unreachable { checked, best_cost })
    }
}

/// The betas of the search: a whole turn from the start beta in steps of half a turn / n, so
/// that index k + n is index k's twin (thumb and fingers swapped) and the last index's
/// neighbour is the first.
struct BetaRing {
    start: f64,
    n: usize,
}

impl BetaRing {
    fn new(start: f64, n: usize) -> Self {
        Self { start, n }
    }

    fn len(&self) -> usize {
        2 * self.n
    }

    /// Ring index `k`'s beta, in [-pi/2, 3pi/2).
    fn beta(&self, k: usize) -> f64 {
        let b = self.start + PI * k as f64 / self.n as f64;
        (b + FRAC_PI_2).rem_euclid(2.0 * PI) - FRAC_PI_2
    }

    /// The indices before and after `k` on the ring.
    fn neighbours(&self, k: usize) -> (usize, usize) {
        let m = self.len();
        ((k + m - 1) % m, (k + 1) % m)
    }

    /// The index half a turn from `k`.
    fn twin(&self, k: usize) -> usize {
        (k + self.n) % self.len()
    }
}

/// Whether two grasps are the same pose (beta compared modulo a whole turn).
fn same_pose(a: &GraspParams, b: &GraspParams) -> bool {
    let turn = (a.beta - b.beta).rem_euclid(2.0 * PI);
    (a.alpha - b.alpha).abs() < 1e-9
        && (a.delta - b.delta).abs() < 1e-9
        && (turn < 1e-9 || 2.0 * PI - turn < 1e-9)
}

/// Check candidates in order until one is reachable; its index.
fn accept(
    candidates: &mut [Candidate],
    reach: &dyn Reachability,
    checked: &mut usize,
    limit: usize,
) -> Option<usize> {
    for (k, cand) in candidates.iter_mut().enumerate() {
        if cand.reachable.is_some() {
            continue;
        }
        if *checked >= limit {
            return None;
        }
        *checked += 1;
        cand.joints = reach.reach(&cand.palm_in_robot_base);
        cand.reachable = Some(cand.joints.is_some());
        if cand.joints.is_some() {
            return Some(k);
        }
    }
    None
}
