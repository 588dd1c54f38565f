//! The population in one objective plane: the first front bright, dominated points dim,
//! infeasible ones apart, the literature designs and the chosen design (the decision
//! panel's, [`App::chosen`]) marked and labelled; or, with `v`, the parallel coordinates
//! of [`super::parallel`].

use super::{panel_block, placeholder};
use crate::app::{App, FrontsView};
use crate::format;
use crate::model::GenerationSnapshot;
use crate::plot::{self, Axis, LabelPlacer, Plot};
use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    style::{Modifier, Style},
    text::{Line, Span},
    widgets::{Paragraph, Widget, canvas::Points},
};

const LITERATURE_MARK: char = '+';
/// The chosen design's mark, here and in the Design and Decide panels.
pub const CHOSEN_MARK: char = '◆';
pub const SELECTED_MARK: char = '◎';
/// Share of each axis span left empty on both sides of the data.
const PADDING: f64 = 0.06;

pub fn render(app: &App, area: Rect, buf: &mut Buffer, focused: bool) {
    let parallel = app.fronts_view == FrontsView::ParallelCoordinates;
    let keys = match (parallel, app.parallel_coordinates_available()) {
        (true, _) => "v projection  ←→ select",
        (false, true) => "x/y axes  v parallel  ←→ select",
        (false, false) => "x/y axes  ←→ select",
    };
    let block = panel_block(1, "Fronts", keys, focused);
    let inner = block.inner(area);
    block.render(area, buf);
    let Some(snapshot) = &app.snapshot else {
        return placeholder(buf, inner, "waiting for the first generation…");
    };
    if parallel {
        return super::parallel::render(app, snapshot, inner, buf);
    }
    let [legend_area, plot_area, info_area] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Fill(1),
        Constraint::Length(1),
    ])
    .areas(inner);
    render_legend(app, snapshot, legend_area, buf);
    let (x, y) = (app.x_objective, app.y_objective);
    let x_axis = axis(app, snapshot, x, plot_area.width / 9);
    let y_axis = axis(app, snapshot, y, plot_area.height / 3);
    let Some(plot) = plot::draw_axes(buf, plot_area, &x_axis, &y_axis) else {
        return;
    };
    render_points(snapshot, &plot, (x, y), buf);
    render_markers(app, snapshot, &plot, buf);
    render_selection_info(app, info_area, buf);
}

/// An objective's axis: name and unit, bounds over everything drawn, padded.
fn axis(app: &App, snapshot: &GenerationSnapshot, objective: usize, max_ticks: u16) -> Axis {
    let values = snapshot
        .population
        .iter()
        .map(|p| &p.objectives)
        .chain(app.problem.literature.iter().map(|l| &l.objectives))
        .filter_map(|objectives| objectives.get(objective).copied());
    let bounds = plot::range(values).unwrap_or([0.0, 1.0]);
    let title = app
        .problem
        .objectives
        .get(objective)
        .map_or_else(|| format!("objective {objective}"), |q| q.label());
    Axis::new(plot::padded(bounds, PADDING), usize::from(max_ticks.max(2))).titled(title)
}

fn point_in_plane(objectives: &[f64], (x, y): (usize, usize)) -> Option<(f64, f64)> {
    Some((*objectives.get(x)?, *objectives.get(y)?))
}

fn render_points(
    snapshot: &GenerationSnapshot,
    plot: &Plot,
    plane: (usize, usize),
    buf: &mut Buffer,
) {
    let (dx, dy) = plot.dot_size();
    let split = |first: bool| -> Vec<(f64, f64)> {
        snapshot
            .population
            .iter()
            .filter(|p| p.feasible && (p.rank == 0) == first)
            .filter_map(|p| point_in_plane(&p.objectives, plane))
            .collect()
    };
    // Designs that violate a constraint: a cross of dots in their own colour, apart from
    // feasible designs by shape as well as colour.
    let infeasible: Vec<(f64, f64)> = snapshot
        .population
        .iter()
        .filter(|p| !p.feasible)
        .filter_map(|p| point_in_plane(&p.objectives, plane))
        .flat_map(|(x, y)| {
            [
                (x, y),
                (x - dx, y - dy),
                (x + dx, y + dy),
                (x - dx, y + dy),
                (x + dx, y - dy),
            ]
        })
        .collect();
    // First-front points are 2x2 dots, dominated ones single dots: the front stands out
    // by shape too, for monochrome terminals and colour-blind eyes.
    let front: Vec<(f64, f64)> = split(true)
        .into_iter()
        .flat_map(|(x, y)| [(x, y), (x + dx, y), (x, y - dy), (x + dx, y - dy)])
        .collect();
    let dominated = split(false);
    plot.render(buf, |ctx| {
        ctx.draw(&Points {
            coords: &dominated,
            color: theme::MUTED,
        });
        ctx.layer();
        ctx.draw(&Points {
            coords: &infeasible,
            color: theme::INFEASIBLE,
        });
        // A new layer so a front dot never shares a cell colour with a dominated one.
        ctx.layer();
        ctx.draw(&Points {
            coords: &front,
            color: theme::FRONT,
        });
    });
}

/// A symbol drawn on a cell of the plot, with an optional label beside it.
struct Marker {
    cell: (u16, u16),
    symbol: char,
    style: Style,
    label: Option<(String, Style)>,
}

/// Literature points, the chosen design and the selection, with labels placed so that
/// none overlaps another or a marker, in the order of [`markers`].
fn render_markers(app: &App, snapshot: &GenerationSnapshot, plot: &Plot, buf: &mut Buffer) {
    let plane = (app.x_objective, app.y_objective);
    let cell_of =
        |objectives: &[f64]| point_in_plane(objectives, plane).and_then(|(x, y)| plot.cell(x, y));
    let mut placer = LabelPlacer::new(plot.area);
    for point in &snapshot.population {
        if let Some(cell) = cell_of(&point.objectives) {
            placer.mark_data(cell);
        }
    }
    let markers = markers(app, snapshot, cell_of);
    for marker in markers.iter().rev() {
        placer.reserve(marker.cell);
        buf[marker.cell]
            .set_char(marker.symbol)
            .set_style(marker.style);
    }
    for marker in &markers {
        let Some((text, style)) = &marker.label else {
            continue;
        };
        if let Some((column, row)) = placer.place(marker.cell, text.chars().count() as u16) {
            buf.set_string(column, row, text, *style);
        }
    }
}

/// Markers by priority, for drawing (an earlier one wins a shared cell) and labelling:
/// the selection, the chosen design, then the literature.
fn markers(
    app: &App,
    snapshot: &GenerationSnapshot,
    cell_of: impl Fn(&[f64]) -> Option<(u16, u16)>,
) -> Vec<Marker> {
    let trade_off_style = Style::new()
        .fg(theme::TRADE_OFF)
        .add_modifier(Modifier::BOLD);
    let trade_off = app
        .chosen()
        .and_then(|i| snapshot.first_front.get(i))
        .and_then(|m| cell_of(&m.objectives));
    let mut markers: Vec<Marker> = trade_off
        .map(|cell| Marker {
            cell,
            symbol: CHOSEN_MARK,
            style: trade_off_style,
            label: Some((app.chosen_label().into(), Style::new().fg(theme::TRADE_OFF))),
        })
        .into_iter()
        .collect();
    // Coincident literature designs (C2 and C4 are printed identical) share one label.
    let mut groups: Vec<((u16, u16), Vec<&str>)> = Vec::new();
    for point in &app.problem.literature {
        let Some(cell) = cell_of(&point.objectives) else {
            continue;
        };
        match groups.iter_mut().find(|(c, _)| *c == cell) {
            Some((_, labels)) => labels.push(&point.label),
            None => groups.push((cell, vec![&point.label])),
        }
    }
    let literature = Style::new().fg(theme::LITERATURE);
    markers.extend(groups.into_iter().map(|(cell, names)| Marker {
        cell,
        symbol: LITERATURE_MARK,
        style: literature,
        label: Some((names.join(","), literature)),
    }));
    if let Some(cell) = app
        .selected_member()
        .and_then(|(_, m)| cell_of(&m.objectives))
    {
        // On the chosen design itself the selection highlights its marker instead.
        let (symbol, style) = if trade_off == Some(cell) {
            (
                CHOSEN_MARK,
                trade_off_style.add_modifier(Modifier::REVERSED),
            )
        } else {
            (
                SELECTED_MARK,
                Style::new()
                    .fg(theme::SELECTED)
                    .add_modifier(Modifier::BOLD),
            )
        };
        markers.insert(
            0,
            Marker {
                cell,
                symbol,
                style,
                label: None,
            },
        );
    }
    markers
}

pub(super) fn render_legend(
    app: &App,
    snapshot: &GenerationSnapshot,
    area: Rect,
    buf: &mut Buffer,
) {
    let infeasible = snapshot.population.iter().filter(|p| !p.feasible).count();
    let front = snapshot
        .population
        .iter()
        .filter(|p| p.feasible && p.rank == 0)
        .count();
    let dominated = snapshot.population.len() - front - infeasible;
    let mut spans = vec![
        Span::styled("⠛ ", Style::new().fg(theme::FRONT)),
        Span::styled(format!("first front {front}  "), theme::text()),
        Span::styled("⠂ ", theme::muted()),
        Span::styled(format!("dominated {dominated}  "), theme::text()),
    ];
    if infeasible > 0 {
        spans.push(Span::styled("⠕ ", Style::new().fg(theme::INFEASIBLE)));
        spans.push(Span::styled(
            format!("infeasible {infeasible}  "),
            theme::text(),
        ));
    }
    if !app.problem.literature.is_empty() {
        spans.push(Span::styled(
            format!("{LITERATURE_MARK} "),
            Style::new().fg(theme::LITERATURE),
        ));
        spans.push(Span::styled("literature  ", theme::text()));
    }
    spans.extend([
        Span::styled(format!("{CHOSEN_MARK} "), Style::new().fg(theme::TRADE_OFF)),
        Span::styled(format!("{}  ", app.chosen_label()), theme::text()),
        Span::styled(
            format!("{SELECTED_MARK} "),
            Style::new().fg(theme::SELECTED),
        ),
        Span::styled("selected", theme::text()),
    ]);
    Paragraph::new(Line::from(spans)).render(area, buf);
}

fn render_selection_info(app: &App, area: Rect, buf: &mut Buffer) {
    let (Some(position), Some((_, member))) = (app.selected_position(), app.selected_member())
    else {
        return;
    };
    let total = app.snapshot.as_ref().map_or(0, |s| s.first_front.len());
    let mut spans = vec![Span::styled(
        format!("{SELECTED_MARK} {}/{total} ", position + 1),
        Style::new()
            .fg(theme::SELECTED)
            .add_modifier(Modifier::BOLD),
    )];
    for objective in [app.x_objective, app.y_objective] {
        let (Some(quantity), Some(value)) = (
            app.problem.objectives.get(objective),
            member.objectives.get(objective),
        ) else {
            continue;
        };
        spans.push(Span::styled(format!(" {} ", quantity.name), theme::muted()));
        spans.push(Span::styled(
            format!("{} {}", format::compact(*value), quantity.unit),
            theme::text(),
        ));
    }
    Paragraph::new(Line::from(spans)).render(area, buf);
}
