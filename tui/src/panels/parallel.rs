//! The population in parallel coordinates, for three objectives or more: one vertical
//! axis per objective, normalised from the population's smallest value (bottom) to its
//! largest (top), each labelled with its name and both values in units; one line per
//! design. The first front is bright, dominated designs dim, infeasible ones red, and the
//! chosen and the selected designs are drawn last, over everything.

use super::fronts::{CHOSEN_MARK, SELECTED_MARK, render_legend};
use crate::app::App;
use crate::format;
use crate::model::GenerationSnapshot;
use crate::plot::{self, Plot};
use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    style::{Color, Modifier, Style},
    widgets::canvas::Line as Segment,
};

/// Widest axis label; the plot leaves half of it free left of the first axis and right
/// of the last, so the outer labels are not cut.
const MAX_LABEL: u16 = 16;

pub fn render(app: &App, snapshot: &GenerationSnapshot, area: Rect, buf: &mut Buffer) {
    let m = app.problem.objectives.len();
    if m < 3 {
        return super::placeholder(
            buf,
            area,
            "parallel coordinates need three objectives or more; press v for the projection",
        );
    }
    let [legend_area, top_area, canvas_area, bottom_area, name_area] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Fill(1),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area);
    render_legend(app, snapshot, legend_area, buf);
    let label_width = (area.width / m as u16)
        .saturating_sub(1)
        .clamp(4, MAX_LABEL);
    let margin = label_width / 2;
    let plot_area = Rect {
        x: canvas_area.x + margin,
        width: canvas_area.width.saturating_sub(2 * margin),
        ..canvas_area
    };
    if plot_area.width < 2 || plot_area.height < 2 {
        return;
    }
    let plot = Plot {
        area: plot_area,
        x: [0.0, (m - 1) as f64],
        y: [0.0, 1.0],
    };
    let bounds: Vec<[f64; 2]> = (0..m)
        .map(|j| {
            plot::range(
                snapshot
                    .population
                    .iter()
                    .filter_map(|p| p.objectives.get(j).copied()),
            )
            .unwrap_or([0.0, 1.0])
        })
        .collect();
    render_lines(app, snapshot, &plot, &bounds, buf);
    for (j, quantity) in app.problem.objectives.iter().enumerate() {
        let Some((column, _)) = plot.cell(j as f64, 0.0) else {
            continue;
        };
        let [lo, hi] = bounds[j];
        let mut label = |row: Rect, text: String, style: Style| {
            let text: String = text.chars().take(usize::from(label_width)).collect();
            let width = text.chars().count() as u16;
            let x = column
                .saturating_sub(width / 2)
                .clamp(area.x, area.right().saturating_sub(width));
            buf.set_string(x, row.y, text, style);
        };
        label(top_area, format::compact(hi), theme::text());
        label(bottom_area, format::compact(lo), theme::text());
        label(name_area, quantity.label(), theme::heading());
    }
}

/// The value of objective `j` on its axis: 0 at the population's smallest value, 1 at its
/// largest, the middle for an objective with no spread.
fn normalised(value: f64, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo {
        ((value - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

fn render_lines(
    app: &App,
    snapshot: &GenerationSnapshot,
    plot: &Plot,
    bounds: &[[f64; 2]],
    buf: &mut Buffer,
) {
    let line = |objectives: &[f64]| -> Vec<(f64, f64)> {
        objectives
            .iter()
            .zip(bounds)
            .enumerate()
            .map(|(j, (&v, &b))| (j as f64, normalised(v, b)))
            .collect()
    };
    let lines_of = |keep: &dyn Fn(bool, usize) -> bool| -> Vec<Vec<(f64, f64)>> {
        snapshot
            .population
            .iter()
            .filter(|p| keep(p.feasible, p.rank))
            .map(|p| line(&p.objectives))
            .collect()
    };
    let dominated = lines_of(&|feasible, rank| feasible && rank > 0);
    let infeasible = lines_of(&|feasible, _| !feasible);
    let front = lines_of(&|feasible, rank| feasible && rank == 0);
    let member_line = |index: Option<usize>| {
        index
            .and_then(|i| snapshot.first_front.get(i))
            .map(|m| line(&m.objectives))
    };
    let chosen = member_line(app.chosen());
    let selected = member_line(app.selected_member().map(|(i, _)| i));
    let axes = bounds.len();
    plot.render(buf, |ctx| {
        for j in 0..axes {
            ctx.draw(&Segment {
                x1: j as f64,
                y1: 0.0,
                x2: j as f64,
                y2: 1.0,
                color: theme::TEXT,
            });
        }
        // One layer per kind, so that a cell shared by two kinds takes the later colour.
        for (lines, color) in [
            (&dominated, theme::MUTED),
            (&infeasible, theme::INFEASIBLE),
            (&front, theme::FRONT),
        ] {
            ctx.layer();
            for points in lines {
                plot::polyline(ctx, points, color);
            }
        }
        for (points, color) in [(&chosen, theme::TRADE_OFF), (&selected, theme::SELECTED)] {
            if let Some(points) = points {
                ctx.layer();
                plot::polyline(ctx, points, color);
            }
        }
    });
    mark_axes(plot, chosen.as_deref(), CHOSEN_MARK, theme::TRADE_OFF, buf);
    mark_axes(
        plot,
        selected.as_deref(),
        SELECTED_MARK,
        theme::SELECTED,
        buf,
    );
}

/// The design's mark where its line crosses each axis, so that it can be read off.
fn mark_axes(
    plot: &Plot,
    points: Option<&[(f64, f64)]>,
    mark: char,
    color: Color,
    buf: &mut Buffer,
) {
    let style = Style::new().fg(color).add_modifier(Modifier::BOLD);
    for &(x, y) in points.unwrap_or_default() {
        if let Some(cell) = plot.cell(x, y) {
            buf[cell].set_char(mark).set_style(style);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_normalised_from_the_smallest_to_the_largest() {
        assert_eq!(normalised(2.0, [1.0, 3.0]), 0.5);
        assert_eq!(normalised(1.0, [1.0, 3.0]), 0.0);
        assert_eq!(normalised(5.0, [1.0, 3.0]), 1.0, "clamped to the axis");
        assert_eq!(normalised(7.0, [7.0, 7.0]), 0.5, "no spread: the middle");
    }
}
