//! One module per panel; each renders from [`crate::app::App`] into a buffer area and
//! knows nothing of the others. The helpers here are the pieces they share.

pub mod decide;
pub mod design;
pub mod fronts;
pub mod fuzzy;
pub mod header;
pub mod help;
pub mod parallel;
pub mod progress;

use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::{Alignment, Rect},
    symbols::border,
    text::{Line, Span},
    widgets::{Block, Paragraph, Widget, Wrap},
};

/// The frame around a panel: its number, its title and, on the right, its keys.
pub fn panel_block<'a>(number: usize, title: &'a str, keys: &'a str, focused: bool) -> Block<'a> {
    Block::bordered()
        .border_set(border::ROUNDED)
        .border_style(theme::border(focused))
        .title(Line::from(vec![
            Span::styled(format!(" {number} "), theme::key()),
            Span::styled(format!("{title} "), theme::heading()),
        ]))
        .title(Line::from(Span::styled(format!(" {keys} "), theme::muted())).right_aligned())
}

/// A centred, muted message for a panel with nothing to draw yet.
pub fn placeholder(buf: &mut Buffer, area: Rect, message: &str) {
    let top = area.y + area.height.saturating_sub(1) / 2;
    let line_area = Rect::new(area.x, top, area.width, area.height.min(2));
    Paragraph::new(message)
        .style(theme::muted())
        .alignment(Alignment::Center)
        .wrap(Wrap { trim: true })
        .render(line_area, buf);
}

/// A bar of `width` cells filled to `fraction` with eighth blocks, e.g. `███▌    `.
pub fn fraction_bar(fraction: f64, width: usize) -> String {
    const PARTIAL: [char; 8] = [' ', '▏', '▎', '▍', '▌', '▋', '▊', '▉'];
    let eighths = (fraction.clamp(0.0, 1.0) * (width * 8) as f64).round() as usize;
    let mut bar = "█".repeat(eighths / 8);
    if eighths / 8 < width {
        bar.push(PARTIAL[eighths % 8]);
        bar.push_str(&" ".repeat(width - eighths / 8 - 1));
    }
    bar
}

/// The words' initials, to name fuzzy sets in narrow cells: `Very High` -> `VH`.
pub fn initials(name: &str) -> String {
    name.split_whitespace()
        .filter_map(|word| word.chars().next())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fraction_bar_has_the_requested_width_and_fill() {
        assert_eq!(fraction_bar(0.0, 4), "    ");
        assert_eq!(fraction_bar(1.0, 4), "████");
        assert_eq!(fraction_bar(0.5, 4), "██  ");
        assert_eq!(fraction_bar(0.3, 4), "█▎  ");
        for f in [0.0, 0.13, 0.5, 0.99, 1.0] {
            assert_eq!(fraction_bar(f, 7).chars().count(), 7);
        }
    }

    #[test]
    fn initials_abbreviate_set_names() {
        assert_eq!(initials("Very High"), "VH");
        assert_eq!(initials("Medium"), "M");
    }
}
