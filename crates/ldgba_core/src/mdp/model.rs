//! The probabilistic labeled MDP of SPEC §5 (paper Def. 1).

/// One probabilistic successor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Successor state.
    pub next: u32,
    /// Its probability.
    pub prob: f64,
}

/// An action enabled in a state and its successor distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// Index into [`Mdp::action_names`].
    pub action: u32,
    /// Successor distribution (sums to 1).
    pub transitions: Vec<Transition>,
}

/// A finite MDP whose states carry a distribution over label sets, resampled at every visit.
#[derive(Clone, Debug, PartialEq)]
pub struct Mdp {
    /// AP names; bit i of a label is AP i.
    pub aps: Vec<String>,
    /// One name per state.
    pub state_names: Vec<String>,
    /// The action alphabet A.
    pub action_names: Vec<String>,
    /// Per state, the enabled actions A(s) with their transitions.
    pub choices: Vec<Vec<Choice>>,
    /// Per state, the label distribution p_L(s, ·) as (label bitmask, probability).
    pub labels: Vec<Vec<(u64, f64)>>,
    /// The start state.
    pub initial: u32,
}

impl Mdp {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.choices.len()
    }

    /// Number of (state, action) pairs.
    pub fn num_choices(&self) -> usize {
        self.choices.iter().map(|c| c.len()).sum()
    }

    /// Number of stored transitions.
    pub fn num_transitions(&self) -> usize {
        self.choices
            .iter()
            .flatten()
            .map(|c| c.transitions.len())
            .sum()
    }

    /// Index of an AP name.
    pub fn ap_index(&self, name: &str) -> Option<usize> {
        self.aps.iter().position(|a| a == name)
    }
}
