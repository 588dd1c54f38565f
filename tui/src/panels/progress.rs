//! How far the run is: generations, evaluation rate, time, hypervolume and its
//! reference point, failures.

use super::{panel_block, placeholder};
use crate::app::App;
use crate::format;
use crate::model::{GenerationSnapshot, RunState};
use crate::plot::{self, Axis};
use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    style::{Color, Modifier, Style},
    text::{Line, Span},
    widgets::{Gauge, Paragraph, Widget, Wrap},
};
use std::time::Duration;

pub fn render(app: &App, area: Rect, buf: &mut Buffer, focused: bool) {
    let block = panel_block(3, "Progress", "space pause  n step", focused);
    let inner = block.inner(area);
    block.render(area, buf);
    let Some(snapshot) = &app.snapshot else {
        return placeholder(buf, inner, "waiting for the first generation…");
    };
    let failure_rows = failure_line(snapshot)
        .width()
        .div_ceil(usize::from(inner.width.max(1)))
        .max(1) as u16;
    let [
        gauge_area,
        _,
        facts_area,
        reference_area,
        failure_area,
        _,
        chart_area,
    ] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Length(2),
        Constraint::Length(1),
        Constraint::Length(failure_rows),
        Constraint::Length(1),
        Constraint::Fill(1),
    ])
    .areas(inner);
    render_gauge(snapshot, gauge_area, buf);
    render_facts(app, snapshot, facts_area, buf);
    Paragraph::new(reference_line(app)).render(reference_area, buf);
    render_failures(snapshot, failure_area, buf);
    render_hypervolume(app, snapshot.max_generations, chart_area, buf);
}

fn render_gauge(snapshot: &GenerationSnapshot, area: Rect, buf: &mut Buffer) {
    let max = snapshot.max_generations.max(1);
    let ratio = (snapshot.generation as f64 / max as f64).clamp(0.0, 1.0);
    let label = format!(
        "generation {} of {}  ({:.0}%)",
        snapshot.generation,
        snapshot.max_generations,
        ratio * 100.0
    );
    Gauge::default()
        .ratio(ratio)
        .label(Span::styled(
            label,
            Style::new().fg(Color::White).add_modifier(Modifier::BOLD),
        ))
        .gauge_style(Style::new().fg(theme::FRONT).bg(theme::TRACK))
        .use_unicode(true)
        .render(area, buf);
}

/// Time left, extrapolated from the generations done so far.
fn eta(app: &App, snapshot: &GenerationSnapshot) -> String {
    match app.run_state {
        RunState::Finished => return "done".into(),
        RunState::Failed(_) => return "stopped".into(),
        RunState::Paused => return "paused".into(),
        RunState::Running => {}
    }
    if snapshot.generation == 0 {
        return "estimating…".into();
    }
    let left = snapshot.max_generations.saturating_sub(snapshot.generation);
    let per_generation = snapshot.elapsed.as_secs_f64() / snapshot.generation as f64;
    format::clock(Duration::from_secs_f64(per_generation * left as f64))
}

fn render_facts(app: &App, snapshot: &GenerationSnapshot, area: Rect, buf: &mut Buffer) {
    let fact = |name: &str, value: String| {
        vec![
            Span::styled(format!("{name:<12}"), theme::muted()),
            Span::styled(format!("{value:<14}"), theme::text()),
        ]
    };
    let hypervolume = snapshot
        .hypervolume
        .map_or_else(|| "not computed".into(), format::compact);
    let lines = [
        [
            fact("evaluations", snapshot.evaluations.to_string()),
            fact(
                "rate",
                format!("{:.0} eval/s", snapshot.evaluations_per_second),
            ),
            fact("hypervolume", hypervolume),
        ],
        [
            fact("elapsed", format::clock(snapshot.elapsed)),
            fact("ETA", eta(app, snapshot)),
            fact(
                "first front",
                format!(
                    "{} of {}",
                    snapshot.first_front.len(),
                    snapshot.population.len()
                ),
            ),
        ],
    ];
    let lines: Vec<Line> = lines.into_iter().map(|l| Line::from(l.concat())).collect();
    Paragraph::new(lines).render(area, buf);
}

/// The hypervolume's reference point, and where it came from.
fn reference_line(app: &App) -> Line<'static> {
    let mut spans = vec![Span::styled("HV reference ", theme::muted())];
    match &app.problem.hypervolume_reference {
        Some(reference) => {
            let point: Vec<String> = reference
                .point
                .iter()
                .map(|&v| format::compact(v))
                .collect();
            spans.push(Span::styled(
                format!("({})", point.join(", ")),
                theme::text(),
            ));
            let origin = if reference.derived {
                "  derived from generation 0"
            } else {
                "  as given (configuration or benchmark)"
            };
            spans.push(Span::styled(origin, theme::muted()));
        }
        None => spans.push(Span::styled("none", theme::text())),
    }
    Line::from(spans)
}

fn render_failures(snapshot: &GenerationSnapshot, area: Rect, buf: &mut Buffer) {
    Paragraph::new(failure_line(snapshot))
        .wrap(Wrap { trim: true })
        .render(area, buf);
}

fn failure_line(snapshot: &GenerationSnapshot) -> Line<'_> {
    if snapshot.failed_evaluations == 0 {
        Line::from(vec![
            Span::styled(format!("{:<12}", "failed"), theme::muted()),
            Span::styled("none", theme::text()),
        ])
    } else {
        let failure = Style::new().fg(theme::FAILURE);
        let mut spans = vec![
            Span::styled(
                format!("{:<12}", "failed"),
                failure.add_modifier(Modifier::BOLD),
            ),
            Span::styled(
                format!("{} evaluations", snapshot.failed_evaluations),
                failure,
            ),
        ];
        if let Some(message) = &snapshot.last_failure {
            spans.push(Span::styled(format!(", last: {message}"), theme::text()));
        }
        Line::from(spans)
    }
}

fn render_hypervolume(app: &App, max_generations: usize, area: Rect, buf: &mut Buffer) {
    let points: Vec<(f64, f64)> = app
        .history
        .generation
        .iter()
        .zip(&app.history.hypervolume)
        .filter_map(|(&g, hv)| Some((g as f64, (*hv)?)))
        .collect();
    let Some(range) = plot::range(points.iter().map(|p| p.1)) else {
        return placeholder(
            buf,
            area,
            "no hypervolume in this run (it is computed for up to five objectives)",
        );
    };
    let x = Axis::new(
        [0.0, max_generations.max(1) as f64],
        usize::from(area.width / 8),
    )
    .titled("generation");
    let y = Axis::new(
        plot::padded(range, 0.08),
        usize::from((area.height / 3).max(3)),
    )
    .titled("hypervolume of the first front");
    let Some(plot) = plot::draw_axes(buf, area, &x, &y) else {
        return;
    };
    plot.render(buf, |ctx| plot::polyline(ctx, &points, theme::HYPERVOLUME));
}
