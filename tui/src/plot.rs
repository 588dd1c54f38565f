//! Axes, ticks and collision-free labels around a Braille canvas: the one plotting home
//! for every chart in the UI, so that all of them look and read alike.
//!
//! Ratatui's `Chart` cannot put text next to a data point, and the fronts need labelled
//! points, so the axes are drawn here and [`Plot::cell`] maps data to terminal cells with
//! exactly the rounding the Braille canvas uses for its dots.

use crate::{format, theme};
use ratatui::{
    buffer::Buffer,
    layout::Rect,
    style::Color,
    symbols::Marker,
    widgets::canvas::{Canvas, Context, Line},
};

/// One axis: its data range, an optional title (name and unit) and how many ticks fit.
#[derive(Debug, Clone)]
pub struct Axis {
    pub title: Option<String>,
    pub bounds: [f64; 2],
    pub max_ticks: usize,
}

impl Axis {
    pub fn new(bounds: [f64; 2], max_ticks: usize) -> Self {
        Self {
            title: None,
            bounds,
            max_ticks,
        }
    }

    pub fn titled(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }
}

/// The drawing region inside a pair of axes, in data and in cell coordinates.
#[derive(Debug, Clone, Copy)]
pub struct Plot {
    pub area: Rect,
    pub x: [f64; 2],
    pub y: [f64; 2],
}

impl Plot {
    /// The cell holding the Braille dot of `(x, y)`, or `None` outside the bounds.
    pub fn cell(&self, x: f64, y: f64) -> Option<(u16, u16)> {
        let (dot_x, dot_y) = self.dot(x, y)?;
        Some((
            self.area.x + (dot_x / 2) as u16,
            self.area.y + (dot_y / 4) as u16,
        ))
    }

    /// The data extent of one Braille dot, along x and along y.
    pub fn dot_size(&self) -> (f64, f64) {
        (
            (self.x[1] - self.x[0]) / (f64::from(self.area.width) * 2.0 - 1.0),
            (self.y[1] - self.y[0]) / (f64::from(self.area.height) * 4.0 - 1.0),
        )
    }

    fn dot(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let [left, right] = self.x;
        let [bottom, top] = self.y;
        if !(left..=right).contains(&x) || !(bottom..=top).contains(&y) {
            return None;
        }
        let columns = f64::from(self.area.width) * 2.0 - 1.0;
        let rows = f64::from(self.area.height) * 4.0 - 1.0;
        Some((
            ((x - left) * columns / (right - left)) as usize,
            ((top - y) * rows / (top - bottom)) as usize,
        ))
    }

    /// Renders `paint` on a Braille canvas filling the plot region.
    pub fn render(&self, buf: &mut Buffer, paint: impl Fn(&mut Context)) {
        use ratatui::widgets::Widget;
        Canvas::default()
            .marker(Marker::Braille)
            .x_bounds(self.x)
            .y_bounds(self.y)
            .paint(paint)
            .render(self.area, buf);
    }
}

/// `[lo, hi]` widened by `fraction` of its span on each side, so that no point sits on
/// an axis line; a zero span is widened around the value.
pub fn padded(bounds: [f64; 2], fraction: f64) -> [f64; 2] {
    let [lo, hi] = bounds;
    let span = hi - lo;
    if span > 0.0 {
        [lo - fraction * span, hi + fraction * span]
    } else {
        let half = if lo == 0.0 { 1.0 } else { lo.abs() * 0.05 };
        [lo - half, hi + half]
    }
}

/// The range of the finite values, if any.
pub fn range(values: impl IntoIterator<Item = f64>) -> Option<[f64; 2]> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some([v, v]),
            Some([lo, hi]) => Some([lo.min(v), hi.max(v)]),
        })
}

/// Round tick values (1, 2 or 5 times a power of ten) inside `bounds`, at most
/// `max_ticks` of them with the finest such step, and that step.
pub fn nice_ticks(bounds: [f64; 2], max_ticks: usize) -> (Vec<f64>, f64) {
    let [lo, hi] = bounds;
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return (vec![lo], 1.0);
    }
    let ticks_with = |step: f64| {
        let first = (lo / step - 1e-9).ceil() as i64;
        let last = (hi / step + 1e-9).floor() as i64;
        (first..=last).map(move |k| k as f64 * step)
    };
    let coarsest = 10f64.powf(span.log10().ceil());
    let step = (-3..=0)
        .flat_map(|power| [1.0, 2.0, 5.0].map(|m| m * coarsest * 10f64.powi(power)))
        .find(|&step| ticks_with(step).count() <= max_ticks.max(1))
        .unwrap_or(coarsest);
    (ticks_with(step).collect(), step)
}

/// Draws the axes, tick labels and titles in `area` and returns the plot region inside,
/// or `None` when `area` is too small for any plot.
pub fn draw_axes(buf: &mut Buffer, area: Rect, x: &Axis, y: &Axis) -> Option<Plot> {
    let title_rows = u16::from(x.title.is_some()) + u16::from(y.title.is_some());
    let plot_height = area.height.checked_sub(title_rows + 2)?;
    if plot_height < 2 {
        return None;
    }
    let top = area.y + u16::from(y.title.is_some());
    let (y_ticks, y_step) = nice_ticks(y.bounds, y.max_ticks);
    let y_labels: Vec<String> = y_ticks.iter().map(|&v| format::tick(v, y_step)).collect();
    let gutter = y_labels
        .iter()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0) as u16;
    let plot_width = area.width.checked_sub(gutter + 1)?;
    if plot_width < 4 {
        return None;
    }
    let plot = Plot {
        area: Rect::new(area.x + gutter + 1, top, plot_width, plot_height),
        x: x.bounds,
        y: y.bounds,
    };
    let axis_column = area.x + gutter;
    let axis_row = top + plot_height;
    draw_axis_lines(buf, &plot, axis_column, axis_row);
    for (value, label) in y_ticks.iter().zip(&y_labels) {
        if let Some((_, row)) = plot.cell(plot.x[0], *value) {
            buf[(axis_column, row)].set_char('┤');
            let start = axis_column - label.chars().count() as u16;
            buf.set_string(start, row, label, theme::text());
        }
    }
    draw_x_ticks(buf, &plot, x.max_ticks, axis_row);
    if let Some(title) = &y.title {
        buf.set_stringn(area.x, area.y, title, area.width as usize, theme::heading());
    }
    if let Some(title) = &x.title {
        let width = (title.chars().count() as u16).min(area.width);
        let start = plot.area.x + plot.area.width.saturating_sub(width) / 2;
        let start = start.min(area.right() - width);
        buf.set_stringn(start, axis_row + 2, title, width as usize, theme::heading());
    }
    Some(plot)
}

fn draw_axis_lines(buf: &mut Buffer, plot: &Plot, axis_column: u16, axis_row: u16) {
    for row in plot.area.top()..plot.area.bottom() {
        buf[(axis_column, row)]
            .set_char('│')
            .set_style(theme::muted());
    }
    buf[(axis_column, axis_row)]
        .set_char('└')
        .set_style(theme::muted());
    for column in plot.area.left()..plot.area.right() {
        buf[(column, axis_row)]
            .set_char('─')
            .set_style(theme::muted());
    }
}

/// Tick marks on the x axis with centred labels beneath; a label that would touch the
/// previous one is left out rather than overlapped.
fn draw_x_ticks(buf: &mut Buffer, plot: &Plot, max_ticks: usize, axis_row: u16) {
    let (ticks, step) = nice_ticks(plot.x, max_ticks);
    let area = plot.area;
    let mut free_from = area.x.saturating_sub(1);
    for value in ticks {
        let Some((column, _)) = plot.cell(value, plot.y[0]) else {
            continue;
        };
        buf[(column, axis_row)].set_char('┬');
        let label = format::tick(value, step);
        let width = label.chars().count() as u16;
        let start = column
            .saturating_sub(width / 2)
            .clamp(area.x.saturating_sub(1), area.right().saturating_sub(width));
        if start >= free_from {
            buf.set_string(start, axis_row + 1, &label, theme::text());
            free_from = start + width + 1;
        }
    }
}

/// Draws `points` as a connected polyline, skipping breaks marked by non-finite values.
pub fn polyline(ctx: &mut Context, points: &[(f64, f64)], color: Color) {
    for pair in points.windows(2) {
        let [(x1, y1), (x2, y2)] = [pair[0], pair[1]];
        if [x1, y1, x2, y2].iter().all(|v| v.is_finite()) {
            ctx.draw(&Line {
                x1,
                y1,
                x2,
                y2,
                color,
            });
        }
    }
}

/// Places text labels next to anchor cells inside a plot so that they never overlap
/// each other or a marker, and cover as few data cells as possible.
pub struct LabelPlacer {
    area: Rect,
    cells: Vec<CellUse>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum CellUse {
    Free,
    Data,
    /// Beside a label: another label there would read as one word with it.
    Gap,
    Taken,
}

impl LabelPlacer {
    pub fn new(area: Rect) -> Self {
        Self {
            area,
            cells: vec![CellUse::Free; usize::from(area.width) * usize::from(area.height)],
        }
    }

    fn index(&self, column: u16, row: u16) -> Option<usize> {
        let inside = (self.area.left()..self.area.right()).contains(&column)
            && (self.area.top()..self.area.bottom()).contains(&row);
        inside.then(|| {
            usize::from(row - self.area.y) * usize::from(self.area.width)
                + usize::from(column - self.area.x)
        })
    }

    /// A cell with data in it: labels may cover it, but prefer not to.
    pub fn mark_data(&mut self, cell: (u16, u16)) {
        self.upgrade(cell, CellUse::Data);
    }

    fn upgrade(&mut self, (column, row): (u16, u16), to: CellUse) {
        if let Some(i) = self.index(column, row) {
            self.cells[i] = self.cells[i].max(to);
        }
    }

    /// A cell no label may cover (a marker).
    pub fn reserve(&mut self, (column, row): (u16, u16)) {
        if let Some(i) = self.index(column, row) {
            self.cells[i] = CellUse::Taken;
        }
    }

    /// Finds a free spot for `width` cells of text beside `anchor`, reserves it and
    /// returns its left cell; `None` when every spot would collide.
    pub fn place(&mut self, (column, row): (u16, u16), width: u16) -> Option<(u16, u16)> {
        let (c, r, w) = (i32::from(column), i32::from(row), i32::from(width));
        let candidates = [
            (c + 1, r),
            (c - w, r),
            (c + 1, r - 1),
            (c + 1, r + 1),
            (c - w, r - 1),
            (c - w, r + 1),
            (c - w / 2, r - 1),
            (c - w / 2, r + 1),
        ];
        let best = candidates
            .iter()
            .filter_map(|&(x, y)| Some(((x, y), self.cost(x, y, width)?)))
            .min_by_key(|&(_, cost)| cost)?
            .0;
        let start = (best.0 as u16, best.1 as u16);
        self.claim(start, width);
        Some(start)
    }

    /// Reserves exactly `width` cells from `start`, and a gap cell on either side, if no
    /// label or marker is there yet.
    pub fn claim(&mut self, (column, row): (u16, u16), width: u16) -> bool {
        let free = self
            .cost(i32::from(column), i32::from(row), width)
            .is_some();
        if free {
            for dx in 0..width {
                self.reserve((column + dx, row));
            }
            if let Some(before) = column.checked_sub(1) {
                self.upgrade((before, row), CellUse::Gap);
            }
            self.upgrade((column + width, row), CellUse::Gap);
        }
        free
    }

    /// Data cells covered by text at `(x, y)`, or `None` if it leaves the area or hits a
    /// reserved cell.
    fn cost(&self, x: i32, y: i32, width: u16) -> Option<usize> {
        let (x, y) = (u16::try_from(x).ok()?, u16::try_from(y).ok()?);
        let mut covered = 0;
        for dx in 0..width {
            match self.cells[self.index(x.checked_add(dx)?, y)?] {
                CellUse::Taken | CellUse::Gap => return None,
                CellUse::Data => covered += 1,
                CellUse::Free => {}
            }
        }
        Some(covered)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_are_round_and_inside_the_bounds() {
        let (ticks, step) = nice_ticks([1.23, 3.47], 4);
        assert_eq!(step, 0.5);
        assert_eq!(ticks, vec![1.5, 2.0, 2.5, 3.0]);
        let (ticks, step) = nice_ticks([1.23, 3.47], 3);
        assert_eq!(step, 1.0);
        assert_eq!(ticks, vec![2.0, 3.0]);
        let (ticks, step) = nice_ticks([0.66, 1.36], 4);
        assert_eq!(step, 0.2);
        assert_eq!(ticks.len(), 3);
        let (ticks, _) = nice_ticks([0.0, 1.0], 2);
        assert_eq!(ticks, vec![0.0, 1.0]);
        let (ticks, step) = nice_ticks([0.0, 1.0], 3);
        assert_eq!(step, 0.5);
        assert_eq!(ticks, vec![0.0, 0.5, 1.0]);
    }

    #[test]
    fn padding_moves_the_extremes_off_the_axes() {
        assert_eq!(padded([0.0, 10.0], 0.05), [-0.5, 10.5]);
        assert_eq!(padded([2.0, 2.0], 0.05), [1.9, 2.1]);
    }

    #[test]
    fn cell_mapping_matches_the_braille_canvas() {
        let plot = Plot {
            area: Rect::new(0, 0, 10, 5),
            x: [0.0, 1.0],
            y: [0.0, 1.0],
        };
        let mut buf = Buffer::empty(plot.area);
        for &(x, y) in &[(0.0, 0.0), (0.37, 0.81), (1.0, 1.0), (0.5, 0.12)] {
            buf.reset();
            plot.render(&mut buf, |ctx| {
                ctx.draw(&ratatui::widgets::canvas::Points {
                    coords: &[(x, y)],
                    color: Color::Reset,
                })
            });
            let (column, row) = plot.cell(x, y).expect("inside");
            assert_ne!(buf[(column, row)].symbol(), " ", "dot of ({x}, {y})");
        }
    }

    #[test]
    fn labels_never_overlap_each_other_or_markers() {
        let mut placer = LabelPlacer::new(Rect::new(0, 0, 20, 3));
        placer.reserve((10, 1));
        let first = placer.place((10, 1), 4).expect("room to the right");
        assert_eq!(first, (11, 1));
        let second = placer.place((10, 1), 4).expect("room to the left");
        assert_eq!(second, (6, 1));
        let mut taken = std::collections::HashSet::new();
        for _ in 0..6 {
            if let Some((x, y)) = placer.place((10, 1), 4) {
                for dx in 0..4 {
                    assert!(taken.insert((x + dx, y)), "overlap at {x},{y}");
                }
            }
        }
        assert!(!taken.contains(&(11, 1)) && !taken.contains(&(10, 1)));
    }
}
