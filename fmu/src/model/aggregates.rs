//! Running aggregates of the five objective signals (MODEL.md §3) over the samples of the
//! internal grid: peak of the absolute value, RMS, and the signed extremes of the seat
//! acceleration (MODEL.md §3, Monte Carlo check).

/// Signals in this order: seat acceleration, front and rear wheel speed, front and rear
/// suspension travel.
pub(crate) const SIGNALS: usize = 5;

/// Accumulators over the grid samples seen so far, the initial sample included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Aggregates {
    pub peak: [f64; SIGNALS],
    pub sum_of_squares: [f64; SIGNALS],
    pub min_acc_seat: f64,
    pub max_acc_seat: f64,
    pub samples: u64,
}

impl Aggregates {
    /// Starts from one sample, the state at the start time.
    pub fn starting_at(signals: [f64; SIGNALS]) -> Self {
        let mut aggregates = Aggregates {
            peak: [0.0; SIGNALS],
            sum_of_squares: [0.0; SIGNALS],
            min_acc_seat: signals[0],
            max_acc_seat: signals[0],
            samples: 0,
        };
        aggregates.record(signals);
        aggregates
    }

    #[inline(always)]
    pub fn record(&mut self, signals: [f64; SIGNALS]) {
        for ((peak, sum), s) in self
            .peak
            .iter_mut()
            .zip(&mut self.sum_of_squares)
            .zip(signals)
        {
            *peak = peak.max(s.abs());
            *sum = s.mul_add(s, *sum);
        }
        self.min_acc_seat = self.min_acc_seat.min(signals[0]);
        self.max_acc_seat = self.max_acc_seat.max(signals[0]);
        self.samples += 1;
    }

    /// Root mean square of each signal over the samples.
    pub fn rms(&self) -> [f64; SIGNALS] {
        let n = self.samples.max(1) as f64;
        self.sum_of_squares.map(|s| (s / n).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_rms_and_extremes_follow_their_definitions() {
        let mut agg = Aggregates::starting_at([0.0; SIGNALS]);
        agg.record([3.0, -1.0, 0.0, 2.0, 0.0]);
        agg.record([-4.0, 1.0, 0.0, -2.0, 0.0]);
        assert_eq!(agg.samples, 3);
        assert_eq!(agg.peak, [4.0, 1.0, 0.0, 2.0, 0.0]);
        assert_eq!((agg.min_acc_seat, agg.max_acc_seat), (-4.0, 3.0));
        let rms = agg.rms();
        assert!((rms[0] - (25.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((rms[3] - (8.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}
