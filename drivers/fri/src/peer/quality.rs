//! How the simulated controller rates its link, from the answers of its recent cycles.
//!
//! The KRC's own rating depends on thresholds set in its FRI configuration, which the public
//! documentation does not give; this model rates the share of the last `window` cycles that
//! went unanswered: none PERFECT, up to 10 % OK, up to 25 % BAD, more UNACCEPTABLE. So 5 % loss
//! each way (about 10 % of cycles unanswered) is commanded through at OK or BAD, a clean link
//! earns the PERFECT that entering command mode needs after 0.2 s, and 20 losses in a row alone
//! still rate BAD: they stop the arm through the remote's loss check and the controller's own
//! communication check, not through the rating.

/// A ring of the last cycles' answered flags.
#[derive(Debug, Clone)]
pub(crate) struct QualityWindow {
    answered: [bool; Self::WINDOW],
    next: usize,
    misses: usize,
}

impl QualityWindow {
    /// Cycles rated: 100, 0.2 s at 500 Hz.
    pub(crate) const WINDOW: usize = 100;

    pub(crate) fn new() -> Self {
        Self {
            answered: [true; Self::WINDOW],
            next: 0,
            misses: 0,
        }
    }

    pub(crate) fn record(&mut self, answered: bool) {
        if !self.answered[self.next] {
            self.misses -= 1;
        }
        self.answered[self.next] = answered;
        if !answered {
            self.misses += 1;
        }
        self.next = (self.next + 1) % Self::WINDOW;
    }

    /// Share of the window's cycles unanswered (the window starts full of answered cycles, so
    /// the first few misses of a link do not rate as a high share of a handful).
    pub(crate) fn miss_rate(&self) -> f64 {
        self.misses as f64 / Self::WINDOW as f64
    }

    pub(crate) fn quality(&self) -> crate::modes::Quality {
        use crate::modes::Quality;
        let r = self.miss_rate();
        if self.misses == 0 {
            Quality::Perfect
        } else if r <= 0.10 {
            Quality::Ok
        } else if r <= 0.25 {
            Quality::Bad
        } else {
            Quality::Unacceptable
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::Quality;

    #[test]
    fn the_rating_follows_the_window() {
        let mut w = QualityWindow::new();
        for _ in 0..100 {
            w.record(true);
        }
        assert_eq!(w.quality(), Quality::Perfect);
        for _ in 0..20 {
            w.record(false);
        }
        assert_eq!(w.quality(), Quality::Bad);
        for _ in 0..10 {
            w.record(false);
        }
        assert_eq!(w.quality(), Quality::Unacceptable);
        for _ in 0..100 {
            w.record(true);
        }
        assert_eq!(w.quality(), Quality::Perfect);
    }
}
