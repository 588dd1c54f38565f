//! The key reference drawn over everything when `?` is pressed.

use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::Rect,
    symbols::border,
    text::{Line, Span},
    widgets::{Block, Clear, Paragraph, Widget},
};

const KEYS: [(&str, &str); 19] = [
    ("space", "pause / resume the optimisation"),
    ("n", "run one generation (while paused)"),
    ("tab, 1-5", "switch panel (shift-tab: back)"),
    ("x", "next objective on the x axis"),
    ("y", "next objective on the y axis"),
    ("v", "projection / parallel coordinates"),
    ("← →", "walk the first front along x"),
    ("m / M", "next / previous decision method"),
    ("↑ ↓", "objective to weigh (Decide panel)"),
    ("+ / -", "raise / lower its weight"),
    ("] / [", "its asf reference towards nadir / ideal"),
    ("p / P", "compromise: higher / lower order p"),
    ("r", "reset weights, reference and p"),
    ("b", "double bump / optimisation road"),
    ("e", "export the current state"),
    ("?", "show / hide this help"),
    ("Esc", "close this help"),
    ("q", "quit"),
    ("Ctrl-C", "quit"),
];

pub fn render(area: Rect, buf: &mut Buffer) {
    let width = 54.min(area.width);
    let height = (KEYS.len() as u16 + 4).min(area.height);
    let popup = Rect::new(
        area.x + (area.width - width) / 2,
        area.y + (area.height - height) / 2,
        width,
        height,
    );
    Clear.render(popup, buf);
    let block = Block::bordered()
        .border_set(border::ROUNDED)
        .border_style(theme::border(true))
        .title(Span::styled(" Keys ", theme::heading()))
        .title_bottom(
            Line::from(Span::styled(" Esc or ? to close ", theme::muted())).right_aligned(),
        );
    let mut lines = vec![Line::default()];
    lines.extend(KEYS.iter().map(|(key, what)| {
        Line::from(vec![
            Span::styled(format!("  {key:<10}"), theme::key()),
            Span::styled(*what, theme::text()),
        ])
    }));
    Paragraph::new(lines).block(block).render(popup, buf);
}
