//! Arranges the screen for the terminal size and draws every part from the [`App`].

use crate::app::{App, MIN_SIZE, Panel, ScreenLayout};
use crate::panels::{decide, design, fronts, fuzzy, header, help, progress};
use crate::theme;
use ratatui::{
    Frame,
    buffer::Buffer,
    layout::{Alignment, Constraint, Layout, Rect},
    text::{Line, Span},
    widgets::{Paragraph, Widget, Wrap},
};

/// Draws the whole UI; the layout follows `frame.area()`, which the runner keeps equal to
/// [`App::terminal_size`].
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    render(app, area, frame.buffer_mut());
}

fn render(app: &App, area: Rect, buf: &mut Buffer) {
    if app.layout() == ScreenLayout::TooSmall {
        return render_too_small(area, buf);
    }
    let [status, tabs, body, footer] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Fill(1),
        Constraint::Length(1),
    ])
    .areas(area);
    header::render_status(app, status, buf);
    header::render_tabs(app, tabs, buf);
    header::render_footer(app, footer, buf);
    match app.layout() {
        ScreenLayout::Grid => render_grid(app, body, buf),
        _ => render_panel(app, app.panel, body, buf, true),
    }
    if app.help_visible {
        help::render(area, buf);
    }
}

/// Fronts and Design on the left, where the eye starts; Fuzzy, Progress and Decide on
/// the right, Decide as tall as its table.
fn render_grid(app: &App, area: Rect, buf: &mut Buffer) {
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(area);
    let [fronts, design] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(left);
    let decide_rows = decide::FIXED_ROWS + app.problem.objectives.len() as u16;
    let [fuzzy, progress, decision] = Layout::vertical([
        Constraint::Fill(1),
        Constraint::Fill(1),
        Constraint::Length(decide_rows),
    ])
    .areas(right);
    for (panel, area) in [
        (Panel::Fronts, fronts),
        (Panel::Fuzzy, fuzzy),
        (Panel::Progress, progress),
        (Panel::Design, design),
        (Panel::Decide, decision),
    ] {
        render_panel(app, panel, area, buf, app.panel == panel);
    }
}

fn render_panel(app: &App, panel: Panel, area: Rect, buf: &mut Buffer, focused: bool) {
    match panel {
        Panel::Fronts => fronts::render(app, area, buf, focused),
        Panel::Fuzzy => fuzzy::render(app, area, buf, focused),
        Panel::Progress => progress::render(app, area, buf, focused),
        Panel::Design => design::render(app, area, buf, focused),
        Panel::Decide => decide::render(app, area, buf, focused),
    }
}

fn render_too_small(area: Rect, buf: &mut Buffer) {
    let lines = vec![
        Line::from(Span::styled(
            format!(
                "terminal too small: {}x{} needed, have {}x{}",
                MIN_SIZE.0, MIN_SIZE.1, area.width, area.height
            ),
            theme::heading(),
        )),
        Line::from(Span::styled(
            "enlarge the window, or press q to quit",
            theme::muted(),
        )),
    ];
    let top = area.y + area.height.saturating_sub(2) / 2;
    let message = Rect::new(area.x, top, area.width, area.height.min(3));
    Paragraph::new(lines)
        .alignment(Alignment::Center)
        .wrap(Wrap { trim: true })
        .render(message, buf);
}
