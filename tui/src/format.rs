//! Number formatting shared by axes, tables and status lines.

use std::time::Duration;

/// A value with about four significant digits, switching to k/M above 10 000 so that
/// stiffnesses (N/m) stay narrow: `50196` -> `50.2k`, `0.0230` -> `0.0230`.
pub fn compact(value: f64) -> String {
    if !value.is_finite() {
        return "n/a".to_string();
    }
    let magnitude = value.abs();
    if magnitude >= 1e6 {
        format!("{:.2}M", value / 1e6)
    } else if magnitude >= 1e4 {
        format!("{:.1}k", value / 1e3).replace(".0k", "k")
    } else if magnitude >= 100.0 {
        format!("{value:.0}")
    } else if magnitude == 0.0 {
        "0".to_string()
    } else {
        let decimals = (3 - magnitude.log10().floor() as i32).clamp(1, 8) as usize;
        without_trailing_zeros(format!("{value:.decimals$}"))
    }
}

fn without_trailing_zeros(text: String) -> String {
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// An axis tick with as many decimals as the tick step needs, and k above 10 000.
pub fn tick(value: f64, step: f64) -> String {
    let (value, step, suffix) = if step >= 1000.0 {
        (value / 1e3, step / 1e3, "k")
    } else {
        (value, step, "")
    };
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let text = format!("{value:.decimals$}{suffix}");
    // "-0.0" reads like a sign error next to a zero crossing.
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| "0.k".contains(c))
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// `hh:mm:ss`.
pub fn clock(duration: Duration) -> String {
    let seconds = duration.as_secs();
    format!(
        "{:02}:{:02}:{:02}",
        seconds / 3600,
        (seconds / 60) % 60,
        seconds % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compact_keeps_four_significant_digits_and_uses_k_for_stiffness() {
        assert_eq!(compact(50195.9), "50.2k");
        assert_eq!(compact(150000.0), "150k");
        assert_eq!(compact(1832.9), "1833");
        assert_eq!(compact(1.39203), "1.392");
        assert_eq!(compact(2.5), "2.5");
        assert_eq!(compact(0.023296), "0.0233");
        assert_eq!(compact(0.472488), "0.4725");
        assert_eq!(compact(0.5), "0.5");
        assert_eq!(compact(0.0), "0");
        assert_eq!(compact(f64::NAN), "n/a");
    }

    #[test]
    fn tick_decimals_follow_the_step() {
        assert_eq!(tick(1.5, 0.5), "1.5");
        assert_eq!(tick(0.025, 0.005), "0.025");
        assert_eq!(tick(60000.0, 20000.0), "60k");
        assert_eq!(tick(2.0, 1.0), "2");
        assert_eq!(tick(-0.0, 0.1), "0.0");
    }

    #[test]
    fn clock_shows_hours_minutes_seconds() {
        assert_eq!(clock(Duration::from_secs(3725)), "01:02:05");
    }
}
