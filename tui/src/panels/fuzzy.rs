//! The fuzzy controller of the mutation factor: both inputs on their membership
//! functions, the 3x3 rule table shaded by firing strength, the aggregated output set
//! with its centroid F, and F and the diversity over the generations.

use super::{initials, panel_block, placeholder};
use crate::app::App;
use crate::model::{FuzzySet, FuzzyState, History};
use crate::plot::{self, Axis, LabelPlacer, Plot};
use crate::theme;
use ratatui::{
    buffer::Buffer,
    layout::{Constraint, Layout, Rect},
    style::{Color, Modifier, Style},
    text::{Line, Span},
    widgets::{Cell, Paragraph, Row, Table, Widget, canvas::Line as Segment},
};

pub fn render(app: &App, area: Rect, buf: &mut Buffer, focused: bool) {
    let block = panel_block(2, "Fuzzy F", "F = centroid of the fired rules", focused);
    let inner = block.inner(area);
    block.render(area, buf);
    let Some(snapshot) = &app.snapshot else {
        return placeholder(buf, inner, "waiting for the first generation…");
    };
    let Some(fuzzy) = &snapshot.fuzzy else {
        return placeholder(buf, inner, "F is not fuzzy-controlled in this run");
    };
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)])
            .spacing(2)
            .areas(inner);
    let [generation_area, diversity_area, history_area] = Layout::vertical([
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
    ])
    .areas(left);
    let input = |name, value, degrees| Input {
        name,
        value,
        degrees,
    };
    render_input(
        input("gen", fuzzy.generation_input, fuzzy.generation_degrees),
        fuzzy,
        generation_area,
        buf,
    );
    render_input(
        input("div", fuzzy.diversity_input, fuzzy.diversity_degrees),
        fuzzy,
        diversity_area,
        buf,
    );
    render_history(&app.history, snapshot.max_generations, history_area, buf);
    let [rules_area, output_area] =
        Layout::vertical([Constraint::Length(6), Constraint::Fill(1)]).areas(right);
    render_rules(fuzzy, rules_area, buf);
    render_output(fuzzy, output_area, buf);
}

struct Input {
    name: &'static str,
    value: f64,
    degrees: [f64; 3],
}

/// Splits off a one-line heading above a chart.
fn heading(area: Rect, buf: &mut Buffer, spans: Vec<Span>) -> Rect {
    let [title, rest] = Layout::vertical([Constraint::Length(1), Constraint::Fill(1)]).areas(area);
    Paragraph::new(Line::from(spans)).render(title, buf);
    rest
}

fn unit_axis(max_ticks: usize) -> Axis {
    Axis::new([0.0, 1.0], max_ticks)
}

fn triangle_outline(set: &FuzzySet) -> [(f64, f64); 3] {
    let t = set.triangle;
    [(t.a, 0.0), (t.b, 1.0), (t.c, 0.0)]
}

fn render_input(input: Input, fuzzy: &FuzzyState, area: Rect, buf: &mut Buffer) {
    let mut spans = vec![
        Span::styled(format!("{} ", input.name), theme::heading()),
        Span::styled(
            format!("{:.3} ", input.value),
            Style::new().fg(theme::FRONT),
        ),
    ];
    let narrow = area.width < 44;
    for (level, degree) in input.degrees.iter().enumerate() {
        let name = if narrow {
            initials(&fuzzy.input_sets[level].name)
        } else {
            fuzzy.input_sets[level].name.clone()
        };
        spans.push(Span::styled(
            format!("  {name} "),
            Style::new().fg(theme::LEVELS[level]),
        ));
        spans.push(Span::styled(format!("{degree:.2}"), theme::text()));
    }
    let chart = heading(area, buf, spans);
    let Some(plot) = plot::draw_axes(buf, chart, &unit_axis(3), &unit_axis(2)) else {
        return;
    };
    plot.render(buf, |ctx| {
        for (level, set) in fuzzy.input_sets.iter().enumerate() {
            plot::polyline(ctx, &triangle_outline(set), theme::LEVELS[level]);
        }
        ctx.layer();
        vertical_line(ctx, input.value, 1.0, theme::FRONT);
    });
}

fn vertical_line(ctx: &mut ratatui::widgets::canvas::Context, x: f64, height: f64, color: Color) {
    ctx.draw(&Segment {
        x1: x,
        y1: 0.0,
        x2: x,
        y2: height,
        color,
    });
}

fn render_rules(fuzzy: &FuzzyState, area: Rect, buf: &mut Buffer) {
    let rest = heading(
        area,
        buf,
        vec![
            Span::styled("rules ", theme::heading()),
            Span::styled("consequent, firing strength", theme::muted()),
        ],
    );
    let header = Row::new(
        std::iter::once(Cell::from("gen╲div"))
            .chain(fuzzy.input_sets.iter().map(|s| Cell::from(s.name.as_str()))),
    )
    .style(theme::muted());
    let rows = (0..3).map(|g| {
        let cells = (0..3).map(|d| {
            let strength = fuzzy.firing_strengths[g][d];
            let output = fuzzy
                .output_sets
                .get(fuzzy.rule_outputs[g][d])
                .map_or_else(|| "?".to_string(), |s| initials(&s.name));
            let mut style = theme::strength_background(strength);
            if strength > 0.0 {
                style = style.add_modifier(Modifier::BOLD);
            }
            Cell::from(format!(" {output:<2} {strength:.2}")).style(style)
        });
        Row::new(
            std::iter::once(
                Cell::from(fuzzy.input_sets[g].name.as_str())
                    .style(Style::new().fg(theme::LEVELS[g])),
            )
            .chain(cells),
        )
    });
    let widths = [
        Constraint::Length(7),
        Constraint::Fill(1),
        Constraint::Fill(1),
        Constraint::Fill(1),
    ];
    Table::new(rows, widths)
        .header(header)
        .column_spacing(1)
        .render(rest, buf);
}

fn render_output(fuzzy: &FuzzyState, area: Rect, buf: &mut Buffer) {
    let chart = heading(
        area,
        buf,
        vec![
            Span::styled("output ", theme::heading()),
            Span::styled("aggregated, centroid ", theme::muted()),
            Span::styled(
                format!("F = {:.3}", fuzzy.centroid),
                Style::new()
                    .fg(theme::MUTATION_FACTOR)
                    .add_modifier(Modifier::BOLD),
            ),
        ],
    );
    let Some(plot) = plot::draw_axes(buf, chart, &unit_axis(5), &unit_axis(2)) else {
        return;
    };
    let fill = filled_columns(&plot, &fuzzy.aggregated_output);
    plot.render(buf, |ctx| {
        for set in &fuzzy.output_sets {
            plot::polyline(ctx, &triangle_outline(set), theme::MUTED);
        }
        ctx.layer();
        for &(x, mu) in &fill {
            vertical_line(ctx, x, mu, theme::FRONT);
        }
        ctx.layer();
        vertical_line(ctx, fuzzy.centroid, 1.0, theme::MUTATION_FACTOR);
    });
    label_output_sets(fuzzy, &plot, buf);
}

/// The aggregated set sampled at every Braille dot column, so filling it leaves no gaps.
fn filled_columns(plot: &Plot, breakpoints: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let columns = usize::from(plot.area.width) * 2;
    (0..columns)
        .map(|k| {
            // The middle of dot column k, so float rounding cannot put two in one column.
            let x = ((k as f64 + 0.5) / (columns - 1) as f64).min(1.0);
            (x, interpolate(breakpoints, x))
        })
        .filter(|&(_, mu)| mu > 0.0)
        .collect()
}

/// The polyline's value at `x`, 0 outside it.
fn interpolate(breakpoints: &[(f64, f64)], x: f64) -> f64 {
    breakpoints
        .windows(2)
        .find(|w| w[0].0 <= x && x <= w[1].0)
        .map_or(0.0, |w| {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            if x1 > x0 {
                y0 + (y1 - y0) * (x - x0) / (x1 - x0)
            } else {
                y0.max(y1)
            }
        })
}

/// Names the output sets above their peaks and F beside its line, without overlaps.
fn label_output_sets(fuzzy: &FuzzyState, plot: &Plot, buf: &mut Buffer) {
    let mut placer = LabelPlacer::new(plot.area);
    let top = plot.area.y;
    if let Some(cell) = plot.cell(fuzzy.centroid, 1.0) {
        placer.reserve(cell);
        if let Some(at) = placer.place((cell.0, top + 1), 1) {
            buf[at].set_char('F').set_style(
                Style::new()
                    .fg(theme::MUTATION_FACTOR)
                    .add_modifier(Modifier::BOLD),
            );
        }
    }
    for set in &fuzzy.output_sets {
        let Some((column, _)) = plot.cell(set.triangle.b, 1.0) else {
            continue;
        };
        let name = initials(&set.name);
        let width = name.chars().count() as u16;
        let start = column
            .saturating_sub(width / 2)
            .clamp(plot.area.x, plot.area.right() - width);
        if placer.claim((start, top), width) {
            buf.set_string(start, top, name, theme::muted());
        }
    }
}

fn render_history(history: &History, max_generations: usize, area: Rect, buf: &mut Buffer) {
    let chart = heading(
        area,
        buf,
        vec![
            Span::styled(
                "F",
                Style::new()
                    .fg(theme::MUTATION_FACTOR)
                    .add_modifier(Modifier::BOLD),
            ),
            Span::styled(" and ", theme::muted()),
            Span::styled(
                "div",
                Style::new()
                    .fg(theme::DIVERSITY)
                    .add_modifier(Modifier::BOLD),
            ),
            Span::styled(" per generation", theme::muted()),
        ],
    );
    let x = Axis::new([0.0, max_generations.max(1) as f64], 4);
    let Some(plot) = plot::draw_axes(buf, chart, &x, &unit_axis(2)) else {
        return;
    };
    let series = |values: &[f64]| -> Vec<(f64, f64)> {
        history
            .generation
            .iter()
            .zip(values)
            .map(|(&g, &v)| (g as f64, v))
            .collect()
    };
    let (mutation_factor, diversity) =
        (series(&history.mutation_factor), series(&history.diversity));
    plot.render(buf, |ctx| {
        plot::polyline(ctx, &diversity, theme::DIVERSITY);
        ctx.layer();
        plot::polyline(ctx, &mutation_factor, theme::MUTATION_FACTOR);
    });
}
