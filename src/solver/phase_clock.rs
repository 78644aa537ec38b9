//! Wall time spent in each phase of the step, for profiling benchmarks (`arachis bench
//! checkpoint`). Off unless switched on with [`super::Simulation::time_phases`]; when on, it
//! reads the clock a few times per step and changes nothing else.

use std::time::{Duration, Instant};

/// The phases of one step, in the order the step runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The step control's critical-step estimate (every `every` steps).
    StepCheck,
    /// The machine's rapier step and the parts' poses.
    Machine,
    /// Opening kick, drift and every sphere–boundary contact.
    Boundary,
    /// Neighbour-list rebuild, bond schedule and mesh clearance (when due).
    Neighbours,
    /// Particle–particle contacts and the bond pass (one pass of the strips).
    Contacts,
    /// Gravity, damping and the closing kick (when not deferred), energy accounting.
    Kick,
}

impl Phase {
    /// Every phase, in step order.
    pub const ALL: [Phase; 6] = [
        Phase::StepCheck,
        Phase::Machine,
        Phase::Boundary,
        Phase::Neighbours,
        Phase::Contacts,
        Phase::Kick,
    ];

    /// Short name for tables.
    pub fn name(self) -> &'static str {
        match self {
            Phase::StepCheck => "step check",
            Phase::Machine => "machine",
            Phase::Boundary => "boundary (kick, drift, walls, meshes)",
            Phase::Neighbours => "neighbour rebuild",
            Phase::Contacts => "pair contacts and bonds",
            Phase::Kick => "closing kick",
        }
    }
}

/// Accumulated wall time per phase.
#[derive(Clone, Debug)]
pub struct PhaseClock {
    mark: Instant,
    spent: [Duration; Phase::ALL.len()],
}

impl Default for PhaseClock {
    fn default() -> Self {
        PhaseClock {
            mark: Instant::now(),
            spent: [Duration::ZERO; Phase::ALL.len()],
        }
    }
}

impl PhaseClock {
    /// Starts timing from now (the next lap counts from here).
    pub fn start(&mut self) {
        self.mark = Instant::now();
    }

    /// Charges the time since the last mark to `phase`.
    pub fn lap(&mut self, phase: Phase) {
        let now = Instant::now();
        self.spent[phase as usize] += now - self.mark;
        self.mark = now;
    }

    /// Time charged to `phase` so far.
    pub fn spent(&self, phase: Phase) -> Duration {
        self.spent[phase as usize]
    }
}
