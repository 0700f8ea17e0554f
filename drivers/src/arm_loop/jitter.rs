//! How well a loop kept its pace: wake-up lateness (timer-paced) or cycle-interval overrun
//! (device-paced), as a 1 µs histogram, and the cycles that were missed.

use std::time::Duration;

/// Lateness and missed cycles of an arm loop.
#[derive(Debug, Clone, PartialEq)]
pub struct JitterStats {
    /// Cycles run.
    pub cycles: u64,
    /// Cycles missed: deadlines passed while a cycle was still running (timer-paced), or
    /// measurements that did not come within 1.5 periods of the previous one (device-paced).
    pub missed: u64,
    /// Lateness histogram in microsecond bins; later ones land in `overflow`.
    histogram: Vec<u64>,
    overflow: u64,
    max: Duration,
}

/// Bins of the lateness histogram: 1 µs each, up to 50 ms. Allocated once, before the loop.
const BINS: usize = 50_000;

impl JitterStats {
    /// No cycles yet.
    pub(crate) fn new() -> Self {
        Self {
            cycles: 0,
            missed: 0,
            histogram: vec![0; BINS],
            overflow: 0,
            max: Duration::ZERO,
        }
    }

    /// `cycles` cycles, every one on time.
    pub(crate) fn on_time(cycles: u64) -> Self {
        let mut stats = Self::new();
        stats.cycles = cycles;
        if let Some(first) = stats.histogram.first_mut() {
            *first = cycles;
        }
        stats
    }

    /// Counts one cycle that started `lateness` after it should have.
    pub(crate) fn record(&mut self, lateness: Duration) {
        self.cycles += 1;
        self.max = self.max.max(lateness);
        match usize::try_from(lateness.as_micros())
            .ok()
            .and_then(|us| self.histogram.get_mut(us))
        {
            Some(bin) => *bin += 1,
            None => self.overflow += 1,
        }
    }

    /// The lateness below which a fraction `p` (0..1) of the cycles fell: the upper edge of its
    /// 1 µs bin, never more than the maximum seen (the maximum, too, when it lies beyond the
    /// histogram).
    pub fn percentile(&self, p: f64) -> Duration {
        let want = ((self.cycles as f64) * p.clamp(0.0, 1.0)).ceil() as u64;
        let mut seen = 0;
        for (us, n) in self.histogram.iter().enumerate() {
            seen += n;
            if seen >= want.max(1) {
                return Duration::from_micros(us as u64 + 1).min(self.max);
            }
        }
        self.max
    }

    /// The largest lateness seen.
    pub fn max(&self) -> Duration {
        self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_come_from_the_histogram() {
        let mut s = JitterStats::new();
        for us in 0..100 {
            s.record(Duration::from_micros(us));
        }
        assert_eq!(s.percentile(0.5), Duration::from_micros(50));
        assert_eq!(s.max(), Duration::from_micros(99));
    }

    #[test]
    fn a_lateness_beyond_the_histogram_is_counted_and_is_the_maximum() {
        let mut s = JitterStats::new();
        s.record(Duration::from_secs(3));
        assert_eq!(s.cycles, 1);
        assert_eq!(s.percentile(0.99), Duration::from_secs(3));
    }
}
