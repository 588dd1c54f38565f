//! SVG figures of the experiments (plotters' SVG backend: text stays `<text>` elements,
//! so no font files are needed). Two drawing primitives, a labelled scatter panel and a
//! line panel, are composed into the figures: the front of one optimisation run, its
//! history (F, diversity, hypervolume), the five-objective front projected on the four
//! `peak_acc_seat` planes with the bi-objective fronts overlaid (the paper's Figures
//! 7-10), the Monte Carlo envelope per road (Figures 6 and 11) and time responses
//! (Figure 13). Renderers return the SVG text; `write_svg` stores it atomically.

use std::path::Path;

use plotters::coord::Shift;
use plotters::element::{
    Circle, Cross, EmptyElement, PathElement, Rectangle, Text, TriangleMarker,
};
use plotters::prelude::{
    BLACK, ChartBuilder, DrawingArea, DrawingBackend, IntoDrawingArea, IntoFont, LineSeries,
    RGBColor, SVGBackend, SeriesLabelPosition, ShapeStyle, WHITE,
};
use plotters::style::Color;

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters refused to draw (a bug in the figure's layout, not in the data).
    #[error("cannot draw the figure `{figure}`: {message}")]
    Render {
        /// Title of the figure.
        figure: String,
        /// plotters' message.
        message: String,
    },
    /// The SVG file could not be written.
    #[error("cannot write the figure {path}: {message}; check that the directory is writable")]
    Write {
        /// The target file.
        path: String,
        /// The cause.
        message: String,
    },
}

/// Grey of dominated points: visible, but behind every front.
pub const DOMINATED_GREY: RGBColor = RGBColor(170, 170, 170);

/// The Okabe-Ito palette (distinguishable with colour-blindness), black excluded.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
];

/// How the points of one layer are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// Filled disc.
    Dot,
    /// Open circle.
    Ring,
    /// Diagonal cross.
    Cross,
    /// Filled triangle.
    Triangle,
    /// Filled square.
    Square,
}

/// One set of points with one look and one legend entry.
#[derive(Clone, Debug, PartialEq)]
pub struct ScatterLayer {
    /// Legend entry; empty = no entry.
    pub legend: String,
    /// Colour of the markers and labels.
    pub color: RGBColor,
    /// Marker shape.
    pub marker: Marker,
    /// Marker size in pixels.
    pub size: i32,
    /// `(x, y)` in data units; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// A text next to each point, or empty for none.
    pub labels: Vec<String>,
}

/// A scatter panel: axes and layers drawn in order (later layers on top).
#[derive(Clone, Debug, PartialEq)]
pub struct ScatterPanel {
    /// Caption above the panel.
    pub title: String,
    /// Horizontal axis label, with its unit.
    pub x_label: String,
    /// Vertical axis label, with its unit.
    pub y_label: String,
    /// The layers.
    pub layers: Vec<ScatterLayer>,
}

/// One curve of a line panel.
#[derive(Clone, Debug, PartialEq)]
pub struct LineSeriesData {
    /// Legend entry; empty = no entry.
    pub legend: String,
    /// Line colour.
    pub color: RGBColor,
    /// `(x, y)` in data units; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
}

/// A line panel.
#[derive(Clone, Debug, PartialEq)]
pub struct LinePanel {
    /// Caption above the panel.
    pub title: String,
    /// Horizontal axis label, with its unit.
    pub x_label: String,
    /// Vertical axis label, with its unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<LineSeriesData>,
    /// For a categorical horizontal axis: the name of category `k` at `x = k + 1`, shown
    /// as the tick label there and no tick label between; empty for a numeric axis.
    pub x_categories: Vec<String>,
}

/// An axis label: the name with its unit in brackets (the unit comes from the problem,
/// an FMU's model description); without a unit, or with the dimensionless unit `1`, the
/// name alone.
pub fn axis_label(name: &str, unit: Option<&str>) -> String {
    match unit {
        // Dimensionless: the unit "1" says nothing on an axis.
        Some(unit) if unit != "1" => format!("{name} [{unit}]"),
        _ => name.to_owned(),
    }
}

/// A point with a name, in one objective plane.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedPoint {
    /// Label drawn next to the point (e.g. `C'1`).
    pub label: String,
    /// Horizontal coordinate.
    pub x: f64,
    /// Vertical coordinate.
    pub y: f64,
}

/// The final population of one run in one objective plane.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontPlot {
    /// Caption, e.g. the preset's name.
    pub title: String,
    /// Horizontal axis: objective and unit, e.g. from [`axis_label`].
    pub x_label: String,
    /// Vertical axis: objective and unit.
    pub y_label: String,
    /// Members of the population that are not on the first front.
    pub dominated: Vec<(f64, f64)>,
    /// The first non-dominated front.
    pub first_front: Vec<(f64, f64)>,
    /// Literature designs evaluated on the same road.
    pub literature: Vec<NamedPoint>,
    /// The trade-off point of the front.
    pub trade_off: Option<NamedPoint>,
}

/// Renders a [`FrontPlot`]: dominated points grey, the first front coloured, literature
/// points as labelled triangles, the trade-off point as a labelled square.
pub fn front_plot_svg(plot: &FrontPlot) -> Result<String, PlotError> {
    let panel = ScatterPanel {
        title: plot.title.clone(),
        x_label: plot.x_label.clone(),
        y_label: plot.y_label.clone(),
        layers: front_layers(plot),
    };
    render(&plot.title, (900, 650), |root| draw_scatter(root, &panel))
}

fn front_layers(plot: &FrontPlot) -> Vec<ScatterLayer> {
    let mut layers = vec![
        plain_layer(
            "dominated",
            DOMINATED_GREY,
            Marker::Ring,
            3,
            &plot.dominated,
        ),
        plain_layer("first front", PALETTE[0], Marker::Dot, 4, &plot.first_front),
    ];
    if !plot.literature.is_empty() {
        layers.push(named_layer(
            "literature (same road)",
            PALETTE[3],
            Marker::Triangle,
            &plot.literature,
        ));
    }
    if let Some(point) = &plot.trade_off {
        layers.push(named_layer(
            "trade-off",
            BLACK,
            Marker::Square,
            std::slice::from_ref(point),
        ));
    }
    layers
}

/// A layer without labels.
pub fn plain_layer(
    legend: &str,
    color: RGBColor,
    marker: Marker,
    size: i32,
    points: &[(f64, f64)],
) -> ScatterLayer {
    ScatterLayer {
        legend: legend.to_owned(),
        color,
        marker,
        size,
        points: points.to_vec(),
        labels: Vec::new(),
    }
}

/// A layer of named points, each labelled.
pub fn named_layer(
    legend: &str,
    color: RGBColor,
    marker: Marker,
    points: &[NamedPoint],
) -> ScatterLayer {
    ScatterLayer {
        legend: legend.to_owned(),
        color,
        marker,
        size: 6,
        points: points.iter().map(|p| (p.x, p.y)).collect(),
        labels: points.iter().map(|p| p.label.clone()).collect(),
    }
}

/// One generation of a run as the history plot needs it (`None` = not defined, e.g. F of
/// NSGA-II or the hypervolume of a five-objective run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryPoint {
    /// Completed generations.
    pub generation: usize,
    /// Mutation factor used to make the generation.
    pub mutation_factor: Option<f64>,
    /// Normalised population diversity.
    pub diversity: Option<f64>,
    /// Hypervolume of the first front.
    pub hypervolume: Option<f64>,
}

/// Renders F, diversity and hypervolume over the generations, one panel each; a quantity
/// the run does not define gets an empty panel that says so.
pub fn history_plot_svg(title: &str, history: &[HistoryPoint]) -> Result<String, PlotError> {
    type Quantity = (&'static str, &'static str, fn(&HistoryPoint) -> Option<f64>);
    let quantities: [Quantity; 3] = [
        ("mutation factor F", "F [-]", |h| h.mutation_factor),
        ("diversity D(g)/D(0)", "diversity [-]", |h| h.diversity),
        ("hypervolume of the first front", "HV", |h| h.hypervolume),
    ];
    let panels: Vec<LinePanel> = quantities
        .iter()
        .zip(PALETTE)
        .map(|(&(caption, y_label, pick), color)| LinePanel {
            title: format!("{title}: {caption}"),
            x_label: "generation".to_owned(),
            y_label: y_label.to_owned(),
            series: vec![LineSeriesData {
                legend: String::new(),
                color,
                points: history
                    .iter()
                    .filter_map(|h| pick(h).map(|v| (h.generation as f64, v)))
                    .collect(),
            }],
            x_categories: Vec::new(),
        })
        .collect();
    render(title, (900, 900), |root| {
        for (area, panel) in root.split_evenly((3, 1)).iter().zip(&panels) {
            draw_lines(area, panel)?;
        }
        Ok(())
    })
}

/// Renders scatter panels on a grid of `columns` columns.
pub fn scatter_grid_svg(
    title: &str,
    panels: &[ScatterPanel],
    columns: usize,
    panel_size: (u32, u32),
) -> Result<String, PlotError> {
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (panel_size.0 * columns as u32, panel_size.1 * rows as u32);
    render(title, size, |root| {
        for (area, panel) in root.split_evenly((rows, columns)).iter().zip(panels) {
            draw_scatter(area, panel)?;
        }
        Ok(())
    })
}

/// Renders one scatter panel.
pub fn scatter_svg(panel: &ScatterPanel, size: (u32, u32)) -> Result<String, PlotError> {
    scatter_grid_svg(&panel.title, std::slice::from_ref(panel), 1, size)
}

/// Renders one line panel.
pub fn line_svg(panel: &LinePanel, size: (u32, u32)) -> Result<String, PlotError> {
    render(&panel.title, size, |root| draw_lines(root, panel))
}

/// Renders a [`FrontPlot`] into `path`.
pub fn write_front_plot(path: &Path, plot: &FrontPlot) -> Result<(), PlotError> {
    write_svg(path, &front_plot_svg(plot)?)
}

/// Renders a run's history into `path`.
pub fn write_history_plot(
    path: &Path,
    title: &str,
    history: &[HistoryPoint],
) -> Result<(), PlotError> {
    write_svg(path, &history_plot_svg(title, history)?)
}

/// Writes an SVG text atomically (a reader never sees half a figure).
pub fn write_svg(path: &Path, svg: &str) -> Result<(), PlotError> {
    crate::experiment::output::write_atomically(path, |out| out.write_all(svg.as_bytes())).map_err(
        |e| PlotError::Write {
            path: path.display().to_string(),
            message: format!("{e:#}"),
        },
    )
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawResult = Result<(), String>;

fn render(
    figure: &str,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> DrawResult,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    let outcome = {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|()| draw(&root))
            .and_then(|()| root.present().map_err(|e| e.to_string()))
    };
    outcome.map_err(|message| PlotError::Render {
        figure: figure.to_owned(),
        message,
    })?;
    Ok(svg)
}

/// A tick label: at most four significant digits, without trailing zeros.
fn tick_label(value: &f64) -> String {
    if *value == 0.0 {
        return "0".to_owned();
    }
    let magnitude = value.abs().log10().floor();
    let decimals = (3.0 - magnitude).clamp(0.0, 12.0) as usize;
    let text = format!("{value:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// The data range `[lo, hi]` of finite values, widened by 5 % (and to a unit interval
/// around a single value) so that no marker sits on the frame.
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

fn draw_scatter(area: &Area<'_>, panel: &ScatterPanel) -> DrawResult {
    let points = || panel.layers.iter().flat_map(|l| l.points.iter().copied());
    let mut chart = framed_chart(
        area,
        (&panel.title, 21),
        45,
        (&panel.x_label, &panel.y_label),
        &[],
        points,
    )?;
    for layer in &panel.layers {
        draw_layer(&mut chart, layer)?;
        draw_labels(&mut chart, layer)?;
    }
    draw_legend(&mut chart)
}

type Chart<'a, DB> = plotters::chart::ChartContext<
    'a,
    DB,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A chart on `area` framed the way every panel is: the caption (text and font size),
/// axes padded around the finite `points`, axis descriptions and tidy tick labels, no
/// grid lines. `x_label_area` is the height reserved below the plot for the x axis.
fn framed_chart<'a, 'b, P>(
    area: &'a Area<'b>,
    (caption, caption_size): (&str, u32),
    x_label_area: u32,
    (x_label, y_label): (&str, &str),
    x_categories: &[String],
    points: impl Fn() -> P,
) -> Result<Chart<'a, SVGBackend<'b>>, String>
where
    P: Iterator<Item = (f64, f64)>,
{
    let x_range = padded_range(points().map(|p| p.0));
    let y_range = padded_range(points().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", caption_size).into_font())
        .margin(12)
        .x_label_area_size(x_label_area)
        .y_label_area_size(70)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(|e| e.to_string())?;
    // A categorical axis labels the whole numbers with their category and leaves the
    // ticks between blank.
    let category = |x: &f64| -> String {
        let k = x.round();
        if (x - k).abs() < 1e-9 && k >= 1.0 {
            x_categories
                .get(k as usize - 1)
                .cloned()
                .unwrap_or_default()
        } else {
            String::new()
        }
    };
    let x_tick: &dyn Fn(&f64) -> String = if x_categories.is_empty() {
        &tick_label
    } else {
        &category
    };
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(x_tick)
        .y_label_formatter(&tick_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

fn draw_layer<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    layer: &ScatterLayer,
) -> DrawResult {
    let (color, size) = (layer.color, layer.size);
    let filled: ShapeStyle = color.filled();
    match layer.marker {
        Marker::Dot => draw_marked(chart, layer, move |c| Circle::new(c, size, filled)),
        Marker::Ring => draw_marked(chart, layer, move |c| {
            Circle::new(c, size, color.stroke_width(1))
        }),
        Marker::Cross => draw_marked(chart, layer, move |c| {
            Cross::new(c, size, color.stroke_width(2))
        }),
        Marker::Triangle => draw_marked(chart, layer, move |c| {
            TriangleMarker::new(c, size + 1, filled)
        }),
        Marker::Square => draw_marked(chart, layer, move |(x, y)| {
            Rectangle::new([(x - size, y - size), (x + size, y + size)], filled)
        }),
    }
}

/// Draws a layer's points with the marker `make` builds at a pixel position and
/// registers the legend entry.
fn draw_marked<'a, DB, E>(
    chart: &mut Chart<'a, DB>,
    layer: &ScatterLayer,
    make: impl Fn((i32, i32)) -> E + Copy + 'a,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    E: plotters::element::Drawable<DB> + 'a,
    for<'b> &'b E: plotters::element::PointCollection<'b, (i32, i32)>,
{
    let finite = layer
        .points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let series = chart
        .draw_series(finite.map(|&(x, y)| EmptyElement::at((x, y)) + make((0, 0))))
        .map_err(|e| e.to_string())?;
    if !layer.legend.is_empty() {
        series.label(&layer.legend).legend(make);
    }
    Ok(())
}

fn draw_labels<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    layer: &ScatterLayer,
) -> DrawResult {
    let offset = (layer.size + 3, -layer.size - 3);
    let font = ("sans-serif", 16).into_font().color(&layer.color);
    let labelled = layer
        .points
        .iter()
        .zip(&layer.labels)
        .filter(|(p, _)| p.0.is_finite() && p.1.is_finite());
    chart
        .draw_series(labelled.map(|(&(x, y), label)| {
            EmptyElement::at((x, y)) + Text::new(label.clone(), offset, font.clone())
        }))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

fn draw_lines(area: &Area<'_>, panel: &LinePanel) -> DrawResult {
    let points = || panel.series.iter().flat_map(|s| s.points.iter().copied());
    let no_data = points().all(|p| !(p.0.is_finite() && p.1.is_finite()));
    let title = if no_data {
        format!("{} (not defined for this run)", panel.title)
    } else {
        panel.title.clone()
    };
    let mut chart = framed_chart(
        area,
        (&title, 20),
        40,
        (&panel.x_label, &panel.y_label),
        &panel.x_categories,
        points,
    )?;
    for series in &panel.series {
        let finite = series
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let style = series.color.stroke_width(2);
        let drawn = chart
            .draw_series(LineSeries::new(finite, style))
            .map_err(|e| e.to_string())?;
        if !series.legend.is_empty() {
            drawn
                .label(&series.legend)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], style));
        }
    }
    draw_legend(&mut chart)
}

fn draw_legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>) -> DrawResult {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_front() -> FrontPlot {
        FrontPlot {
            title: "paper-acc-v1".into(),
            x_label: axis_label("peak_acc_seat", Some("m/s^2")),
            y_label: axis_label("peak_v_1", Some("m/s")),
            dominated: vec![(3.0, 1.2), (3.5, 1.0)],
            first_front: vec![(1.5, 1.3), (2.0, 0.9), (3.0, 0.7)],
            literature: vec![NamedPoint {
                label: "C'1 & <x>".into(),
                x: 2.5,
                y: 0.88,
            }],
            trade_off: Some(NamedPoint {
                label: "C1".into(),
                x: 2.0,
                y: 0.9,
            }),
        }
    }

    #[test]
    fn front_plot_names_axes_with_units_and_labels_points() {
        let svg = front_plot_svg(&sample_front()).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
        assert!(svg.contains("peak_acc_seat [m/s^2]"));
        assert!(svg.contains("peak_v_1 [m/s]"));
        assert!(svg.contains("\nC1\n"));
        assert!(
            svg.contains("C&apos;1 &amp; &lt;x&gt;"),
            "labels are escaped"
        );
        assert!(svg.contains("first front") && svg.contains("trade-off"));
    }

    #[test]
    fn history_plot_says_when_a_quantity_is_undefined() {
        let history: Vec<HistoryPoint> = (0..5)
            .map(|g| HistoryPoint {
                generation: g,
                mutation_factor: Some(0.5),
                diversity: Some(1.0 / (1.0 + g as f64)),
                hypervolume: None,
            })
            .collect();
        let svg = history_plot_svg("run", &history).unwrap();
        assert!(svg.contains("hypervolume of the first front (not defined for this run)"));
        assert!(!svg.contains("mutation factor F (not defined"));
    }

    #[test]
    fn ranges_skip_non_finite_values_and_widen_single_values() {
        assert_eq!(
            padded_range([f64::NAN, 2.0, f64::INFINITY].into_iter()),
            (1.0, 3.0)
        );
        assert_eq!(padded_range(std::iter::empty()), (0.0, 1.0));
        let (lo, hi) = padded_range([0.0, 10.0].into_iter());
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }

    #[test]
    fn tick_labels_drop_needless_decimals() {
        assert_eq!(tick_label(&100.0), "100");
        assert_eq!(tick_label(&0.0), "0");
        assert_eq!(tick_label(&1.25), "1.25");
        assert_eq!(tick_label(&0.0125), "0.0125");
        assert_eq!(tick_label(&-2.5), "-2.5");
        assert_eq!(tick_label(&123456.0), "123456");
    }

    #[test]
    fn a_categorical_axis_names_its_categories_and_no_ticks_between() {
        let panel = LinePanel {
            title: "categories".to_owned(),
            x_label: "objective".to_owned(),
            y_label: "ratio".to_owned(),
            series: vec![LineSeriesData {
                legend: "a".to_owned(),
                color: PALETTE[0],
                points: vec![(1.0, 1.0), (2.0, 1.2), (3.0, 0.9)],
            }],
            x_categories: ["peak_acc_seat", "peak_v_1", "peak_d_2"]
                .map(String::from)
                .to_vec(),
        };
        let svg = line_svg(&panel, (600, 400)).expect("renders");
        // The texts of the SVG's elements.
        let texts: Vec<&str> = svg
            .split('>')
            .filter_map(|part| part.split('<').next())
            .map(str::trim)
            .collect();
        for name in &panel.x_categories {
            assert!(texts.contains(&name.as_str()), "{name} is a tick label");
        }
        for between in ["1.5", "2.5"] {
            assert!(!texts.contains(&between), "no tick label {between}");
        }
    }

    #[test]
    fn an_axis_label_carries_the_unit_it_is_given() {
        assert_eq!(axis_label("something", None), "something");
        assert_eq!(
            axis_label("peak_acc_seat", Some("m/s2")),
            "peak_acc_seat [m/s2]"
        );
        assert_eq!(axis_label("dtl_rms_1", Some("1")), "dtl_rms_1");
    }
}
