//! The managed (lifecycle) mode's state machine, as rcl_lifecycle defines
//! it: the primary states unconfigured, inactive, active and finalized,
//! the transitions between them (by id or by label, as `ros2 lifecycle set`
//! sends them), the transitions each state offers, and what each does to
//! the simulation. No DDS here: `services` serves it.
//!
//! What the states mean for the simulator: its parameters are loaded and
//! checked before any DDS traffic, so configuring has nothing left to
//! fail. Unconfigured and inactive hold the simulation paused (nothing is
//! stepped or published but the state at t = 0 once at start); activating
//! runs it, deactivating pauses it where it is, cleaning up resets it to
//! t = 0, and shutting down pauses it for good (finalized: the process runs
//! on until SIGINT or SIGTERM, as a finalized rclcpp node does).

use crate::msgs::lifecycle::{State, Transition, TransitionDescription};

/// A primary state (the `lifecycle_msgs/State` ids).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primary {
    Unconfigured = 1,
    Inactive = 2,
    Active = 3,
    Finalized = 4,
}

impl Primary {
    pub const ALL: [Primary; 4] = [
        Primary::Unconfigured,
        Primary::Inactive,
        Primary::Active,
        Primary::Finalized,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Primary::Unconfigured => "unconfigured",
            Primary::Inactive => "inactive",
            Primary::Active => "active",
            Primary::Finalized => "finalized",
        }
    }

    pub fn msg(self) -> State {
        State {
            id: self as u8,
            label: self.label().into(),
        }
    }
}

/// The intermediate state a transition passes through (its id, label).
fn transition_state(t: Kind) -> State {
    let (id, label) = match t {
        Kind::Configure => (10, "configuring"),
        Kind::Cleanup => (11, "cleaningup"),
        Kind::UnconfiguredShutdown | Kind::InactiveShutdown | Kind::ActiveShutdown => {
            (12, "shuttingdown")
        }
        Kind::Activate => (13, "activating"),
        Kind::Deactivate => (14, "deactivating"),
    };
    State {
        id,
        label: label.into(),
    }
}

/// A primary transition (the `lifecycle_msgs/Transition` ids 1-7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Configure = 1,
    Cleanup = 2,
    Activate = 3,
    Deactivate = 4,
    UnconfiguredShutdown = 5,
    InactiveShutdown = 6,
    ActiveShutdown = 7,
}

impl Kind {
    const ALL: [Kind; 7] = [
        Kind::Configure,
        Kind::Cleanup,
        Kind::Activate,
        Kind::Deactivate,
        Kind::UnconfiguredShutdown,
        Kind::InactiveShutdown,
        Kind::ActiveShutdown,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Kind::Configure => "configure",
            Kind::Cleanup => "cleanup",
            Kind::Activate => "activate",
            Kind::Deactivate => "deactivate",
            Kind::UnconfiguredShutdown | Kind::InactiveShutdown | Kind::ActiveShutdown => {
                "shutdown"
            }
        }
    }

    /// From which state, to which.
    fn edge(self) -> (Primary, Primary) {
        match self {
            Kind::Configure => (Primary::Unconfigured, Primary::Inactive),
            Kind::Cleanup => (Primary::Inactive, Primary::Unconfigured),
            Kind::Activate => (Primary::Inactive, Primary::Active),
            Kind::Deactivate => (Primary::Active, Primary::Inactive),
            Kind::UnconfiguredShutdown => (Primary::Unconfigured, Primary::Finalized),
            Kind::InactiveShutdown => (Primary::Inactive, Primary::Finalized),
            Kind::ActiveShutdown => (Primary::Active, Primary::Finalized),
        }
    }

    /// Its on_*_success transition, from the intermediate state to the
    /// goal (rcl's second event).
    fn success(self) -> Transition {
        let (id, label) = match self {
            Kind::Configure => (10, "on_configure_success"),
            Kind::Cleanup => (20, "on_cleanup_success"),
            Kind::Activate => (30, "on_activate_success"),
            Kind::Deactivate => (40, "on_deactivate_success"),
            _ => (50, "on_shutdown_success"),
        };
        Transition {
            id,
            label: label.into(),
        }
    }

    /// Its two edges as rcl has them: the transition from its start state
    /// into its intermediate state, then its success on to the goal.
    fn edges(self) -> [TransitionDescription; 2] {
        let (from, to) = self.edge();
        [
            TransitionDescription {
                transition: self.msg(),
                start_state: from.msg(),
                goal_state: transition_state(self),
            },
            TransitionDescription {
                transition: self.success(),
                start_state: transition_state(self),
                goal_state: to.msg(),
            },
        ]
    }

    fn msg(self) -> Transition {
        Transition {
            id: self as u8,
            label: self.label().into(),
        }
    }
}

/// What a transition does to the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Nothing (configure: the parameters were checked at start).
    None,
    /// Run the simulation (activate).
    Run,
    /// Pause it where it is (deactivate, shutdown from active).
    Pause,
    /// Back to t = 0, paused (cleanup).
    Reset,
}

/// The lifecycle of one managed node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lifecycle {
    state: Primary,
}

impl Default for Lifecycle {
    fn default() -> Self {
        Lifecycle {
            state: Primary::Unconfigured,
        }
    }
}

impl Lifecycle {
    pub fn state(&self) -> Primary {
        self.state
    }

    /// The transitions the current state offers.
    pub fn available(&self) -> Vec<Kind> {
        Kind::ALL
            .into_iter()
            .filter(|k| k.edge().0 == self.state)
            .collect()
    }

    /// The transition a request names: by id, or by label when the id is 0
    /// (TRANSITION_CREATE, which no request can ask for), as rclcpp
    /// resolves `ros2 lifecycle set NODE LABEL`. It must start from the
    /// current state.
    pub fn resolve(&self, id: u8, label: &str) -> Result<Kind, String> {
        let offered = self.available();
        let found = if id == 0 {
            offered.iter().copied().find(|k| k.label() == label)
        } else {
            offered.iter().copied().find(|k| *k as u8 == id)
        };
        found.ok_or_else(|| {
            let asked = if id == 0 {
                format!("label `{label}`")
            } else {
                format!("id {id}")
            };
            format!(
                "transition {asked} is not available in state {}: allowed are {}",
                self.state.label(),
                offered
                    .iter()
                    .map(|k| format!("{} ({})", k.label(), *k as u8))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
    }

    /// Takes a transition (one that [`resolve`](Self::resolve) returned)
    /// and returns what it does to the simulation.
    pub fn take(&mut self, k: Kind) -> Effect {
        self.state = k.edge().1;
        match k {
            Kind::Configure | Kind::UnconfiguredShutdown | Kind::InactiveShutdown => Effect::None,
            Kind::Activate => Effect::Run,
            Kind::Deactivate | Kind::ActiveShutdown => Effect::Pause,
            Kind::Cleanup => Effect::Reset,
        }
    }

    /// The descriptions of the transitions the current state offers, as
    /// rcl gives them: from the state to the transition's intermediate
    /// state.
    pub fn available_descriptions(&self) -> Vec<TransitionDescription> {
        self.available()
            .into_iter()
            .map(|k| {
                let [into, _] = k.edges();
                into
            })
            .collect()
    }

    /// Every transition of the machine: each primary one into its
    /// intermediate state, and each intermediate state's success into the
    /// goal state.
    pub fn graph() -> Vec<TransitionDescription> {
        Kind::ALL.into_iter().flat_map(Kind::edges).collect()
    }

    /// The two events rcl publishes for a transition (from the state it
    /// starts in): into the intermediate state, then on to the goal.
    pub fn events(k: Kind) -> [TransitionDescription; 2] {
        k.edges()
    }

    /// Every state, primary and intermediate.
    pub fn all_states() -> Vec<State> {
        let mut out: Vec<State> = Primary::ALL.iter().map(|p| p.msg()).collect();
        for k in [
            Kind::Configure,
            Kind::Cleanup,
            Kind::UnconfiguredShutdown,
            Kind::Activate,
            Kind::Deactivate,
        ] {
            out.push(transition_state(k));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_machine_walks_as_rcl_lifecycle_does() {
        let mut l = Lifecycle::default();
        assert_eq!(l.state(), Primary::Unconfigured);
        assert_eq!(l.available(), [Kind::Configure, Kind::UnconfiguredShutdown]);
        // Activate is not offered before configure; the error lists what is.
        let e = l.resolve(3, "").unwrap_err();
        assert!(
            e.contains("unconfigured") && e.contains("configure (1)"),
            "{e}"
        );
        let k = l.resolve(0, "configure").unwrap();
        assert_eq!(l.take(k), Effect::None);
        assert_eq!(l.state(), Primary::Inactive);
        assert_eq!(l.take(l.resolve(0, "activate").unwrap()), Effect::Run);
        assert_eq!(l.take(l.resolve(4, "").unwrap()), Effect::Pause);
        assert_eq!(l.take(l.resolve(0, "cleanup").unwrap()), Effect::Reset);
        assert_eq!(l.state(), Primary::Unconfigured);
        // `shutdown` is the label of three transitions: the one of the
        // current state is taken.
        l.take(l.resolve(1, "").unwrap());
        l.take(l.resolve(3, "").unwrap());
        let k = l.resolve(0, "shutdown").unwrap();
        assert_eq!(k, Kind::ActiveShutdown);
        assert_eq!(l.take(k), Effect::Pause);
        assert_eq!(l.state(), Primary::Finalized);
        assert!(l.available().is_empty());
    }

    #[test]
    fn the_graph_has_every_transition_and_its_success() {
        let g = Lifecycle::graph();
        assert_eq!(g.len(), 14);
        for d in &g {
            // Each edge joins a primary state and an intermediate one.
            assert!((d.start_state.id < 10) != (d.goal_state.id < 10), "{d:?}");
        }
        let [a, b] = Lifecycle::events(Kind::Activate);
        assert_eq!(
            (
                a.start_state.id,
                a.goal_state.id,
                b.start_state.id,
                b.goal_state.id
            ),
            (2, 13, 13, 3)
        );
        assert_eq!(b.transition.id, 30);
    }
}
