//! The seed experiment's protocol (seed paper, section VII-A and Table I): each of the 15
//! household objects alone on the table, grasped the published number of times; a trial succeeds
//! when the object "was lifted from the table, and held in the hand for at least 10 seconds".

/// One row of Table I as published: the object (by its simulator library name), its printed
/// size (W x H x D, cm), and the published successes and trials.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PublishedRow {
    /// Library name (`rosie sim objects`).
    pub object: &'static str,
    /// Size as printed (cm).
    pub size_cm: [u32; 3],
    /// Published successes.
    pub successes: u32,
    /// Published trials.
    pub trials: u32,
}

/// Table I of the seed paper, in its order (48 of 59).
pub const TABLE1: [PublishedRow; 15] = [
    row("tape_roll", [5, 5, 4], 2, 4),
    row("white_porcelain_cup", [6, 6, 4], 4, 4),
    row("blue_porcelain_cup", [6, 6, 4], 3, 4),
    row("coffee_filters_small", [2, 5, 7], 2, 2),
    row("paper_towel", [28, 7, 7], 4, 4),
    row("coffee_filters_big", [4, 8, 20], 4, 4),
    row("assam_tea_box", [7, 10, 17], 4, 4),
    row("can_of_peas", [11, 7, 7], 4, 4),
    row("soup_box", [11, 7, 7], 4, 4),
    row("green_teapot", [22, 17, 12], 1, 1),
    row("peppermint_tea_box", [16, 7, 6], 4, 4),
    row("shower_gel", [17, 8, 3], 1, 8),
    row("iced_tea", [27, 10, 10], 4, 4),
    row("cookies", [22, 7, 4], 4, 4),
    row("paper_cup", [6, 6, 4], 3, 4),
];

const fn row(object: &'static str, size_cm: [u32; 3], successes: u32, trials: u32) -> PublishedRow {
    PublishedRow {
        object,
        size_cm,
        successes,
        trials,
    }
}

/// How long the object must stay in the hand (s).
pub const HOLD_S: f64 = 10.0;

/// Where a trial places its object (world frame, m): x 0.50-0.72, y -0.25-0.10, any yaw. The
/// region of the arm-motion benchmark (`table1_reach`): the front of the table the arm reaches
/// from the top and the side; the paper does not say where on the table its objects stood.
pub const REGION: [f64; 4] = [0.50, -0.25, 0.72, 0.10];

/// Robot time a trial may take before it counts as failed (s): three attempts of about 30 s
/// each and their retries.
pub const TRIAL_LIMIT_S: f64 = 240.0;

/// The Wilson score interval at 95 % (z = 1.96) for `k` successes in `n` trials: `(low, high)`,
/// as fractions. `(0, 1)` for no trials.
pub fn wilson(k: u32, n: u32) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n, z) = (f64::from(k), f64::from(n), 1.96_f64);
    let p = k / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_published_table_totals_48_of_59_and_names_library_objects() {
        let (k, n) = TABLE1
            .iter()
            .fold((0, 0), |(k, n), r| (k + r.successes, n + r.trials));
        assert_eq!((k, n), (48, 59));
        for r in TABLE1 {
            assert!(
                rosie_sim::library::object(r.object).is_some(),
                "{}",
                r.object
            );
        }
    }

    #[test]
    fn wilson_matches_known_values() {
        // 48 of 59: 0.6962-0.8926 (the formula worked by hand).
        let (lo, hi) = wilson(48, 59);
        assert!(
            (lo - 0.6962).abs() < 1e-4 && (hi - 0.8926).abs() < 1e-4,
            "{lo} {hi}"
        );
        assert_eq!(wilson(0, 0), (0.0, 1.0));
        let (lo, hi) = wilson(4, 4);
        assert!(lo > 0.5 && hi == 1.0);
    }
}
