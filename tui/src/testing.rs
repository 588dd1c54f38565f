//! Snapshot tests of every screen, rendered on a `TestBackend` from the synthetic run of
//! [`crate::demo`] after generation 96 of 240.

use crate::app::{App, Panel, UiEvent};
pub use crate::demo::{FRONT_SIZE, decider, problem, response, snapshot};
use crate::model::Road;
use crate::ui;
use ratatui::{Terminal, backend::TestBackend, buffer::Buffer};

pub const GENERATION: usize = 96;

/// An app that has seen generations 0..=GENERATION, at `width` x `height`.
pub fn app(width: u16, height: u16) -> App {
    let mut app = App::new(problem()).with_decider(decider());
    app.resize(width, height);
    for generation in 0..=GENERATION {
        app.apply(UiEvent::Snapshot(Box::new(snapshot(generation))));
    }
    app
}

/// The text of the screen; also used for docs/TUI.md.
pub fn screen(app: &App) -> String {
    let (width, height) = app.terminal_size;
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("test backend");
    terminal.draw(|frame| ui::draw(frame, app)).expect("draw");
    terminal.backend().to_string()
}

/// `app` showing `panel`, with the selected design's response already received.
pub fn showing(mut app: App, panel: Panel) -> App {
    app.panel = panel;
    if let Some((_, member)) = app.selected_member() {
        let response = response(&member.variables, app.response_road);
        app.apply(UiEvent::Response(response));
    }
    app
}

mod screens {
    use super::*;
    use insta::assert_snapshot;

    #[test]
    fn fronts_80x24() {
        assert_snapshot!(screen(&showing(app(80, 24), Panel::Fronts)));
    }

    #[test]
    fn fuzzy_80x24() {
        assert_snapshot!(screen(&showing(app(80, 24), Panel::Fuzzy)));
    }

    #[test]
    fn progress_80x24() {
        assert_snapshot!(screen(&showing(app(80, 24), Panel::Progress)));
    }

    #[test]
    fn design_80x24() {
        assert_snapshot!(screen(&showing(app(80, 24), Panel::Design)));
    }

    #[test]
    fn design_double_bump_80x24() {
        let mut app = app(80, 24);
        app.response_road = Road::DoubleBump;
        assert_snapshot!(screen(&showing(app, Panel::Design)));
    }

    #[test]
    fn grid_160x48() {
        assert_snapshot!(screen(&showing(app(160, 48), Panel::Fronts)));
    }

    #[test]
    fn fronts_in_the_suspension_travel_plane_80x24() {
        let mut app = showing(app(80, 24), Panel::Fronts);
        for key in ['y', 'y', 'y', 'x', 'x', 'x'] {
            app.handle_key(crossterm::event::KeyEvent::from(
                crossterm::event::KeyCode::Char(key),
            ));
        }
        assert_eq!(
            (app.x_objective, app.y_objective),
            (3, 4),
            "peak_d_1 against peak_d_2"
        );
        assert_snapshot!(screen(&app));
    }

    #[test]
    fn notice_and_failure_take_the_footer_80x24() {
        let mut app = showing(app(80, 24), Panel::Progress);
        app.apply(UiEvent::Notice(
            "exported to results/run-1 (front.csv, history.csv)".into(),
        ));
        let text = screen(&app);
        let footer = text.lines().last().unwrap_or_default();
        assert!(
            footer.contains("exported to results/run-1") && footer.contains("q quit"),
            "{footer}"
        );
        app.apply(UiEvent::Error(
            "FMU instantiation failed: Vehicle5Dof.so not found".into(),
        ));
        let text = screen(&app);
        let footer = text.lines().last().unwrap_or_default();
        assert!(
            footer.contains("error: FMU instantiation failed"),
            "{footer}"
        );
        assert!(text.lines().next().unwrap_or_default().contains("failed"));
    }

    #[test]
    fn infeasible_designs_are_drawn_apart_and_counted() {
        let mut app = app(80, 24);
        let mut last = snapshot(GENERATION + 1);
        let dominated: Vec<usize> = (0..last.population.len())
            .filter(|&i| last.population[i].rank > 0)
            .take(3)
            .collect();
        for &i in &dominated {
            last.population[i].feasible = false;
        }
        app.apply(UiEvent::Snapshot(Box::new(last)));
        let app = showing(app, Panel::Fronts);
        let text = screen(&app);
        assert!(text.contains("infeasible 3"), "{text}");
        // Drawn in their own colour.
        let (width, height) = app.terminal_size;
        let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("backend");
        terminal.draw(|frame| ui::draw(frame, &app)).expect("draw");
        let buffer: &Buffer = terminal.backend().buffer();
        let red = buffer
            .content()
            .iter()
            .filter(|cell| cell.fg == crate::theme::INFEASIBLE && cell.symbol() != " ")
            .count();
        assert!(red >= 2, "the legend mark and at least one point: {red}");
        // Without infeasible designs the legend does not mention them.
        assert!(!screen(&showing(super::app(80, 24), Panel::Fronts)).contains("infeasible"));
    }

    #[test]
    fn design_without_its_response_says_it_is_waiting() {
        let mut app = app(80, 24);
        app.panel = Panel::Design;
        assert!(screen(&app).contains("waiting for the worker to simulate this design on the"));
    }

    /// Presses `keys` in order.
    fn pressing(mut app: App, keys: &[crossterm::event::KeyCode]) -> App {
        for &key in keys {
            app.handle_key(crossterm::event::KeyEvent::from(key));
        }
        app
    }

    #[test]
    fn decide_80x24() {
        assert_snapshot!(screen(&showing(app(80, 24), Panel::Decide)));
    }

    #[test]
    fn decide_asf_with_a_heavier_seat_acceleration_80x24() {
        use crossterm::event::KeyCode::{Char, Down};
        // asf; peak_acc_seat weighted 0.50, its reference 0.20 towards the nadir; then the
        // cursor on peak_v_1.
        let keys = [
            Char('m'),
            Char('+'),
            Char('+'),
            Char('+'),
            Char('+'),
            Char('+'),
            Char('+'),
            Char(']'),
            Char(']'),
            Char(']'),
            Char(']'),
            Down,
        ];
        let app = pressing(app(80, 24), &keys);
        assert_eq!(app.decision.method, crate::decision::DecisionMethod::Asf);
        assert_eq!(app.decision.weights[0], 0.5);
        assert_eq!(app.decision.reference[0], 0.2);
        let text = screen(&showing(app, Panel::Decide));
        assert!(text.contains("0.50       0.20"), "{text}");
        assert_snapshot!(text);
    }

    #[test]
    fn decide_reports_a_method_the_decider_refuses_80x24() {
        use crossterm::event::KeyCode::Char;
        let app = pressing(app(80, 24), &[Char('m'), Char('m'), Char('m')]);
        assert_eq!(app.decision.method, crate::decision::DecisionMethod::Knee);
        let text = screen(&showing(app, Panel::Decide));
        assert!(
            text.contains("no design chosen: knee is not in the demo"),
            "{text}"
        );
        assert_snapshot!(text);
    }

    #[test]
    fn parallel_coordinates_80x24() {
        use crossterm::event::KeyCode::Char;
        let app = pressing(showing(app(80, 24), Panel::Fronts), &[Char('v')]);
        let text = screen(&app);
        for name in ["peak_acc_seat", "peak_v_1", "peak_d_2"] {
            assert!(text.contains(name), "{name}: {text}");
        }
        assert_snapshot!(text);
    }

    #[test]
    fn help_overlay_80x24() {
        let mut app = showing(app(80, 24), Panel::Fronts);
        app.help_visible = true;
        assert_snapshot!(screen(&app));
    }

    #[test]
    fn too_small_79x24() {
        let app = app(79, 24);
        let text = screen(&app);
        assert!(text.contains("terminal too small: 80x24 needed, have 79x24"));
        assert_snapshot!(text);
    }

    #[test]
    fn waiting_for_the_first_generation_80x24() {
        let mut app = App::new(problem());
        app.resize(80, 24);
        assert_snapshot!(screen(&app));
    }
}

/// Every panel at sizes between the snapshot sizes, and tiny terminals: no panic, and the
/// frame a user relies on is there.
mod sizes {
    use super::*;

    #[test]
    fn every_panel_renders_at_every_size_from_80x24_up() {
        for (width, height) in [
            (80, 24),
            (97, 31),
            (120, 30),
            (159, 47),
            (160, 48),
            (213, 61),
            (300, 24),
            (80, 70),
        ] {
            for panel in Panel::ALL {
                let mut app = showing(app(width, height), panel);
                for help_visible in [false, true] {
                    app.help_visible = help_visible;
                    let text = screen(&app);
                    let first = text.lines().next().unwrap_or_default();
                    assert!(
                        first.contains("MFDE") && first.contains("running"),
                        "{width}x{height}: {first}"
                    );
                    assert!(text.contains(panel.title()), "{width}x{height} {panel:?}");
                    assert_eq!(
                        text.contains("Keys"),
                        help_visible,
                        "{width}x{height} {panel:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn tiny_terminals_get_the_size_message() {
        // The message, centred and wrapped to the width, from row (height - 2) / 2 down;
        // below 1x3 only what fits: (row, text) of each non-blank row.
        let message = |have: &str| format!("terminal too small: 80x24 needed, have {have}");
        let hint = "enlarge the window, or press q to quit";
        type Shown = Vec<(usize, String)>;
        let cases: [((u16, u16), Shown); 4] = [
            ((1, 1), vec![(0, "t".to_owned())]),
            (
                (10, 3),
                vec![
                    (0, "terminal".to_owned()),
                    (1, "too small:".to_owned()),
                    (2, "80x24".to_owned()),
                ],
            ),
            (
                (79, 40),
                vec![(19, message("79x40")), (20, hint.to_owned())],
            ),
            (
                (200, 23),
                vec![(10, message("200x23")), (11, hint.to_owned())],
            ),
        ];
        for ((width, height), expected) in cases {
            let text = screen(&app(width, height));
            let rows: Vec<&str> = text.lines().map(|line| line.trim_matches('"')).collect();
            assert_eq!(rows.len(), usize::from(height), "{width}x{height}:\n{text}");
            assert!(
                rows.iter()
                    .all(|row| row.chars().count() == usize::from(width)),
                "{width}x{height}:\n{text}"
            );
            let shown: Vec<(usize, String)> = rows
                .iter()
                .enumerate()
                .filter(|(_, row)| !row.trim().is_empty())
                .map(|(k, row)| (k, row.trim().to_owned()))
                .collect();
            assert_eq!(shown, expected, "{width}x{height}:\n{text}");
        }
    }
}

/// What the text snapshots cannot show: the colors that carry meaning.
mod colors {
    use super::*;
    use crate::theme;

    fn cells_with(buf: &Buffer, keep: impl Fn(&ratatui::buffer::Cell) -> bool) -> usize {
        buf.content.iter().filter(|c| keep(c)).count()
    }

    fn rendered(app: &App) -> Buffer {
        let (width, height) = app.terminal_size;
        let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("test backend");
        terminal.draw(|frame| ui::draw(frame, app)).expect("draw");
        terminal.backend().buffer().clone()
    }

    fn braille(cell: &ratatui::buffer::Cell) -> bool {
        cell.symbol()
            .chars()
            .all(|c| ('\u{2801}'..='\u{28ff}').contains(&c))
    }

    #[test]
    fn first_front_and_dominated_points_differ_in_color() {
        let buf = rendered(&showing(app(80, 24), Panel::Fronts));
        let front = cells_with(&buf, |c| braille(c) && c.fg == theme::FRONT);
        let dominated = cells_with(&buf, |c| braille(c) && c.fg == theme::MUTED);
        assert!(front >= 10, "{front} first-front cells");
        assert!(dominated >= 10, "{dominated} dominated cells");
        // The selection starts on the trade-off point, whose marker it then highlights.
        let highlighted = |c: &ratatui::buffer::Cell| {
            c.symbol() == "◆"
                && c.fg == theme::TRADE_OFF
                && c.modifier.contains(ratatui::style::Modifier::REVERSED)
        };
        assert_eq!(cells_with(&buf, highlighted), 1);
    }

    #[test]
    fn parallel_coordinates_draw_infeasible_designs_in_their_own_colour() {
        let mut app = app(80, 24);
        let mut last = snapshot(GENERATION + 1);
        for point in last.population.iter_mut().filter(|p| p.rank > 0).take(5) {
            point.feasible = false;
        }
        app.apply(UiEvent::Snapshot(Box::new(last)));
        let mut app = showing(app, Panel::Fronts);
        app.fronts_view = crate::app::FrontsView::ParallelCoordinates;
        let buf = rendered(&app);
        let red = cells_with(&buf, |c| braille(c) && c.fg == theme::INFEASIBLE);
        let front = cells_with(&buf, |c| braille(c) && c.fg == theme::FRONT);
        assert!(red >= 10, "{red} infeasible cells");
        assert!(front >= 10, "{front} first-front cells");
        let selected = cells_with(&buf, |c| c.symbol() == "◎" && c.fg == theme::SELECTED);
        assert_eq!(selected, 5, "the selection marked on each of the five axes");
    }

    #[test]
    fn rule_cells_are_shaded_by_firing_strength() {
        let app = showing(app(80, 24), Panel::Fuzzy);
        let buf = rendered(&app);
        let fuzzy = app
            .snapshot
            .as_ref()
            .and_then(|s| s.fuzzy.clone())
            .expect("fuzzy");
        for strengths in fuzzy.firing_strengths {
            for strength in strengths {
                let background = theme::strength_background(strength).bg;
                assert!(
                    cells_with(&buf, |c| Some(c.bg) == background) >= 6,
                    "strength {strength}"
                );
            }
        }
        let [weak, strong] = [0.0, 1.0].map(|s| theme::strength_background(s).bg);
        assert_ne!(weak, strong);
    }
}

/// Each panel alone in a 160x48 area, as documented in docs/TUI.md.
mod panels_160x48 {
    use super::*;
    use crate::panels::{decide, design, fronts, fuzzy, progress};
    use insta::assert_snapshot;
    use ratatui::layout::Rect;

    fn panel(render: fn(&App, Rect, &mut Buffer, bool), panel: Panel) -> String {
        let app = showing(app(160, 48), panel);
        let mut terminal = Terminal::new(TestBackend::new(160, 48)).expect("test backend");
        terminal
            .draw(|frame| {
                let area = frame.area();
                render(&app, area, frame.buffer_mut(), true)
            })
            .expect("draw");
        terminal.backend().to_string()
    }

    #[test]
    fn fronts() {
        assert_snapshot!(panel(fronts::render, Panel::Fronts));
    }

    #[test]
    fn fuzzy() {
        assert_snapshot!(panel(fuzzy::render, Panel::Fuzzy));
    }

    #[test]
    fn progress() {
        assert_snapshot!(panel(progress::render, Panel::Progress));
    }

    #[test]
    fn design() {
        assert_snapshot!(panel(design::render, Panel::Design));
    }

    #[test]
    fn decide() {
        assert_snapshot!(panel(decide::render, Panel::Decide));
    }

    #[test]
    fn parallel_coordinates() {
        let mut app = showing(app(160, 48), Panel::Fronts);
        app.fronts_view = crate::app::FrontsView::ParallelCoordinates;
        let mut terminal = Terminal::new(TestBackend::new(160, 48)).expect("test backend");
        terminal
            .draw(|frame| {
                let area = frame.area();
                fronts::render(&app, area, frame.buffer_mut(), true)
            })
            .expect("draw");
        assert_snapshot!(terminal.backend().to_string());
    }
}
