//! The decision panel: the method that picks one design of the first front, its
//! weights, reference point and order as the keys set them, and the chosen design's
//! objectives, or the reason no design could be chosen.

use super::fronts::CHOSEN_MARK;
use super::{fraction_bar, panel_block, placeholder};
use crate::app::App;
use crate::decision::DecisionMethod;
use crate::format;
use crate::model::Quantity;
use crate::plot;
use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::Rect,
    style::{Modifier, Style},
    text::{Line, Span},
    widgets::{Paragraph, Widget, Wrap},
};

/// Rows the panel needs besides one per objective: two of method, the table heading,
/// the outcome and the frame.
pub const FIXED_ROWS: u16 = 6;

const BAR_WIDTH: usize = 12;

pub fn render(app: &App, area: Rect, buf: &mut Buffer, focused: bool) {
    let settings = &app.decision;
    let keys = match settings.method {
        DecisionMethod::Asf => "m method  ↑↓ objective  +- weight  [] reference",
        DecisionMethod::Compromise => "m method  ↑↓ objective  +- weight  p/P order",
        DecisionMethod::PseudoWeights => "m method  ↑↓ objective  +- weight",
        DecisionMethod::NormalisedSum | DecisionMethod::Knee => "m method",
    };
    let block = panel_block(5, "Decide", keys, focused);
    let inner = block.inner(area);
    block.render(area, buf);
    if !app.has_decider() {
        return placeholder(buf, inner, "this view has no decision methods");
    }
    let mut lines = vec![method_line(app), Line::default(), heading(app)];
    lines.extend(objective_rows(app));
    lines.push(outcome_line(app));
    Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .render(inner, buf);
}

fn method_line(app: &App) -> Line<'static> {
    let settings = &app.decision;
    let mut spans = vec![Span::styled("method ", theme::muted())];
    for method in DecisionMethod::ALL {
        let style = if method == settings.method {
            Style::new()
                .fg(theme::TRADE_OFF)
                .add_modifier(Modifier::BOLD | Modifier::REVERSED)
        } else {
            theme::muted()
        };
        spans.push(Span::styled(format!(" {} ", method.name()), style));
    }
    if settings.method.uses_p() {
        spans.push(Span::styled(
            format!("  {}", settings.p_label()),
            theme::text(),
        ));
    }
    Line::from(spans)
}

fn heading(app: &App) -> Line<'static> {
    let (name_width, unit_width) = (name_width(app), unit_width(app));
    Line::from(Span::styled(
        format!(
            "  {:<name_width$}  {:>6}  {:>9}  {:>8} {:<unit_width$}  ideal → nadir",
            "objective", "weight", "reference", "chosen", ""
        ),
        theme::muted(),
    ))
}

fn unit_width(app: &App) -> usize {
    widest(app, |q| q.unit.as_str())
}

fn name_width(app: &App) -> usize {
    widest(app, |q| q.name.as_str()).max("objective".len())
}

/// The widest of one text of every objective, in characters.
fn widest(app: &App, text: impl Fn(&Quantity) -> &str) -> usize {
    app.problem
        .objectives
        .iter()
        .map(|q| text(q).chars().count())
        .max()
        .unwrap_or(0)
}

/// One row per objective: its weight and reference (where the method uses them) and the
/// chosen design's value, with a bar placing it between the front's best and worst.
fn objective_rows(app: &App) -> Vec<Line<'static>> {
    let settings = &app.decision;
    let (name_width, unit_width) = (name_width(app), unit_width(app));
    let chosen = app
        .chosen()
        .and_then(|i| app.snapshot.as_ref()?.first_front.get(i));
    let front = app
        .snapshot
        .as_ref()
        .map(|s| &s.first_front[..])
        .unwrap_or_default();
    let dash = || "–".to_owned();
    app.problem
        .objectives
        .iter()
        .enumerate()
        .map(|(j, quantity)| {
            let marked = j == app.decision_objective;
            let name_style = if marked {
                theme::key()
            } else {
                theme::heading()
            };
            let weight = settings
                .weights
                .get(j)
                .filter(|_| settings.method.uses_weights())
                .map_or_else(dash, |w| format!("{w:.2}"));
            let reference = settings
                .reference
                .get(j)
                .filter(|_| settings.method.uses_reference())
                .map_or_else(dash, |r| format!("{r:.2}"));
            let value = chosen.and_then(|m| m.objectives.get(j).copied());
            let range = plot::range(front.iter().filter_map(|m| m.objectives.get(j).copied()));
            let fraction = match (value, range) {
                (Some(v), Some([lo, hi])) if hi > lo => (v - lo) / (hi - lo),
                _ => 0.0,
            };
            let shown = value.map_or_else(dash, format::compact);
            Line::from(vec![
                Span::styled(if marked { "▸ " } else { "  " }, theme::key()),
                Span::styled(format!("{:<name_width$}  ", quantity.name), name_style),
                Span::styled(format!("{weight:>6}  {reference:>9}  "), theme::text()),
                Span::styled(format!("{shown:>8} "), theme::text()),
                Span::styled(
                    format!(
                        "{:<unit_width$}  ",
                        if value.is_some() {
                            &quantity.unit[..]
                        } else {
                            ""
                        }
                    ),
                    theme::muted(),
                ),
                Span::styled(
                    fraction_bar(fraction, BAR_WIDTH),
                    Style::new().fg(theme::TRADE_OFF).bg(theme::TRACK),
                ),
            ])
        })
        .collect()
}

fn outcome_line(app: &App) -> Line<'static> {
    match &app.decided {
        Some(Ok(index)) => {
            let position = app
                .front_order()
                .iter()
                .position(|i| i == index)
                .map_or(0, |p| p + 1);
            let total = app.snapshot.as_ref().map_or(0, |s| s.first_front.len());
            Line::from(vec![
                Span::styled(
                    format!("{CHOSEN_MARK} chosen: design {position}/{total}"),
                    Style::new()
                        .fg(theme::TRADE_OFF)
                        .add_modifier(Modifier::BOLD),
                ),
                Span::styled(
                    "; normalised on the front's ideal and nadir",
                    theme::muted(),
                ),
            ])
        }
        Some(Err(message)) => Line::from(vec![
            Span::styled(
                "no design chosen: ",
                Style::new().fg(theme::FAILURE).add_modifier(Modifier::BOLD),
            ),
            Span::styled(message.clone(), theme::text()),
        ]),
        None => Line::from(Span::styled(
            "waiting for the first generation…",
            theme::muted(),
        )),
    }
}
