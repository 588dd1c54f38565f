//! The selected first-front design: its variables within their bounds, its objectives
//! within the front's range, and its seat acceleration over time on either road.

use super::{fraction_bar, panel_block, placeholder};
use crate::app::App;
use crate::format;
use crate::model::{FrontMember, Road, TimeResponse};
use crate::plot::{self, Axis};
use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    style::{Modifier, Style},
    text::{Line, Span},
    widgets::{Paragraph, Widget, canvas::Line as Segment},
};

/// Wider bars add no information and push the bounds away from the values.
const MAX_BAR_WIDTH: usize = 40;

pub fn render(app: &App, area: Rect, buf: &mut Buffer, focused: bool) {
    let keys = match app.response_road {
        Road::Optimisation => "←→ design  b double bump",
        Road::DoubleBump => "←→ design  b optimisation road",
    };
    let block = panel_block(4, "Design", keys, focused);
    let inner = block.inner(area);
    block.render(area, buf);
    let Some((front_index, member)) = app.selected_member() else {
        let message = if app.snapshot.is_some() {
            "the first front is empty"
        } else {
            "waiting for the first generation…"
        };
        return placeholder(buf, inner, message);
    };
    let table_rows = app
        .problem
        .variables
        .len()
        .max(app.problem.objectives.len()) as u16
        + 1;
    let [title_area, tables_area, _, response_area] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(table_rows),
        Constraint::Length(1),
        Constraint::Fill(1),
    ])
    .areas(inner);
    render_title(app, front_index, title_area, buf);
    let [variables_area, objectives_area] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)])
            .spacing(2)
            .areas(tables_area);
    render_variables(app, member, variables_area, buf);
    render_objectives(app, member, objectives_area, buf);
    match app.selected_response() {
        Some(response) => render_response(response, response_area, buf),
        None => placeholder(
            buf,
            response_area,
            &format!(
                "waiting for the worker to simulate this design on the {}…",
                app.response_road.title()
            ),
        ),
    }
}

fn render_title(app: &App, front_index: usize, area: Rect, buf: &mut Buffer) {
    let (Some(position), Some(snapshot)) = (app.selected_position(), &app.snapshot) else {
        return;
    };
    let sorted_by = app
        .problem
        .objectives
        .get(app.x_objective)
        .map_or("x", |q| q.name.as_str());
    let mut spans = vec![
        Span::styled(
            format!("design {}/{}", position + 1, snapshot.first_front.len()),
            theme::heading(),
        ),
        Span::styled(
            format!(" of the first front, by {sorted_by}"),
            theme::muted(),
        ),
    ];
    if app.chosen() == Some(front_index) {
        spans.push(Span::styled(
            format!("  ◆ chosen by {}", app.chosen_label()),
            Style::new()
                .fg(theme::TRADE_OFF)
                .add_modifier(Modifier::BOLD),
        ));
    }
    Paragraph::new(Line::from(spans)).render(area, buf);
}

/// Name, value and unit on the left, a bar from the lower to the upper bound on the right.
fn render_variables(app: &App, member: &FrontMember, area: Rect, buf: &mut Buffer) {
    let variables = &app.problem.variables;
    let name_width = variables
        .iter()
        .map(|v| v.quantity.name.chars().count())
        .max()
        .unwrap_or(0);
    let unit_width = variables
        .iter()
        .map(|v| v.quantity.unit.chars().count())
        .max()
        .unwrap_or(0);
    let bounds: Vec<String> = variables
        .iter()
        .map(|v| format!("{}…{}", format::compact(v.lower), format::compact(v.upper)))
        .collect();
    let bounds_width = bounds.iter().map(|b| b.chars().count()).max().unwrap_or(0);
    let bar_width = usize::from(area.width)
        .saturating_sub(name_width + unit_width + bounds_width + 13)
        .min(MAX_BAR_WIDTH);
    let mut lines = vec![Line::from(Span::styled(
        format!(
            "{:<w$}  {:>7} {:<u$}  bounds",
            "variable",
            "value",
            "",
            w = name_width,
            u = unit_width
        ),
        theme::muted(),
    ))];
    for ((variable, value), bound) in variables.iter().zip(&member.variables).zip(&bounds) {
        let span = variable.upper - variable.lower;
        let fraction = if span > 0.0 {
            (value - variable.lower) / span
        } else {
            0.0
        };
        lines.push(Line::from(vec![
            Span::styled(
                format!("{:<name_width$}  ", variable.quantity.name),
                theme::heading(),
            ),
            Span::styled(format!("{:>7} ", format::compact(*value)), theme::text()),
            Span::styled(
                format!("{:<unit_width$} ", variable.quantity.unit),
                theme::muted(),
            ),
            Span::styled("▕", theme::muted()),
            Span::styled(
                fraction_bar(fraction, bar_width),
                Style::new().fg(theme::FRONT).bg(theme::TRACK),
            ),
            Span::styled("▏", theme::muted()),
            Span::styled(format!("{bound:>bounds_width$}"), theme::muted()),
        ]));
    }
    Paragraph::new(lines).render(area, buf);
}

/// Each objective with a bar placing it between the front's best and worst values.
fn render_objectives(app: &App, member: &FrontMember, area: Rect, buf: &mut Buffer) {
    let Some(snapshot) = &app.snapshot else {
        return;
    };
    let objectives = &app.problem.objectives;
    let name_width = objectives
        .iter()
        .map(|q| q.name.chars().count())
        .max()
        .unwrap_or(0);
    let unit_width = objectives
        .iter()
        .map(|q| q.unit.chars().count())
        .max()
        .unwrap_or(0);
    let bar_width = usize::from(area.width)
        .saturating_sub(name_width + unit_width + 13)
        .min(MAX_BAR_WIDTH);
    let mut lines = vec![Line::from(Span::styled(
        format!(
            "{:<name_width$}  {:>7} {:<unit_width$}  front",
            "objective", "value", ""
        ),
        theme::muted(),
    ))];
    for (index, (quantity, value)) in objectives.iter().zip(&member.objectives).enumerate() {
        let range = plot::range(
            snapshot
                .first_front
                .iter()
                .filter_map(|m| m.objectives.get(index).copied()),
        );
        let fraction = range.map_or(0.0, |[lo, hi]| {
            if hi > lo {
                (value - lo) / (hi - lo)
            } else {
                0.0
            }
        });
        lines.push(Line::from(vec![
            Span::styled(
                format!("{:<name_width$}  ", quantity.name),
                theme::heading(),
            ),
            Span::styled(format!("{:>7} ", format::compact(*value)), theme::text()),
            Span::styled(format!("{:<unit_width$} ", quantity.unit), theme::muted()),
            Span::styled("▕", theme::muted()),
            Span::styled(
                fraction_bar(fraction, bar_width),
                Style::new().fg(theme::MUTATION_FACTOR).bg(theme::TRACK),
            ),
            Span::styled("▏", theme::muted()),
        ]));
    }
    Paragraph::new(lines).render(area, buf);
}

fn render_response(response: &TimeResponse, area: Rect, buf: &mut Buffer) {
    let points: Vec<(f64, f64)> = response
        .time
        .iter()
        .copied()
        .zip(response.seat_acceleration.iter().copied())
        .collect();
    let (Some(time), Some(acceleration)) = (
        plot::range(response.time.iter().copied()),
        plot::range(response.seat_acceleration.iter().copied()),
    ) else {
        return placeholder(buf, area, "the response has no samples");
    };
    let peak = acceleration[0].abs().max(acceleration[1].abs());
    let title = format!(
        "seat acceleration z_c'' (m/s^2) · {} · peak |z_c''| {}",
        response.road.title(),
        format::compact(peak)
    );
    let x = Axis::new(plot::padded(time, 0.0), usize::from(area.width / 8)).titled("time (s)");
    let y = Axis::new(
        plot::padded(acceleration, 0.08),
        usize::from((area.height / 3).max(3)),
    )
    .titled(title);
    let Some(plot) = plot::draw_axes(buf, area, &x, &y) else {
        return;
    };
    plot.render(buf, |ctx| {
        if plot.y[0] < 0.0 && plot.y[1] > 0.0 {
            ctx.draw(&Segment {
                x1: time[0],
                y1: 0.0,
                x2: time[1],
                y2: 0.0,
                color: theme::MUTED,
            });
        }
        ctx.layer();
        plot::polyline(ctx, &points, theme::FRONT);
    });
}
