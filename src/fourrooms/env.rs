//! The four-rooms grid world (spec section 10; original: jeanharb/option_critic `fourrooms.py`).
//!
//! Decisions the spec leaves open, following the original unless stated:
//! - Actions are indexed 0=up, 1=down, 2=left, 3=right (the original's `directions` order).
//! - Slip: if the intended cell is free the agent moves there, then with probability
//!   `slip_probability` (1/3) it moves again to a uniformly random free 4-neighbour of the *new*
//!   cell; a move into a wall leaves the agent in place and never slips.
//! - Start states are uniform over the free cells other than the *current* goal (the original
//!   removed only cell 62 once at construction, so after a goal move it could start on the new
//!   goal; the spec says "all other free cells", which the harness reads as "other than the goal").
//! - The step cap (`max_steps`, 1000) is reported as `truncated`; it is not a terminal transition.
//! - The environment owns no RNG: every stochastic call takes `&mut impl Rng` (COMMON rules).

use rand::Rng;

use super::error::FourRoomsError;

/// The 13×13 map, `w` = wall (spec section 10).
pub const LAYOUT: [&str; GRID_SIZE] = [
    "wwwwwwwwwwwww",
    "w     w     w",
    "w     w     w",
    "w           w",
    "w     w     w",
    "w     w     w",
    "ww wwww     w",
    "w     www www",
    "w     w     w",
    "w     w     w",
    "w           w",
    "w     w     w",
    "wwwwwwwwwwwww",
];
/// Side length of the square grid.
pub const GRID_SIZE: usize = 13;
/// Number of free cells (= tabular states), numbered row-major.
pub const NUM_STATES: usize = 104;
/// Number of primitive actions (up, down, left, right).
pub const NUM_ACTIONS: usize = 4;
/// The thesis's initial goal: free cell 62 = row 7, column 9 (east hallway).
pub const DEFAULT_GOAL: usize = 62;
/// The 21 cells of the bottom-right room (hallway 88 included) the goal moves to (spec section 10).
pub const BOTTOM_RIGHT_ROOM: [usize; 21] = [68, 69, 70, 71, 72, 78, 79, 80, 81, 82, 88, 89, 90, 91, 92, 93, 99, 100, 101, 102, 103];
/// Row/column offsets of the actions 0=up, 1=down, 2=left, 3=right.
const DIRECTIONS: [(isize, isize); NUM_ACTIONS] = [(-1, 0), (1, 0), (0, -1), (0, 1)];

/// What one environment step returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// The next state s'.
    pub state: usize,
    /// Reward: 1 on entering the goal, 0 otherwise.
    pub reward: f64,
    /// True when s' is the goal (terminal transition).
    pub done: bool,
    /// True when the step cap was reached without reaching the goal.
    pub truncated: bool,
    /// True when the slip moved the agent a second time.
    pub slipped: bool,
}

/// The four-rooms environment with a movable goal.
#[derive(Debug, Clone)]
pub struct FourRooms {
    /// `state_at[r][c]` = free-cell number, `None` for walls.
    state_at: [[Option<usize>; GRID_SIZE]; GRID_SIZE],
    /// `cell_of[s]` = (row, column) of free cell s.
    cell_of: Vec<(usize, usize)>,
    /// `free_neighbours[s]` = free cells reachable by one move from s (up, down, left, right order).
    free_neighbours: Vec<Vec<usize>>,
    goal: usize,
    current: usize,
    steps: usize,
    max_steps: usize,
    slip_probability: f64,
}

impl FourRooms {
    /// Builds the map with goal [`DEFAULT_GOAL`], the given slip probability and step cap.
    pub fn new(slip_probability: f64, max_steps: usize) -> Result<Self, FourRoomsError> {
        if !(0.0..=1.0).contains(&slip_probability) {
            return Err(FourRoomsError::InvalidConfig {
                field: "slip_probability",
                value: slip_probability.to_string(),
                reason: "must be a probability in [0, 1]",
            });
        }
        if max_steps == 0 {
            return Err(FourRoomsError::InvalidConfig { field: "max_steps", value: "0".into(), reason: "must be at least 1" });
        }
        let mut state_at = [[None; GRID_SIZE]; GRID_SIZE];
        let mut cell_of = Vec::with_capacity(NUM_STATES);
        for (r, line) in LAYOUT.iter().enumerate() {
            for (c, ch) in line.chars().enumerate() {
                if ch != 'w' {
                    state_at[r][c] = Some(cell_of.len());
                    cell_of.push((r, c));
                }
            }
        }
        let free_neighbours = cell_of
            .iter()
            .map(|&(r, c)| DIRECTIONS.iter().filter_map(|&(dr, dc)| Self::offset(&state_at, r, c, dr, dc)).collect())
            .collect();
        Ok(Self { state_at, cell_of, free_neighbours, goal: DEFAULT_GOAL, current: 0, steps: 0, max_steps, slip_probability })
    }

    /// Free cell reached from (r, c) by offset (dr, dc), `None` if it is a wall.
    fn offset(state_at: &[[Option<usize>; GRID_SIZE]; GRID_SIZE], r: usize, c: usize, dr: isize, dc: isize) -> Option<usize> {
        let nr = r.checked_add_signed(dr)?;
        let nc = c.checked_add_signed(dc)?;
        *state_at.get(nr)?.get(nc)?
    }

    /// Number of free cells (104).
    pub fn num_states(&self) -> usize {
        self.cell_of.len()
    }

    /// The current goal cell.
    pub fn goal(&self) -> usize {
        self.goal
    }

    /// The agent's current cell.
    pub fn state(&self) -> usize {
        self.current
    }

    /// Steps taken in the current episode.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// (row, column) of a free cell.
    pub fn cell(&self, state: usize) -> Result<(usize, usize), FourRoomsError> {
        self.cell_of.get(state).copied().ok_or(FourRoomsError::InvalidState { state, num_states: NUM_STATES })
    }

    /// Free-cell number at (row, column), `None` for a wall or outside the grid.
    pub fn state_at(&self, row: usize, col: usize) -> Option<usize> {
        *self.state_at.get(row)?.get(col)?
    }

    /// The free 4-neighbours of a cell (the slip's destinations).
    pub fn free_neighbours(&self, state: usize) -> Result<&[usize], FourRoomsError> {
        self.free_neighbours.get(state).map(Vec::as_slice).ok_or(FourRoomsError::InvalidState { state, num_states: NUM_STATES })
    }

    /// Moves the goal (takes effect immediately; used between episodes for the transfer task).
    pub fn set_goal(&mut self, goal: usize) -> Result<(), FourRoomsError> {
        self.check_state(goal)?;
        self.goal = goal;
        Ok(())
    }

    /// Places the agent in a given cell and zeroes the step count (tests and diagnostics).
    pub fn set_state(&mut self, state: usize) -> Result<(), FourRoomsError> {
        self.check_state(state)?;
        self.current = state;
        self.steps = 0;
        Ok(())
    }

    fn check_state(&self, state: usize) -> Result<(), FourRoomsError> {
        if state < self.num_states() {
            Ok(())
        } else {
            Err(FourRoomsError::InvalidState { state, num_states: NUM_STATES })
        }
    }

    /// Starts an episode in a cell drawn uniformly from the free cells other than the goal.
    pub fn reset(&mut self, rng: &mut impl Rng) -> usize {
        let draw = rng.gen_range(0..self.num_states() - 1);
        self.current = if draw >= self.goal { draw + 1 } else { draw };
        self.steps = 0;
        self.current
    }

    /// One step with action 0=up, 1=down, 2=left, 3=right, including the slip (spec section 10).
    pub fn step(&mut self, action: usize, rng: &mut impl Rng) -> Result<StepOutcome, FourRoomsError> {
        let &(dr, dc) = DIRECTIONS.get(action).ok_or(FourRoomsError::InvalidAction { action })?;
        let (r, c) = self.cell_of[self.current];
        let mut slipped = false;
        if let Some(next) = Self::offset(&self.state_at, r, c, dr, dc) {
            self.current = next;
            if rng.gen::<f64>() < self.slip_probability {
                let around = &self.free_neighbours[next];
                self.current = around[rng.gen_range(0..around.len())];
                slipped = true;
            }
        }
        self.steps += 1;
        let done = self.current == self.goal;
        Ok(StepOutcome {
            state: self.current,
            reward: if done { 1.0 } else { 0.0 },
            done,
            truncated: !done && self.steps >= self.max_steps,
            slipped,
        })
    }
}
