//! The UI thread's state and the only place keys and worker events change it.
//!
//! Panels render from [`App`] and never mutate it. A key or an event from the worker may
//! produce an [`Action`] for the worker (pause, export, simulate a design): the UI never
//! calls into the optimiser, it asks.

use crate::decision::{Decider, DecisionSettings};
use crate::model::{
    FrontMember, GenerationSnapshot, History, ProblemInfo, Road, RunState, TimeResponse,
};
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// Below this size nothing but a message is drawn.
pub const MIN_SIZE: (u16, u16) = (80, 24);
/// From this size on all five panels are shown at once.
pub const GRID_SIZE: (u16, u16) = (160, 48);

/// The five panels, in tab order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Panel {
    Fronts,
    Fuzzy,
    Progress,
    Design,
    Decide,
}

impl Panel {
    pub const ALL: [Panel; 5] = [
        Panel::Fronts,
        Panel::Fuzzy,
        Panel::Progress,
        Panel::Design,
        Panel::Decide,
    ];

    pub fn title(self) -> &'static str {
        match self {
            Panel::Fronts => "Fronts",
            Panel::Fuzzy => "Fuzzy F",
            Panel::Progress => "Progress",
            Panel::Design => "Design",
            Panel::Decide => "Decide",
        }
    }

    fn index(self) -> usize {
        Panel::ALL.iter().position(|&p| p == self).unwrap_or(0)
    }

    fn offset(self, by: usize) -> Panel {
        Panel::ALL[(self.index() + by) % Panel::ALL.len()]
    }
}

/// How the body of the screen is arranged for the current terminal size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScreenLayout {
    TooSmall,
    /// One panel at a time under a tab bar.
    Single,
    /// All five panels at once (Fronts and Design on the left; Fuzzy, Progress and
    /// Decide on the right); the current panel has the focus frame.
    Grid,
}

/// What the Fronts panel draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrontsView {
    /// The population in the plane of two objectives (`x`, `y`).
    Projection,
    /// One normalised axis per objective, a line per design (three objectives or more).
    ParallelCoordinates,
}

/// What the UI asks of the worker.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    Pause,
    Resume,
    /// Run exactly one more generation, then stay paused.
    StepOne,
    /// Write the current state to disk (the worker decides where and reports a notice).
    Export,
    Quit,
    /// Simulate one first-front design and send back a [`TimeResponse`].
    RequestResponse(ResponseRequest),
}

/// A design to simulate; the variables are included so that a newer generation having
/// replaced the front does not make the worker simulate a different design.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseRequest {
    pub generation: usize,
    /// Index into the snapshot's `first_front`.
    pub front_index: usize,
    pub variables: Vec<f64>,
    pub road: Road,
}

/// What the worker tells the UI.
#[derive(Debug, Clone, PartialEq)]
pub enum UiEvent {
    Snapshot(Box<GenerationSnapshot>),
    Response(TimeResponse),
    /// A one-line message for the status line, e.g. where an export was written.
    Notice(String),
    Finished,
    Error(String),
}

/// Everything the UI knows; rendered by [`crate::ui::draw`].
#[derive(Debug, Clone)]
pub struct App {
    pub problem: ProblemInfo,
    pub snapshot: Option<GenerationSnapshot>,
    pub history: History,
    pub response: Option<TimeResponse>,
    pub run_state: RunState,
    pub panel: Panel,
    pub x_objective: usize,
    pub y_objective: usize,
    /// Position in the first front sorted by the x objective; `None` follows the chosen
    /// design ([`App::chosen`]).
    pub selection: Option<usize>,
    pub fronts_view: FrontsView,
    /// The decision method and its settings.
    pub decision: DecisionSettings,
    /// The objective whose weight or reference the decision keys change.
    pub decision_objective: usize,
    /// The decision for the current snapshot: the chosen first-front index, or why
    /// there is none; `None` without a decider or a snapshot.
    pub decided: Option<Result<usize, String>>,
    decider: Option<Decider>,
    /// The road the Design panel shows the response on.
    pub response_road: Road,
    pub help_visible: bool,
    pub terminal_size: (u16, u16),
    pub notice: Option<String>,
    last_request: Option<(Vec<f64>, Road)>,
}

impl App {
    pub fn new(problem: ProblemInfo) -> Self {
        let y_objective = usize::from(problem.objectives.len() > 1);
        let decision = DecisionSettings::new(problem.objectives.len());
        Self {
            problem,
            snapshot: None,
            history: History::default(),
            response: None,
            run_state: RunState::Running,
            panel: Panel::Fronts,
            x_objective: 0,
            y_objective,
            selection: None,
            fronts_view: FrontsView::Projection,
            decision,
            decision_objective: 0,
            decided: None,
            decider: None,
            response_road: Road::Optimisation,
            help_visible: false,
            terminal_size: MIN_SIZE,
            notice: None,
            last_request: None,
        }
    }

    /// The app with `decider` choosing the design the decision panel shows.
    pub fn with_decider(mut self, decider: Decider) -> Self {
        self.decider = Some(decider);
        self.decide();
        self
    }

    /// The first-front index of the chosen design: the decider's choice, or without a
    /// decider the optimiser's trade-off point; `None` when the decision failed.
    pub fn chosen(&self) -> Option<usize> {
        match &self.decided {
            Some(Ok(index)) => Some(*index),
            Some(Err(_)) => None,
            None if self.decider.is_none() => self.snapshot.as_ref()?.trade_off,
            None => None,
        }
    }

    /// The label of the chosen design on the plots: its method's name.
    pub fn chosen_label(&self) -> &'static str {
        if self.decider.is_some() {
            self.decision.method.name()
        } else {
            "trade-off"
        }
    }

    pub fn has_decider(&self) -> bool {
        self.decider.is_some()
    }

    /// True if the parallel-coordinates view can be drawn (three objectives or more).
    pub fn parallel_coordinates_available(&self) -> bool {
        self.problem.objectives.len() >= 3
    }

    pub fn layout(&self) -> ScreenLayout {
        let (width, height) = self.terminal_size;
        if width < MIN_SIZE.0 || height < MIN_SIZE.1 {
            ScreenLayout::TooSmall
        } else if width >= GRID_SIZE.0 && height >= GRID_SIZE.1 {
            ScreenLayout::Grid
        } else {
            ScreenLayout::Single
        }
    }

    pub fn too_small(&self) -> bool {
        self.layout() == ScreenLayout::TooSmall
    }

    pub fn is_paused(&self) -> bool {
        self.run_state == RunState::Paused
    }

    /// Records a new terminal size; may request a response if the Design panel became visible.
    pub fn resize(&mut self, width: u16, height: u16) -> Option<Action> {
        self.terminal_size = (width, height);
        self.request_response_if_needed()
    }

    pub fn handle_key(&mut self, key: KeyEvent) -> Option<Action> {
        if key.kind == KeyEventKind::Release {
            return None;
        }
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        match key.code {
            KeyCode::Char('c') if ctrl => return Some(Action::Quit),
            KeyCode::Char('q') => return Some(Action::Quit),
            KeyCode::Char('?') => {
                self.help_visible = !self.help_visible;
                return None;
            }
            KeyCode::Esc => {
                self.help_visible = false;
                return None;
            }
            _ if self.help_visible => return None,
            _ => {}
        }
        match key.code {
            KeyCode::Char(' ') => self.toggle_pause(),
            KeyCode::Char('n') if self.is_paused() => Some(Action::StepOne),
            KeyCode::Char('e') => {
                self.notice = Some("export requested".to_string());
                Some(Action::Export)
            }
            KeyCode::Tab => self.show_panel(self.panel.offset(1)),
            KeyCode::BackTab => self.show_panel(self.panel.offset(Panel::ALL.len() - 1)),
            KeyCode::Char(digit @ '1'..='5') => {
                let index = digit as usize - '1' as usize;
                self.show_panel(Panel::ALL[index])
            }
            KeyCode::Char('x') => self.cycle_x_objective(),
            KeyCode::Char('y') => {
                self.y_objective = self.next_objective(self.y_objective, self.x_objective);
                None
            }
            KeyCode::Left => self.move_selection(-1),
            KeyCode::Right => self.move_selection(1),
            KeyCode::Char('v') => {
                self.fronts_view = match self.fronts_view {
                    FrontsView::Projection if self.parallel_coordinates_available() => {
                        FrontsView::ParallelCoordinates
                    }
                    _ => FrontsView::Projection,
                };
                None
            }
            KeyCode::Char('m') => self.change_decision(|d, _| d.method = d.method.offset(1)),
            KeyCode::Char('M') => self.change_decision(|d, _| d.method = d.method.offset(-1)),
            KeyCode::Up => self.step_decision_objective(-1),
            KeyCode::Down => self.step_decision_objective(1),
            KeyCode::Char('+' | '=') => self.change_decision(|d, j| d.adjust_weight(j, 1)),
            KeyCode::Char('-') => self.change_decision(|d, j| d.adjust_weight(j, -1)),
            KeyCode::Char(']') => self.change_decision(|d, j| d.adjust_reference(j, 1)),
            KeyCode::Char('[') => self.change_decision(|d, j| d.adjust_reference(j, -1)),
            KeyCode::Char('p') => self.change_decision(|d, _| d.adjust_p(1)),
            KeyCode::Char('P') => self.change_decision(|d, _| d.adjust_p(-1)),
            KeyCode::Char('r') => {
                let method = self.decision.method;
                self.change_decision(|d, _| {
                    *d = DecisionSettings {
                        method,
                        ..DecisionSettings::new(d.weights.len())
                    }
                })
            }
            KeyCode::Char('b') => {
                self.response_road = self.response_road.other();
                if self.layout() != ScreenLayout::Grid {
                    self.panel = Panel::Design;
                }
                self.request_response_if_needed()
            }
            _ => None,
        }
    }

    /// Applies a worker event; may request the response of a newly selected design.
    pub fn apply(&mut self, event: UiEvent) -> Option<Action> {
        match event {
            UiEvent::Snapshot(snapshot) => {
                self.history.record(&snapshot);
                self.snapshot = Some(*snapshot);
                self.decide();
                if let Some(position) = self.selection {
                    self.selection = Some(position.min(self.front_len().saturating_sub(1)));
                }
                return self.request_response_if_needed();
            }
            UiEvent::Response(response) => self.response = Some(response),
            UiEvent::Notice(message) => self.notice = Some(message),
            UiEvent::Finished => self.run_state = RunState::Finished,
            UiEvent::Error(message) => self.run_state = RunState::Failed(message),
        }
        None
    }

    /// The worker hung up: unless it said the run ended, that is a failure to show.
    pub fn worker_disconnected(&mut self) {
        if matches!(self.run_state, RunState::Running | RunState::Paused) {
            self.run_state = RunState::Failed(
                "the optimisation worker stopped without reporting the end of the run".into(),
            );
        }
    }

    /// Indices into `first_front`, ordered by the x objective (ties by the y objective).
    pub fn front_order(&self) -> Vec<usize> {
        let Some(snapshot) = &self.snapshot else {
            return Vec::new();
        };
        let key = |member: &FrontMember, objective: usize| {
            member
                .objectives
                .get(objective)
                .copied()
                .unwrap_or(f64::NAN)
        };
        let front = &snapshot.first_front;
        let mut order: Vec<usize> = (0..front.len()).collect();
        order.sort_by(|&a, &b| {
            key(&front[a], self.x_objective)
                .total_cmp(&key(&front[b], self.x_objective))
                .then(key(&front[a], self.y_objective).total_cmp(&key(&front[b], self.y_objective)))
        });
        order
    }

    /// The selected position in [`App::front_order`], if the front is not empty.
    pub fn selected_position(&self) -> Option<usize> {
        let len = self.front_len();
        if len == 0 {
            return None;
        }
        let position = match self.selection {
            Some(position) => position,
            None => self.chosen_position().unwrap_or(0),
        };
        Some(position.min(len - 1))
    }

    /// The selected first-front index and member.
    pub fn selected_member(&self) -> Option<(usize, &FrontMember)> {
        let snapshot = self.snapshot.as_ref()?;
        let index = *self.front_order().get(self.selected_position()?)?;
        Some((index, snapshot.first_front.get(index)?))
    }

    /// The response of the selected design on the chosen road, if it has arrived.
    pub fn selected_response(&self) -> Option<&TimeResponse> {
        let (_, member) = self.selected_member()?;
        self.response
            .as_ref()
            .filter(|r| r.road == self.response_road && r.variables == member.variables)
    }

    pub fn design_visible(&self) -> bool {
        match self.layout() {
            ScreenLayout::Grid => true,
            ScreenLayout::Single => self.panel == Panel::Design,
            ScreenLayout::TooSmall => false,
        }
    }

    fn front_len(&self) -> usize {
        self.snapshot.as_ref().map_or(0, |s| s.first_front.len())
    }

    fn chosen_position(&self) -> Option<usize> {
        let chosen = self.chosen()?;
        self.front_order().iter().position(|&i| i == chosen)
    }

    /// Asks the decider again, for a new snapshot or new settings.
    fn decide(&mut self) {
        let (Some(decider), Some(snapshot)) = (&self.decider, &self.snapshot) else {
            self.decided = None;
            return;
        };
        let front: Vec<Vec<f64>> = snapshot
            .first_front
            .iter()
            .map(|m| m.objectives.clone())
            .collect();
        self.decided = Some(decider.decide(&self.decision, &front));
    }

    /// Applies a change of the decision settings (given the selected objective); the
    /// selection then follows the newly chosen design.
    fn change_decision(
        &mut self,
        change: impl FnOnce(&mut DecisionSettings, usize),
    ) -> Option<Action> {
        change(&mut self.decision, self.decision_objective);
        self.decide();
        self.selection = None;
        self.request_response_if_needed()
    }

    fn step_decision_objective(&mut self, step: isize) -> Option<Action> {
        let count = self.problem.objectives.len();
        if count > 0 {
            self.decision_objective =
                (self.decision_objective as isize + step).rem_euclid(count as isize) as usize;
        }
        None
    }

    fn toggle_pause(&mut self) -> Option<Action> {
        match self.run_state {
            RunState::Running => {
                self.run_state = RunState::Paused;
                Some(Action::Pause)
            }
            RunState::Paused => {
                self.run_state = RunState::Running;
                Some(Action::Resume)
            }
            RunState::Finished | RunState::Failed(_) => None,
        }
    }

    fn show_panel(&mut self, panel: Panel) -> Option<Action> {
        self.panel = panel;
        self.request_response_if_needed()
    }

    /// Changes the x objective while keeping the same design selected.
    fn cycle_x_objective(&mut self) -> Option<Action> {
        let selected = self.selected_member().map(|(index, _)| index);
        self.x_objective = self.next_objective(self.x_objective, self.y_objective);
        if self.selection.is_some() {
            self.selection = selected.and_then(|i| self.front_order().iter().position(|&j| j == i));
        }
        None
    }

    /// The objective after `current`, skipping `other` so the two axes never coincide.
    fn next_objective(&self, current: usize, other: usize) -> usize {
        let count = self.problem.objectives.len();
        if count < 2 {
            return current;
        }
        let mut next = (current + 1) % count;
        if next == other {
            next = (next + 1) % count;
        }
        if next == other { current } else { next }
    }

    fn move_selection(&mut self, step: isize) -> Option<Action> {
        let position = self.selected_position()?;
        let last = self.front_len() - 1;
        self.selection = Some(position.saturating_add_signed(step).min(last));
        self.request_response_if_needed()
    }

    fn request_response_if_needed(&mut self) -> Option<Action> {
        if !self.design_visible() {
            return None;
        }
        let generation = self.snapshot.as_ref()?.generation;
        let (front_index, member) = self.selected_member()?;
        let wanted = (member.variables.clone(), self.response_road);
        if self.last_request.as_ref() == Some(&wanted) {
            return None;
        }
        let request = ResponseRequest {
            generation,
            front_index,
            variables: wanted.0.clone(),
            road: wanted.1,
        };
        self.last_request = Some(wanted);
        Some(Action::RequestResponse(request))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing;
    use crossterm::event::KeyEventState;

    fn press(app: &mut App, code: KeyCode) -> Option<Action> {
        app.handle_key(KeyEvent::new(code, KeyModifiers::NONE))
    }

    fn single() -> App {
        testing::app(100, 30)
    }

    #[test]
    fn space_pauses_and_resumes() {
        let mut app = single();
        assert_eq!(press(&mut app, KeyCode::Char(' ')), Some(Action::Pause));
        assert!(app.is_paused());
        assert_eq!(press(&mut app, KeyCode::Char(' ')), Some(Action::Resume));
        assert_eq!(app.run_state, RunState::Running);
    }

    #[test]
    fn space_does_nothing_once_the_run_is_over() {
        let mut app = single();
        app.apply(UiEvent::Finished);
        assert_eq!(press(&mut app, KeyCode::Char(' ')), None);
        assert_eq!(app.run_state, RunState::Finished);
    }

    #[test]
    fn n_steps_one_generation_only_while_paused() {
        let mut app = single();
        assert_eq!(press(&mut app, KeyCode::Char('n')), None);
        press(&mut app, KeyCode::Char(' '));
        assert_eq!(press(&mut app, KeyCode::Char('n')), Some(Action::StepOne));
        assert!(app.is_paused(), "stepping keeps the run paused");
    }

    #[test]
    fn tab_cycles_panels_and_digits_jump() {
        let mut app = single();
        let mut seen = vec![app.panel];
        for _ in 0..5 {
            press(&mut app, KeyCode::Tab);
            seen.push(app.panel);
        }
        assert_eq!(
            seen,
            [
                Panel::Fronts,
                Panel::Fuzzy,
                Panel::Progress,
                Panel::Design,
                Panel::Decide,
                Panel::Fronts
            ]
        );
        press(&mut app, KeyCode::BackTab);
        assert_eq!(app.panel, Panel::Decide);
        for (digit, panel) in ['1', '2', '3', '4', '5'].into_iter().zip(Panel::ALL) {
            press(&mut app, KeyCode::Char(digit));
            assert_eq!(app.panel, panel);
        }
    }

    #[test]
    fn x_and_y_cycle_through_every_objective_and_never_coincide() {
        let mut app = single();
        let mut x_seen = std::collections::BTreeSet::new();
        for step in 0..12 {
            let key = if step % 3 == 0 { 'y' } else { 'x' };
            press(&mut app, KeyCode::Char(key));
            assert_ne!(app.x_objective, app.y_objective, "after step {step}");
            x_seen.insert(app.x_objective);
        }
        assert_eq!(x_seen.len(), 5, "x visited {x_seen:?}");
    }

    #[test]
    fn x_cannot_move_onto_y_with_two_objectives() {
        let mut problem = testing::problem();
        problem.objectives.truncate(2);
        let mut app = App::new(problem);
        press(&mut app, KeyCode::Char('x'));
        assert_eq!((app.x_objective, app.y_objective), (0, 1));
    }

    #[test]
    fn selection_starts_on_the_chosen_design() {
        let app = single();
        let (index, _) = app.selected_member().expect("front");
        assert_eq!(Some(index), app.chosen());
        // The demo's normalised sum and the trade-off point are the same rule.
        assert_eq!(
            app.chosen(),
            app.snapshot.as_ref().and_then(|s| s.trade_off)
        );
        let without = App::new(testing::problem());
        assert_eq!(without.chosen(), None, "no snapshot, no decider");
    }

    #[test]
    fn the_decider_chooses_and_the_selection_follows_a_new_decision() {
        use crate::decision::{Decider, DecisionMethod};
        // A decider that picks the member with the smallest objective `weights` favours.
        let decider = Decider::new(|settings, front| {
            let j = (0..settings.weights.len())
                .max_by(|&a, &b| settings.weights[a].total_cmp(&settings.weights[b]))
                .unwrap_or(0);
            (0..front.len())
                .min_by(|&a, &b| front[a][j].total_cmp(&front[b][j]))
                .ok_or_else(|| "empty".to_owned())
        });
        let mut app = App::new(testing::problem()).with_decider(decider);
        app.resize(100, 30);
        app.apply(UiEvent::Snapshot(Box::new(testing::snapshot(
            testing::GENERATION,
        ))));
        let best_in = |app: &App, j: usize| {
            let front = &app.snapshot.as_ref().expect("snapshot").first_front;
            (0..front.len())
                .min_by(|&a, &b| front[a].objectives[j].total_cmp(&front[b].objectives[j]))
        };
        assert_eq!(
            app.chosen(),
            best_in(&app, 0),
            "equal weights: the first wins ties"
        );
        press(&mut app, KeyCode::Right);
        assert!(app.selection.is_some());
        press(&mut app, KeyCode::Char('m'));
        assert_eq!(app.decision.method, DecisionMethod::Asf);
        assert_eq!(
            app.selection, None,
            "a new decision selects the chosen design"
        );
        press(&mut app, KeyCode::Down);
        press(&mut app, KeyCode::Down);
        assert_eq!(app.decision_objective, 2);
        press(&mut app, KeyCode::Char('+'));
        assert_eq!(app.chosen(), best_in(&app, 2));
        assert_eq!(app.selected_member().map(|(i, _)| i), app.chosen());
        press(&mut app, KeyCode::Char('r'));
        assert_eq!(app.decision.weights, vec![0.2; 5]);
        assert_eq!(
            app.decision.method,
            DecisionMethod::Asf,
            "r keeps the method"
        );
        press(&mut app, KeyCode::Up);
        press(&mut app, KeyCode::Up);
        press(&mut app, KeyCode::Up);
        assert_eq!(app.decision_objective, 4, "up wraps around");
    }

    #[test]
    fn a_failed_decision_chooses_nothing_and_says_why() {
        let refusing = crate::decision::Decider::new(|_, _| Err("weights are all zero".into()));
        let mut app = App::new(testing::problem()).with_decider(refusing);
        app.apply(UiEvent::Snapshot(Box::new(testing::snapshot(1))));
        assert_eq!(app.chosen(), None);
        assert_eq!(app.decided, Some(Err("weights are all zero".to_owned())));
        assert_eq!(
            app.selected_position(),
            Some(0),
            "the selection falls back to the first"
        );
    }

    #[test]
    fn v_switches_to_parallel_coordinates_only_with_three_objectives_or_more() {
        let mut app = single();
        press(&mut app, KeyCode::Char('v'));
        assert_eq!(app.fronts_view, FrontsView::ParallelCoordinates);
        press(&mut app, KeyCode::Char('v'));
        assert_eq!(app.fronts_view, FrontsView::Projection);
        let mut problem = testing::problem();
        problem.objectives.truncate(2);
        let mut two = App::new(problem);
        press(&mut two, KeyCode::Char('v'));
        assert_eq!(two.fronts_view, FrontsView::Projection);
    }

    #[test]
    fn left_and_right_walk_the_front_by_x_and_clamp_at_the_ends() {
        let mut app = single();
        for _ in 0..(testing::FRONT_SIZE + 5) {
            press(&mut app, KeyCode::Left);
        }
        assert_eq!(app.selected_position(), Some(0));
        let x_of = |app: &App| {
            app.selected_member()
                .map(|(_, m)| m.objectives[app.x_objective])
        };
        let mut previous = x_of(&app).expect("selected");
        for _ in 1..testing::FRONT_SIZE {
            press(&mut app, KeyCode::Right);
            let x = x_of(&app).expect("selected");
            assert!(x >= previous, "sorted by the x objective");
            previous = x;
        }
        assert_eq!(app.selected_position(), Some(testing::FRONT_SIZE - 1));
        press(&mut app, KeyCode::Right);
        assert_eq!(app.selected_position(), Some(testing::FRONT_SIZE - 1));
    }

    #[test]
    fn changing_the_x_objective_keeps_the_selected_design() {
        let mut app = single();
        press(&mut app, KeyCode::Right);
        let before = app.selected_member().map(|(i, _)| i);
        press(&mut app, KeyCode::Char('x'));
        assert_eq!(app.selected_member().map(|(i, _)| i), before);
    }

    #[test]
    fn design_panel_requests_the_selected_response_once() {
        let mut app = single();
        let Some(Action::RequestResponse(request)) = press(&mut app, KeyCode::Char('4')) else {
            panic!("showing the Design panel requests the selected design's response");
        };
        let (index, member) = app.selected_member().expect("front");
        assert_eq!(request.front_index, index);
        assert_eq!(request.variables, member.variables);
        assert_eq!(request.road, Road::Optimisation);
        assert_eq!(request.generation, testing::GENERATION);
        assert_eq!(
            press(&mut app, KeyCode::Char('4')),
            None,
            "no duplicate request"
        );
        let moved = press(&mut app, KeyCode::Right);
        assert!(matches!(moved, Some(Action::RequestResponse(_))));
    }

    #[test]
    fn other_panels_in_single_layout_do_not_request_responses() {
        let mut app = single();
        assert_eq!(press(&mut app, KeyCode::Right), None);
        assert_eq!(press(&mut app, KeyCode::Char('2')), None);
    }

    #[test]
    fn b_toggles_the_double_bump_and_shows_the_design() {
        let mut app = single();
        let Some(Action::RequestResponse(request)) = press(&mut app, KeyCode::Char('b')) else {
            panic!("b requests the double bump response");
        };
        assert_eq!(request.road, Road::DoubleBump);
        assert_eq!(app.panel, Panel::Design);
        let Some(Action::RequestResponse(back)) = press(&mut app, KeyCode::Char('b')) else {
            panic!("b again returns to the optimisation road");
        };
        assert_eq!(back.road, Road::Optimisation);
    }

    #[test]
    fn a_response_is_shown_only_for_the_selected_design_and_road() {
        let mut app = single();
        let (_, member) = app.selected_member().expect("front");
        let response = testing::response(&member.variables, Road::Optimisation);
        app.apply(UiEvent::Response(response));
        assert!(app.selected_response().is_some());
        press(&mut app, KeyCode::Right);
        assert!(
            app.selected_response().is_none(),
            "another design is selected"
        );
        press(&mut app, KeyCode::Left);
        press(&mut app, KeyCode::Char('b'));
        assert!(app.selected_response().is_none(), "the road changed");
    }

    #[test]
    fn e_requests_an_export() {
        let mut app = single();
        assert_eq!(press(&mut app, KeyCode::Char('e')), Some(Action::Export));
        assert!(app.notice.is_some());
    }

    #[test]
    fn q_and_ctrl_c_quit_even_with_help_open() {
        let mut app = single();
        assert_eq!(press(&mut app, KeyCode::Char('q')), Some(Action::Quit));
        press(&mut app, KeyCode::Char('?'));
        let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
        assert_eq!(app.handle_key(ctrl_c), Some(Action::Quit));
        assert_eq!(
            press(&mut app, KeyCode::Char('c')),
            None,
            "plain c is not quit"
        );
    }

    #[test]
    fn help_opens_with_question_mark_closes_with_esc_and_swallows_keys() {
        let mut app = single();
        press(&mut app, KeyCode::Char('?'));
        assert!(app.help_visible);
        assert_eq!(press(&mut app, KeyCode::Char(' ')), None);
        press(&mut app, KeyCode::Tab);
        assert_eq!(app.panel, Panel::Fronts);
        assert_eq!(app.run_state, RunState::Running);
        press(&mut app, KeyCode::Esc);
        assert!(!app.help_visible);
        press(&mut app, KeyCode::Char('?'));
        press(&mut app, KeyCode::Char('?'));
        assert!(!app.help_visible);
    }

    #[test]
    fn key_releases_are_ignored() {
        let mut app = single();
        let release = KeyEvent {
            code: KeyCode::Char('q'),
            modifiers: KeyModifiers::NONE,
            kind: KeyEventKind::Release,
            state: KeyEventState::NONE,
        };
        assert_eq!(app.handle_key(release), None);
    }

    #[test]
    fn layout_follows_the_terminal_size() {
        let mut app = single();
        app.resize(79, 24);
        assert!(app.too_small());
        app.resize(80, 23);
        assert!(app.too_small());
        app.resize(80, 24);
        assert_eq!(app.layout(), ScreenLayout::Single);
        app.resize(160, 48);
        assert_eq!(app.layout(), ScreenLayout::Grid);
        assert!(app.design_visible());
    }

    #[test]
    fn histories_accumulate_per_generation_and_restart_cleanly() {
        let mut app = single();
        assert_eq!(app.history.generation.len(), testing::GENERATION + 1);
        assert_eq!(app.history.mutation_factor.len(), testing::GENERATION + 1);
        app.apply(UiEvent::Snapshot(Box::new(testing::snapshot(3))));
        assert_eq!(app.history.generation, vec![0, 1, 2, 3]);
        assert_eq!(app.history.hypervolume.len(), 4);
    }

    #[test]
    fn a_worker_hanging_up_mid_run_is_an_error_but_not_after_finishing() {
        let mut app = single();
        app.worker_disconnected();
        assert!(matches!(app.run_state, RunState::Failed(_)));
        let mut app = single();
        app.apply(UiEvent::Finished);
        app.worker_disconnected();
        assert_eq!(app.run_state, RunState::Finished);
    }

    #[test]
    fn a_smaller_front_clamps_the_selection() {
        let mut app = single();
        for _ in 0..testing::FRONT_SIZE {
            press(&mut app, KeyCode::Right);
        }
        let mut snapshot = testing::snapshot(testing::GENERATION + 1);
        snapshot.first_front.truncate(10);
        snapshot.trade_off = Some(0);
        app.apply(UiEvent::Snapshot(Box::new(snapshot)));
        assert_eq!(app.selected_position(), Some(9));
    }
}
