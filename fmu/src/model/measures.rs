//! The ride-comfort and road-holding measures of issue 18 (docs/MEASURES.md), as running
//! accumulators over the same grid samples as [`super::aggregates`]: the W_k-weighted
//! seat acceleration (RMS, vibration dose value, crest factor) and the dynamic tyre
//! forces (RMS and peak over the static wheel load, fraction of time with a negative
//! total tyre force).

use super::Parameters;

/// Standard gravity (ISO 80000-3), m/s^2.
pub(crate) const GRAVITY: f64 = 9.80665;

/// Static wheel loads `[front, rear]`, N: the weight each tyre carries at rest.
///
/// The sprung mass `m_s` (at its centre of mass) and the seat with driver `m_c` (at `r`
/// ahead of it) rest on the suspensions, the front one `l_1` ahead and the rear one
/// `l_2` behind; the vertical balance and the moments about the centre of mass give
/// `S_1 + S_2 = (m_s + m_c) g` and `S_1 l_1 - S_2 l_2 = m_c g r`, hence
/// `S_1 = g ((m_s + m_c) l_2 + m_c r) / (l_1 + l_2)`,
/// `S_2 = g ((m_s + m_c) l_1 - m_c r) / (l_1 + l_2)`; each tyre also carries its unsprung
/// mass: `F_1 = S_1 + m_1 g`, `F_2 = S_2 + m_2 g`.
pub(crate) fn static_wheel_loads(p: &Parameters) -> [f64; 2] {
    let wheelbase = p.l_1 + p.l_2;
    let body = p.m_s + p.m_c;
    [
        GRAVITY * ((body * p.l_2 + p.m_c * p.r) / wheelbase + p.m_1),
        GRAVITY * ((body * p.l_1 - p.m_c * p.r) / wheelbase + p.m_2),
    ]
}

/// Accumulators over the grid samples seen so far, the initial sample included (the
/// sample count is the one of [`super::aggregates::Aggregates`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Measures {
    /// Sum of `a_w^2` and of `a_w^4` over the samples, and the peak of `|a_w|`.
    pub weighted_sum_of_squares: f64,
    pub weighted_sum_of_fourth_powers: f64,
    pub weighted_peak: f64,
    /// Per axle: sum of the squared dynamic tyre force (N^2) and its peak magnitude (N).
    pub tyre_sum_of_squares: [f64; 2],
    pub tyre_peak: [f64; 2],
    /// Per axle: samples at which static + dynamic tyre force < 0.
    pub lift_off_samples: [u64; 2],
}

impl Measures {
    /// One grid sample: the weighted seat acceleration, the dynamic tyre forces
    /// `k_p (z_p - z)` and the static wheel loads.
    #[inline(always)]
    pub fn record(&mut self, weighted: f64, tyre_forces: [f64; 2], static_loads: [f64; 2]) {
        let square = weighted * weighted;
        self.weighted_sum_of_squares += square;
        self.weighted_sum_of_fourth_powers =
            square.mul_add(square, self.weighted_sum_of_fourth_powers);
        self.weighted_peak = self.weighted_peak.max(weighted.abs());
        for axle in 0..2 {
            let force = tyre_forces[axle];
            self.tyre_sum_of_squares[axle] = force.mul_add(force, self.tyre_sum_of_squares[axle]);
            self.tyre_peak[axle] = self.tyre_peak[axle].max(force.abs());
            self.lift_off_samples[axle] += u64::from(static_loads[axle] + force < 0.0);
        }
    }

    /// The outputs over `samples` grid samples `h_internal` apart.
    pub fn values(&self, samples: u64, h_internal: f64, static_loads: [f64; 2]) -> MeasureValues {
        let n = samples.max(1) as f64;
        let awk = (self.weighted_sum_of_squares / n).sqrt();
        let ratio = |force: f64, axle: usize| {
            if static_loads[axle] > 0.0 {
                force / static_loads[axle]
            } else {
                f64::NAN
            }
        };
        let rms = |axle: usize| ratio((self.tyre_sum_of_squares[axle] / n).sqrt(), axle);
        MeasureValues {
            awk_seat: awk,
            vdv_seat: (self.weighted_sum_of_fourth_powers * h_internal)
                .sqrt()
                .sqrt(),
            crest_seat: if awk > 0.0 {
                self.weighted_peak / awk
            } else {
                0.0
            },
            dtl_rms: [rms(0), rms(1)],
            dtl_peak: [ratio(self.tyre_peak[0], 0), ratio(self.tyre_peak[1], 1)],
            lift_off: self.lift_off_samples.map(|count| count as f64 / n),
        }
    }
}

/// The measures as the FMU reports them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MeasureValues {
    pub awk_seat: f64,
    pub vdv_seat: f64,
    pub crest_seat: f64,
    pub dtl_rms: [f64; 2],
    pub dtl_peak: [f64; 2],
    pub lift_off: [f64; 2],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_loads_balance_the_weight_and_the_moments() {
        for r in [0.0, 0.25, 0.5] {
            let p = Parameters {
                r,
                ..Parameters::default()
            };
            let [f1, f2] = static_wheel_loads(&p);
            let weight = GRAVITY * (p.m_s + p.m_c + p.m_1 + p.m_2);
            assert!((f1 + f2 - weight).abs() < 1e-9 * weight);
            // Moments about the centre of mass of the forces on sprung mass plus seat.
            let (s1, s2) = (f1 - p.m_1 * GRAVITY, f2 - p.m_2 * GRAVITY);
            let moment = s1 * p.l_1 - s2 * p.l_2 - p.m_c * GRAVITY * r;
            assert!(moment.abs() < 1e-9 * weight, "r = {r}: moment {moment}");
        }
        // The default car: about 5.5 kN front and 3.2 kN rear.
        let [f1, f2] = static_wheel_loads(&Parameters::default());
        assert!(f1 > f2, "the centre of mass is nearer the front axle");
        let seat_forward = static_wheel_loads(&Parameters {
            r: 0.5,
            ..Parameters::default()
        });
        assert!(seat_forward[0] > f1 && seat_forward[1] < f2);
    }

    #[test]
    fn measures_follow_their_definitions() {
        let loads = [1000.0, 500.0];
        let mut m = Measures::default();
        m.record(0.0, [0.0, 0.0], loads);
        m.record(2.0, [-1200.0, 100.0], loads);
        m.record(-1.0, [300.0, -400.0], loads);
        m.record(1.0, [0.0, -600.0], loads);
        let v = m.values(4, 0.5, loads);
        assert_eq!(v.awk_seat, (6.0f64 / 4.0).sqrt());
        assert!((v.vdv_seat - 9.0f64.powf(0.25)).abs() < 1e-15);
        assert_eq!(v.crest_seat, 2.0 / (6.0f64 / 4.0).sqrt());
        let front_rms = ((1200.0f64.powi(2) + 300.0f64.powi(2)) / 4.0).sqrt() / 1000.0;
        assert!((v.dtl_rms[0] - front_rms).abs() < 1e-15);
        assert_eq!(v.dtl_peak, [1.2, 1.2]);
        assert_eq!(v.lift_off, [0.25, 0.25]);
        let at_rest = Measures::default().values(1, 1e-3, loads);
        assert_eq!((at_rest.crest_seat, at_rest.awk_seat), (0.0, 0.0));
        let tipped = m.values(4, 0.5, [1000.0, -1.0]);
        assert!(tipped.dtl_rms[1].is_nan() && tipped.dtl_peak[0] == 1.2);
    }
}
