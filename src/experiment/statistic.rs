//! How one output's values over a design's scenarios become one number: the statistic
//! of a robust objective or constraint (`statistic = "mean"` in a configuration).
//!
//! | TOML | value over the scenarios' values `y_1..y_S` |
//! |---|---|
//! | `mean` (the default) | `Σ y_s / S` |
//! | `sd` | the sample standard deviation, `sqrt(Σ (y_s - mean)² / (S - 1))`; needs `S >= 2` |
//! | `mean_plus_k_sd`, with `k >= 0` | `mean + k · sd` |
//! | `quantile`, with `q` in (0, 1) | numpy's default (linear) quantile of the `y_s` |
//! | `max` | the worst case for a minimised output |
//! | `min` | the best case |
//!
//! The sums run in scenario order, so the result is the same bit for bit whatever the
//! thread count. With a single scenario every statistic but `sd` is that scenario's
//! value; `sd` and `mean_plus_k_sd` are refused without at least two scenarios
//! (see [`crate::experiment::config`]).

use serde::{Deserialize, Serialize};

use crate::optim::statistics::quantile;

/// A statistic's name as written in TOML (`statistic = "quantile"`); its parameter is
/// the entry's `k` or `q`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StatisticName {
    /// `mean`.
    Mean,
    /// `sd`.
    Sd,
    /// `mean_plus_k_sd`, with `k`.
    MeanPlusKSd,
    /// `quantile`, with `q`.
    Quantile,
    /// `max`.
    Max,
    /// `min`.
    Min,
}

/// The statistic of an entry's `statistic`, `k` and `q` keys (`mean` when none is
/// given), or what is wrong with them and how to fix it.
pub fn statistic_from(
    name: Option<StatisticName>,
    k: Option<f64>,
    q: Option<f64>,
) -> Result<Statistic, String> {
    let name = name.unwrap_or(StatisticName::Mean);
    if k.is_some() && name != StatisticName::MeanPlusKSd {
        return Err(
            "`k` belongs to statistic = \"mean_plus_k_sd\"; remove it or set that statistic"
                .to_owned(),
        );
    }
    if q.is_some() && name != StatisticName::Quantile {
        return Err(
            "`q` belongs to statistic = \"quantile\"; remove it or set that statistic".to_owned(),
        );
    }
    Ok(match name {
        StatisticName::Mean => Statistic::Mean,
        StatisticName::Sd => Statistic::Sd,
        StatisticName::Max => Statistic::Max,
        StatisticName::Min => Statistic::Min,
        StatisticName::MeanPlusKSd => match k {
            None => {
                return Err(
                    "statistic = \"mean_plus_k_sd\" needs `k`, the number of standard deviations (e.g. k = 2)"
                        .to_owned(),
                );
            }
            Some(k) if !(k.is_finite() && k >= 0.0) => {
                return Err(format!(
                    "k = {k} is negative or not finite; give k >= 0 (e.g. k = 2)"
                ));
            }
            Some(k) => Statistic::MeanPlusKSd { k },
        },
        StatisticName::Quantile => match q {
            None => {
                return Err(
                    "statistic = \"quantile\" needs `q`, the level in (0, 1) (e.g. q = 0.95)"
                        .to_owned(),
                );
            }
            Some(q) if !(q > 0.0 && q < 1.0) => {
                return Err(format!(
                    "q = {q} is outside (0, 1); give a level such as q = 0.95 (use statistic = \"max\" or \"min\" for the extremes)"
                ));
            }
            Some(q) => Statistic::Quantile { q },
        },
    })
}

/// A statistic across scenarios; see the module documentation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "name", rename_all = "snake_case")]
pub enum Statistic {
    /// The mean.
    Mean,
    /// The sample standard deviation.
    Sd,
    /// `mean + k · sd`.
    MeanPlusKSd {
        /// The number of standard deviations, `>= 0`.
        k: f64,
    },
    /// numpy's linear quantile.
    Quantile {
        /// The level, in (0, 1).
        q: f64,
    },
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
}

impl Statistic {
    /// The names accepted in configuration files.
    pub const NAMES: [&'static str; 6] = ["mean", "sd", "mean_plus_k_sd", "quantile", "max", "min"];

    /// The statistic of `values` (one per scenario, in scenario order; not empty).
    pub fn of(self, values: &[f64]) -> f64 {
        match self {
            Statistic::Mean => mean(values),
            Statistic::Sd => sample_sd(values),
            Statistic::MeanPlusKSd { k } => mean(values) + k * sample_sd(values),
            Statistic::Quantile { q } => {
                let mut sorted = values.to_vec();
                sorted.sort_by(f64::total_cmp);
                quantile(&sorted, q)
            }
            Statistic::Max => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Statistic::Min => values.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }

    /// True when it needs at least two values.
    pub fn needs_two(self) -> bool {
        matches!(self, Statistic::Sd | Statistic::MeanPlusKSd { .. })
    }

    /// The prefix of a result column: `mean`, `sd`, `mean+2sd`, `q0.95`, `max`, `min`.
    pub fn prefix(self) -> String {
        match self {
            Statistic::Mean => "mean".to_owned(),
            Statistic::Sd => "sd".to_owned(),
            Statistic::MeanPlusKSd { k } => format!("mean+{k}sd"),
            Statistic::Quantile { q } => format!("q{q}"),
            Statistic::Max => "max".to_owned(),
            Statistic::Min => "min".to_owned(),
        }
    }
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Sample standard deviation (n - 1); 0 for a single value.
fn sample_sd(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let m = mean(values);
    let squares: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
    (squares / (values.len() - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_match_numpy() {
        // numpy: a = [3, 1, 4, 1, 5]; a.mean() = 2.8, a.std(ddof=1) = 1.7888543819998317,
        // np.quantile(a, 0.95) = 4.8, np.quantile(a, 0.3) = 1.4.
        let a = [3.0, 1.0, 4.0, 1.0, 5.0];
        assert_eq!(Statistic::Mean.of(&a), 2.8);
        assert!((Statistic::Sd.of(&a) - 1.788_854_381_999_831_7).abs() < 1e-15);
        let k2 = Statistic::MeanPlusKSd { k: 2.0 }.of(&a);
        assert!((k2 - (2.8 + 2.0 * 1.788_854_381_999_831_7)).abs() < 1e-14);
        assert!((Statistic::Quantile { q: 0.95 }.of(&a) - 4.8).abs() < 1e-15);
        assert!((Statistic::Quantile { q: 0.3 }.of(&a) - 1.4).abs() < 1e-15);
        assert_eq!(Statistic::Max.of(&a), 5.0);
        assert_eq!(Statistic::Min.of(&a), 1.0);
    }

    #[test]
    fn one_scenario_is_its_own_statistic() {
        for statistic in [
            Statistic::Mean,
            Statistic::Quantile { q: 0.95 },
            Statistic::Max,
            Statistic::Min,
        ] {
            assert_eq!(statistic.of(&[0.7]), 0.7, "{statistic:?}");
        }
        assert!(Statistic::Sd.needs_two() && !Statistic::Max.needs_two());
    }

    #[test]
    fn parameters_are_checked_and_belong_to_their_statistic() {
        use StatisticName::*;
        assert_eq!(statistic_from(None, None, None), Ok(Statistic::Mean));
        assert_eq!(
            statistic_from(Some(Quantile), None, Some(0.95)),
            Ok(Statistic::Quantile { q: 0.95 })
        );
        for bad in [0.0, 1.0, 1.5, -0.1, f64::NAN] {
            let error = statistic_from(Some(Quantile), None, Some(bad)).unwrap_err();
            assert!(error.contains("outside (0, 1)"), "{error}");
        }
        let error = statistic_from(Some(MeanPlusKSd), Some(-1.0), None).unwrap_err();
        assert!(error.contains("k >= 0"), "{error}");
        assert!(
            statistic_from(Some(MeanPlusKSd), None, None)
                .unwrap_err()
                .contains("needs `k`")
        );
        assert!(
            statistic_from(Some(Quantile), None, None)
                .unwrap_err()
                .contains("needs `q`")
        );
        assert!(
            statistic_from(Some(Max), None, Some(0.5))
                .unwrap_err()
                .contains("`q` belongs")
        );
        assert!(
            statistic_from(None, Some(2.0), None)
                .unwrap_err()
                .contains("`k` belongs")
        );
    }

    #[test]
    fn prefixes_name_the_parameters() {
        assert_eq!(Statistic::MeanPlusKSd { k: 2.0 }.prefix(), "mean+2sd");
        assert_eq!(Statistic::Quantile { q: 0.95 }.prefix(), "q0.95");
        assert_eq!(Statistic::Mean.prefix(), "mean");
    }
}
