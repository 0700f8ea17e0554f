//! Clusters joined into one: a union-find over cluster indices, and the gathering of the joined
//! clusters' pixels. Both the gap bridging (`gaps.rs`) and the appendage rule
//! (`appendages.rs`) decide joins pair by pair, each against the clusters as joined so far, and
//! then hand back the pixel lists of the result.

/// Which cluster each cluster has been joined into, with the pixels of every joined set.
#[derive(Debug, Clone)]
pub struct ClusterJoins {
    parent: Vec<usize>,
    pixels: Vec<usize>,
}

impl ClusterJoins {
    /// Every one of `clusters` on its own.
    pub fn new(clusters: &[Vec<u32>]) -> Self {
        Self {
            parent: (0..clusters.len()).collect(),
            pixels: clusters.iter().map(Vec::len).collect(),
        }
    }

    /// The cluster that stands for the set `k` is in (path halving on the way).
    pub fn root(&mut self, mut k: usize) -> usize {
        while self.parent[k] != k {
            self.parent[k] = self.parent[self.parent[k]];
            k = self.parent[k];
        }
        k
    }

    /// Pixels of the set whose root is `root`.
    pub fn pixels(&self, root: usize) -> usize {
        self.pixels[root]
    }

    /// Joins the set rooted at `from` into the set rooted at `into` (both roots, distinct).
    pub fn join(&mut self, into: usize, from: usize) {
        debug_assert!(self.parent[into] == into && self.parent[from] == from && into != from);
        self.parent[from] = into;
        self.pixels[into] += self.pixels[from];
    }

    /// The pixels of each joined set, sorted, in the order of the sets' roots.
    pub fn gather(mut self, clusters: Vec<Vec<u32>>) -> Vec<Vec<u32>> {
        let mut merged: Vec<Vec<u32>> = vec![Vec::new(); clusters.len()];
        for (k, members) in clusters.into_iter().enumerate() {
            let r = self.root(k);
            merged[r].extend(members);
        }
        merged
            .into_iter()
            .filter(|m| !m.is_empty())
            .map(|mut m| {
                m.sort_unstable();
                m
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joined_sets_are_gathered_sorted_under_their_roots() {
        let clusters = vec![vec![4, 5], vec![0, 9], vec![2], vec![7]];
        let mut j = ClusterJoins::new(&clusters);
        j.join(0, 3);
        let (a, b) = (j.root(3), j.root(1));
        j.join(b, a);
        assert_eq!(j.root(3), 1);
        assert_eq!(j.pixels(1), 5);
        assert_eq!(j.gather(clusters), [vec![0, 4, 5, 7, 9], vec![2]]);
    }
}
