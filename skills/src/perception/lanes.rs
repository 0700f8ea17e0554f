//! Sums over many values in independent lanes: item 0, N, 2N, ... into the first lane, 1, N + 1,
//! ... into the next, the lanes added at the end by the caller. Why: a single running sum makes
//! each addition wait for the last (four cycles of latency each in f64), and the compiler may
//! not reorder floating-point additions to break that chain; N lanes keep N additions under way
//! and let the loop vectorise. The per-point sums of the plane fit and the visible area go
//! through here (`plane.rs`, `pitch.rs`), so the order of every addition is fixed in one place.

/// Calls `add(lane, item)` for every item of `items`, item `k` with lane `k % N` (below `N`:
/// the caller's accumulators are arrays of `N`, one per lane, so a lane's several sums stay in
/// arrays of their own, which the compiler vectorises).
#[inline]
pub fn for_each_in_lanes<T, const N: usize>(items: &[T], mut add: impl FnMut(usize, &T)) {
    let (chunks, rest) = items.as_chunks::<N>();
    for chunk in chunks {
        for (lane, item) in chunk.iter().enumerate() {
            add(lane, item);
        }
    }
    for (lane, item) in rest.iter().enumerate() {
        add(lane, item);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn item_k_goes_into_lane_k_mod_n() {
        let items: Vec<usize> = (0..11).collect();
        let mut lanes = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
        for_each_in_lanes::<_, 4>(&items, |lane, &k| lanes[lane].push(k));
        assert_eq!(
            lanes,
            [vec![0, 4, 8], vec![1, 5, 9], vec![2, 6, 10], vec![3, 7]]
        );
        let mut calls = 0;
        for_each_in_lanes::<usize, 4>(&[], |_, _| calls += 1);
        assert_eq!(calls, 0);
    }
}
