//! Throttling of repeated warnings (rejected or undecodable inputs), so
//! that a flood of bad samples cannot flood `/rosout` or grow memory.

use std::time::Duration;

/// Rejection warnings on one input topic: a burst of up to
/// [`WARN_BURST`], then at most one per [`WARN_PERIOD`] (as rclcpp's
/// `RCLCPP_WARN_THROTTLE`, with a small burst so that a few distinct
/// mistakes in a row are each shown); the rest are counted and the count
/// goes into the next warning. Every refusal is still counted in
/// `/diagnostics`.
pub const WARN_PERIOD: Duration = Duration::from_secs(1);
pub const WARN_BURST: f64 = 10.0;

/// A token bucket of warnings.
#[derive(Debug)]
pub struct Throttle {
    period: Duration,
    tokens: f64,
    last: Option<std::time::Instant>,
    suppressed: u64,
}

impl Throttle {
    pub fn new(period: Duration) -> Throttle {
        Throttle {
            period,
            tokens: WARN_BURST,
            last: None,
            suppressed: 0,
        }
    }

    /// Whether a warning at `now` goes out: `Some(n)` with the number held
    /// back since the last one, or `None` (held back and counted).
    pub fn admit(&mut self, now: std::time::Instant) -> Option<u64> {
        if let Some(t) = self.last {
            let refill = now.duration_since(t).as_secs_f64() / self.period.as_secs_f64();
            self.tokens = (self.tokens + refill).min(WARN_BURST);
        }
        self.last = Some(now);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            Some(std::mem::take(&mut self.suppressed))
        } else {
            self.suppressed += 1;
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_are_throttled_to_a_burst_then_one_per_period() {
        let mut t = Throttle::new(WARN_PERIOD);
        let t0 = std::time::Instant::now();
        // 20 kHz for 3 s: the burst, then one per second.
        let admitted: Vec<(usize, u64)> = (0..60_000)
            .filter_map(|i| {
                t.admit(t0 + Duration::from_micros(50 * i as u64))
                    .map(|n| (i, n))
            })
            .collect();
        assert_eq!(admitted.len(), WARN_BURST as usize + 2, "{admitted:?}");
        // What was held back is reported, and nothing is lost in the counts.
        let reported: u64 = admitted.iter().map(|(_, n)| n).sum();
        assert_eq!(reported + admitted.len() as u64 + t.suppressed, 60_000);
    }
}
