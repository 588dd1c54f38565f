//! The palette: one meaning per color, used the same way by every panel.
//!
//! Named ANSI colors, so the UI follows the user's terminal theme; only the rule table's
//! strength shading needs RGB.

use ratatui::style::{Color, Modifier, Style};

/// Points of the first front, the fuzzy output and anything "current".
pub const FRONT: Color = Color::Cyan;
/// Dominated points and de-emphasised lines.
pub const MUTED: Color = Color::DarkGray;
/// Ordinary text.
pub const TEXT: Color = Color::Gray;
/// The trade-off point.
pub const TRADE_OFF: Color = Color::LightMagenta;
/// Literature points.
pub const LITERATURE: Color = Color::LightGreen;
/// The selected first-front design.
pub const SELECTED: Color = Color::White;
/// The mutation factor F, wherever it is drawn.
pub const MUTATION_FACTOR: Color = Color::Yellow;
/// The diversity input, wherever it is drawn.
pub const DIVERSITY: Color = Color::LightBlue;
/// The hypervolume.
pub const HYPERVOLUME: Color = Color::LightGreen;
/// Failures and errors.
pub const FAILURE: Color = Color::LightRed;
/// Designs that violate a constraint.
pub const INFEASIBLE: Color = Color::Red;
/// The empty part of bars and gauges.
pub const TRACK: Color = Color::Rgb(28, 30, 36);
/// Low, Medium, High of the fuzzy inputs.
pub const LEVELS: [Color; 3] = [Color::LightBlue, Color::LightGreen, Color::LightRed];

pub fn text() -> Style {
    Style::new().fg(TEXT)
}

pub fn muted() -> Style {
    Style::new().fg(MUTED)
}

pub fn heading() -> Style {
    Style::new().fg(Color::White).add_modifier(Modifier::BOLD)
}

pub fn key() -> Style {
    Style::new().fg(FRONT).add_modifier(Modifier::BOLD)
}

/// Frame of a panel; the focused one is drawn in the front color.
pub fn border(focused: bool) -> Style {
    if focused {
        Style::new().fg(FRONT)
    } else {
        muted()
    }
}

/// Background of a rule-table cell for firing strength `strength` in [0, 1].
pub fn strength_background(strength: f64) -> Style {
    let s = strength.clamp(0.0, 1.0);
    let lerp = |from: f64, to: f64| (from + (to - from) * s).round() as u8;
    let background = Color::Rgb(lerp(28.0, 0.0), lerp(30.0, 150.0), lerp(36.0, 170.0));
    let foreground = if s > 0.55 { Color::Black } else { Color::White };
    Style::new().bg(background).fg(foreground)
}
