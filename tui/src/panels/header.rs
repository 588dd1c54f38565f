//! The status line at the top, the tab bar under it and the key hints at the bottom.

use crate::app::{App, Panel};
use crate::model::RunState;
use crate::{format, theme};
use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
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

/// Key hints; a failure or the latest notice takes their place, leaving help and quit.
pub fn render_footer(app: &App, area: Rect, buf: &mut Buffer) {
    let message = match &app.run_state {
        RunState::Failed(message) => {
            Some((format!("error: {message}"), Style::new().fg(theme::FAILURE)))
        }
        _ => app
            .notice
            .as_ref()
            .map(|notice| (notice.clone(), theme::text())),
    };
    let pause = if app.is_paused() { "resume" } else { "pause" };
    let all = [
        ("space", pause),
        ("tab", "panel"),
        ("x/y", "axes"),
        ("v", "view"),
        ("←→", "design"),
        ("m", "decide"),
        ("e", "export"),
        ("?", "help"),
        ("q", "quit"),
    ];
    let hints = if message.is_some() {
        &all[7..]
    } else {
        &all[..]
    };
    let hint_spans: Vec<Span> = hints
        .iter()
        .flat_map(|(key, what)| {
            [
                Span::styled(format!(" {key}"), theme::key()),
                Span::styled(format!(" {what}"), theme::muted()),
            ]
        })
        .collect();
    let hints_width: u16 = hint_spans.iter().map(|s| s.width() as u16).sum();
    let Some((text, style)) = message else {
        return Paragraph::new(Line::from(hint_spans)).render(area, buf);
    };
    let [message_area, hints_area] =
        Layout::horizontal([Constraint::Fill(1), Constraint::Length(hints_width + 1)]).areas(area);
    Paragraph::new(Line::from(Span::styled(format!(" {text}"), style))).render(message_area, buf);
    Paragraph::new(Line::from(hint_spans)).render(hints_area, buf);
}
