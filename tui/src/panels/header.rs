//! The status line at the top, the tab bar under it and the key hints at the bottom.

use crate::app::{App, Panel};
use crate::model::RunState;
use crate::{format, theme};
use ratatui::{
    buffer::Buffer,
    layout::Rect,
    style::{Modifier, Style},
    text::{Line, Span},
    widgets::{Paragraph, Tabs, Widget},
};

/// The run's key figures, as many as fit left of the run state.
pub fn render_status(app: &App, area: Rect, buf: &mut Buffer) {
    let state = state_span(&app.run_state);
    let room = usize::from(area.width).saturating_sub(state.width());
    let mut spans = vec![Span::styled(
        " MFDE ",
        Style::new()
            .bg(theme::FRONT)
            .fg(ratatui::style::Color::Black)
            .add_modifier(Modifier::BOLD),
    )];
    match &app.snapshot {
        Some(s) => {
            let facts = [
                ("gen", format!("{}/{}", s.generation, s.max_generations)),
                ("F", format!("{:.3}", s.mutation_factor)),
                ("div", format!("{:.3}", s.diversity)),
                ("eval/s", format!("{:.0}", s.evaluations_per_second)),
                (
                    "front",
                    format!("{}/{}", s.first_front.len(), s.population.len()),
                ),
                ("elapsed", format::clock(s.elapsed)),
            ];
            let mut used = spans[0].width();
            for (name, value) in facts {
                let fact = [
                    Span::styled(format!("  {name} "), theme::muted()),
                    Span::styled(value, theme::text()),
                ];
                used += fact[0].width() + fact[1].width();
                if used > room {
                    break;
                }
                spans.extend(fact);
            }
        }
        None => spans.push(Span::styled(
            "  waiting for the first generation",
            theme::muted(),
        )),
    }
    Paragraph::new(Line::from(spans)).render(area, buf);
    let width = state.width() as u16;
    if width < area.width {
        let state_area = Rect::new(area.right() - width, area.y, width, 1);
        Paragraph::new(Line::from(state)).render(state_area, buf);
    }
}

fn state_span(state: &RunState) -> Span<'static> {
    let (text, color) = match state {
        RunState::Running => ("● running ", theme::HYPERVOLUME),
        RunState::Paused => ("‖ paused ", theme::MUTATION_FACTOR),
        RunState::Finished => ("■ finished ", theme::FRONT),
        RunState::Failed(_) => ("✖ failed ", theme::FAILURE),
    };
    Span::styled(text, Style::new().fg(color).add_modifier(Modifier::BOLD))
}

pub fn render_tabs(app: &App, area: Rect, buf: &mut Buffer) {
    let titles = Panel::ALL
        .iter()
        .enumerate()
        .map(|(i, panel)| format!("{} {}", i + 1, panel.title()));
    let selected = Panel::ALL.iter().position(|&p| p == app.panel);
    Tabs::new(titles)
        .select(selected)
        .style(theme::muted())
        .highlight_style(
            Style::new()
                .fg(theme::FRONT)
                .add_modifier(Modifier::BOLD | Modifier::REVERSED),
        )
        .divider(Span::styled("│", theme::muted()))
        .render(area, buf);
}

/// Key hints, or the failure message / the latest notice when there is one.
pub fn render_footer(app: &App, area: Rect, buf: &mut Buffer) {
    let line = if let RunState::Failed(message) = &app.run_state {
        Line::from(Span::styled(
            format!(" error: {message}"),
            Style::new().fg(theme::FAILURE),
        ))
    } else {
        let pause = if app.is_paused() { "resume" } else { "pause" };
        let mut spans = Vec::new();
        let hints = [
            ("space", pause),
            ("n", "step"),
            ("tab", "panel"),
            ("x/y", "axes"),
            ("←→", "design"),
            ("b", "bump"),
            ("e", "export"),
            ("?", "help"),
            ("q", "quit"),
        ];
        for (key, what) in hints {
            spans.push(Span::styled(format!(" {key}"), theme::key()));
            spans.push(Span::styled(format!(" {what}"), theme::muted()));
        }
        if let Some(notice) = &app.notice {
            spans.push(Span::styled(format!("  · {notice}"), theme::text()));
        }
        Line::from(spans)
    };
    Paragraph::new(line).render(area, buf);
}
