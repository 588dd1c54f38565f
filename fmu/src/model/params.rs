//! The parameter set: MODEL.md defaults, validation with messages that name the fix, and the
//! keys that decide when a cached road or discretisation can be reused.

use super::{ModelError, Parameters, RoadType};

impl Default for Parameters {
    /// MODEL.md §1-2 values: the paper's Table 2 with the fixed units, design point in the
    /// middle of the bounds, ISO 8608 class C random road.
    fn default() -> Self {
        Parameters {
            k_ss: 100_000.0,
            c_ss: 2_500.0,
            k_s1: 15_000.0,
            c_s1: 1_250.0,
            k_s2: 15_000.0,
            c_s2: 1_250.0,
            r: 0.25,
            m_1: 40.0,
            m_2: 40.0,
            m_c: 75.0,
            m_s: 730.0,
            i_s: 1230.0,
            k_p1: 175_500.0,
            k_p2: 175_500.0,
            l_1: 1.011,
            l_2: 1.803,
            road_type: RoadType::Random,
            road_seed: 1,
            n_c: 0.01,
            n_0: 0.1,
            g_q: 256e-6,
            v_0: 0.0,
            a: 3.6,
            road_dx: 0.01,
            bump_height: 0.05,
            bump_length: 1.0,
            bump_start: 5.0,
            bump_spacing: 5.0,
            h_internal: 1e-3,
            iso_weighting: true,
        }
    }
}

/// The largest internal step accepted, s: beyond it the 1 ms road sampling of the
/// default set-up is lost and nothing checks the road's bandwidth any more.
pub(crate) const MAX_H_INTERNAL: f64 = 0.1;

/// The smallest internal step accepted, s (the `min` of `h_internal` in the model
/// description).
pub(crate) const MIN_H_INTERNAL: f64 = 1e-6;

/// The smallest mass accepted, kg, for each of `m_1`, `m_2`, `m_c`, `m_s`, and the
/// smallest pitch inertia, kg m^2 (for `I_s`): a gram, far below any vehicle part and
/// still computable with the other parameters at their defaults (the fastest rate of
/// the default stiffnesses over it stays within the discretisation's limit).
pub(crate) const MIN_MASS: f64 = 1e-3;

/// The smallest tyre stiffness accepted, N/m (`k_p1`, `k_p2`).
pub(crate) const MIN_TYRE_STIFFNESS: f64 = 1.0;

/// The smallest lengths accepted, m: the random road's grid step `road_dx` and the bump
/// length `bump_length` (a micrometre).
pub(crate) const MIN_ROAD_LENGTH: f64 = 1e-6;

/// The smallest cut-off spatial frequency of the random road accepted, 1/m (`n_c`).
pub(crate) const MIN_CUT_OFF: f64 = 1e-6;

/// How many Real parameters there are (all but `road_type`, `road_seed` and
/// `iso_weighting`).
pub(crate) const REAL_FIELD_COUNT: usize = 27;

impl Parameters {
    /// Every field as (name, value), in one fixed order: the single list used by
    /// validation and by the state's byte format.
    pub(crate) fn real_fields(&self) -> [(&'static str, f64); REAL_FIELD_COUNT] {
        [
            ("k_ss", self.k_ss),
            ("c_ss", self.c_ss),
            ("k_s1", self.k_s1),
            ("c_s1", self.c_s1),
            ("k_s2", self.k_s2),
            ("c_s2", self.c_s2),
            ("r", self.r),
            ("m_1", self.m_1),
            ("m_2", self.m_2),
            ("m_c", self.m_c),
            ("m_s", self.m_s),
            ("I_s", self.i_s),
            ("k_p1", self.k_p1),
            ("k_p2", self.k_p2),
            ("l_1", self.l_1),
            ("l_2", self.l_2),
            ("n_c", self.n_c),
            ("n_0", self.n_0),
            ("G_q", self.g_q),
            ("v_0", self.v_0),
            ("a", self.a),
            ("road_dx", self.road_dx),
            ("bump_height", self.bump_height),
            ("bump_length", self.bump_length),
            ("bump_start", self.bump_start),
            ("bump_spacing", self.bump_spacing),
            ("h_internal", self.h_internal),
        ]
    }

    /// Builds a parameter set from the values of [`Parameters::real_fields`] (same order)
    /// plus the three discrete fields.
    pub(crate) fn from_real_fields(
        values: &[f64; REAL_FIELD_COUNT],
        (road_type, road_seed, iso_weighting): (RoadType, i32, bool),
    ) -> Parameters {
        let [
            k_ss,
            c_ss,
            k_s1,
            c_s1,
            k_s2,
            c_s2,
            r,
            m_1,
            m_2,
            m_c,
            m_s,
            i_s,
            k_p1,
            k_p2,
            l_1,
            l_2,
            n_c,
            n_0,
            g_q,
            v_0,
            a,
            road_dx,
            bump_height,
            bump_length,
            bump_start,
            bump_spacing,
            h_internal,
        ] = *values;
        Parameters {
            k_ss,
            c_ss,
            k_s1,
            c_s1,
            k_s2,
            c_s2,
            r,
            m_1,
            m_2,
            m_c,
            m_s,
            i_s,
            k_p1,
            k_p2,
            l_1,
            l_2,
            road_type,
            road_seed,
            n_c,
            n_0,
            g_q,
            v_0,
            a,
            road_dx,
            bump_height,
            bump_length,
            bump_start,
            bump_spacing,
            h_internal,
            iso_weighting,
        }
    }

    /// The parameters that must be positive, with the smallest value accepted for each
    /// (the `min` the model description declares: FMI bounds are inclusive, so a
    /// declared minimum of 0 would admit a value the model cannot use). The stiffnesses
    /// of the seat and the suspensions are bounded well above 0 by their design bounds
    /// (and refused at 0 and below), `h_internal` by [`MIN_H_INTERNAL`].
    pub(crate) fn strictly_positive(&self) -> [(&'static str, f64, f64, &'static str); 10] {
        [
            ("m_1", self.m_1, MIN_MASS, "kg"),
            ("m_2", self.m_2, MIN_MASS, "kg"),
            ("m_c", self.m_c, MIN_MASS, "kg"),
            ("m_s", self.m_s, MIN_MASS, "kg"),
            ("I_s", self.i_s, MIN_MASS, "kg m^2"),
            ("k_p1", self.k_p1, MIN_TYRE_STIFFNESS, "N/m"),
            ("k_p2", self.k_p2, MIN_TYRE_STIFFNESS, "N/m"),
            ("road_dx", self.road_dx, MIN_ROAD_LENGTH, "m"),
            ("n_c", self.n_c, MIN_CUT_OFF, "1/m"),
            ("bump_length", self.bump_length, MIN_ROAD_LENGTH, "m"),
        ]
    }

    /// Checks that the parameters describe a physical, computable model.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (name, value) in self.real_fields() {
            if !value.is_finite() {
                return Err(ModelError(format!(
                    "parameter {name} = {value} is not a finite number; set it to a finite value"
                )));
            }
        }
        for (name, value, minimum, unit) in self.strictly_positive() {
            if value < minimum {
                return Err(ModelError(format!(
                    "parameter {name} = {value} must be >= {minimum} ({unit}): it must be \
                     positive, and {minimum} is the smallest value accepted; set a value at or \
                     above it"
                )));
            }
        }
        for (name, value) in [
            ("k_ss", self.k_ss),
            ("k_s1", self.k_s1),
            ("k_s2", self.k_s2),
        ] {
            if value <= 0.0 {
                return Err(ModelError(format!(
                    "parameter {name} = {value} must be > 0 (N/m); set a positive value"
                )));
            }
        }
        let non_negative = [
            ("c_ss", self.c_ss, "N s/m"),
            ("c_s1", self.c_s1, "N s/m"),
            ("c_s2", self.c_s2, "N s/m"),
            ("l_1", self.l_1, "m"),
            ("l_2", self.l_2, "m"),
            ("n_0", self.n_0, "1/m"),
            ("G_q", self.g_q, "m^3"),
            ("bump_spacing", self.bump_spacing, "m"),
        ];
        for (name, value, unit) in non_negative {
            if value < 0.0 {
                return Err(ModelError(format!(
                    "parameter {name} = {value} must be >= 0 ({unit}); set a non-negative value"
                )));
            }
        }
        if !(self.h_internal >= MIN_H_INTERNAL && self.h_internal <= MAX_H_INTERNAL) {
            return Err(ModelError(format!(
                "parameter h_internal = {} s must be in [{MIN_H_INTERNAL}, {MAX_H_INTERNAL}]; \
                 the default 0.001 s suits the roads of docs/MODEL.md §2",
                self.h_internal
            )));
        }
        Ok(())
    }

    /// What the discretisation depends on: the mechanics, the internal step and whether
    /// the W_k filter runs.
    pub(crate) fn dynamics_key(&self) -> [u64; 18] {
        let f = self.real_fields();
        let mut key = [0; 18];
        for (slot, (_, value)) in key.iter_mut().zip(f[..16].iter()) {
            *slot = value.to_bits();
        }
        key[16] = self.h_internal.to_bits();
        key[17] = u64::from(self.iso_weighting);
        key
    }

    /// What the random road profile depends on.
    pub(crate) fn random_road_key(&self) -> [u64; 5] {
        [
            u64::from(self.road_seed as u32),
            self.n_c.to_bits(),
            self.n_0.to_bits(),
            self.g_q.to_bits(),
            self.road_dx.to_bits(),
        ]
    }

    /// What the wheel inputs on the internal grid depend on, besides the start time:
    /// the road, the kinematics, the wheelbase and the grid step.
    pub(crate) fn wheel_input_key(&self) -> [u64; 15] {
        let road = self.random_road_key();
        [
            self.road_type as u64,
            road[0],
            road[1],
            road[2],
            road[3],
            road[4],
            self.bump_height.to_bits(),
            self.bump_length.to_bits(),
            self.bump_start.to_bits(),
            self.bump_spacing.to_bits(),
            self.v_0.to_bits(),
            self.a.to_bits(),
            self.l_1.to_bits(),
            self.l_2.to_bits(),
            self.h_internal.to_bits(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_the_model_table() {
        let p = Parameters::default();
        assert_eq!(p.validate(), Ok(()));
        assert_eq!(
            (p.m_1, p.m_c, p.m_s, p.i_s, p.k_p1),
            (40.0, 75.0, 730.0, 1230.0, 175_500.0)
        );
        assert_eq!(
            (p.road_type, p.road_seed, p.h_internal),
            (RoadType::Random, 1, 1e-3)
        );
    }

    #[test]
    fn invalid_values_are_named_in_the_error() {
        type Spoil = fn(&mut Parameters);
        let cases: [(Spoil, &str); 5] = [
            (|p| p.m_s = 0.0, "m_s"),
            (|p| p.k_ss = f64::NAN, "k_ss"),
            (|p| p.h_internal = 0.5, "h_internal"),
            (|p| p.road_dx = -1.0, "road_dx"),
            (|p| p.l_2 = -0.1, "l_2"),
        ];
        for (spoil, name) in cases {
            let mut p = Parameters::default();
            spoil(&mut p);
            let err = p.validate().expect_err(name);
            assert!(err.0.contains(name), "{err} should name {name}");
        }
    }

    #[test]
    fn real_fields_round_trip() {
        let p = Parameters {
            road_seed: -7,
            road_type: RoadType::External,
            iso_weighting: false,
            ..Parameters::default()
        };
        // Distinct values in every field, so that two swapped fields cannot pass
        // (the defaults have k_s1 = k_s2, c_s1 = c_s2, m_1 = m_2, k_p1 = k_p2).
        let defaults = p.real_fields();
        let distinct: [f64; REAL_FIELD_COUNT] =
            std::array::from_fn(|i| defaults[i].1 * (1.0 + 1e-3 * (i + 1) as f64) + 1e-6);
        let p =
            Parameters::from_real_fields(&distinct, (p.road_type, p.road_seed, p.iso_weighting));
        let fields = p.real_fields();
        let values: [f64; REAL_FIELD_COUNT] = std::array::from_fn(|i| fields[i].1);
        assert_eq!(
            values, distinct,
            "real_fields reads back what from_real_fields set"
        );
        assert_eq!(
            Parameters::from_real_fields(&values, (p.road_type, p.road_seed, p.iso_weighting)),
            p
        );
    }
}
