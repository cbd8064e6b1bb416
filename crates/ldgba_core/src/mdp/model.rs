//! The probabilistic labeled MDP of docs/formats.md (paper Def. 1).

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

    /// Index of a state name.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.state_names.iter().position(|n| n == name)
    }

    /// Index of an action name in [`Mdp::action_names`].
    pub fn action_index(&self, name: &str) -> Option<usize> {
        self.action_names.iter().position(|n| n == name)
    }

    /// The choice of action `action` (a name) in state `state`, if enabled.
    pub fn choice(&self, state: usize, action: &str) -> Option<&Choice> {
        let a = self.action_index(action)?;
        self.choices
            .get(state)?
            .iter()
            .find(|c| usize::try_from(c.action).is_ok_and(|i| i == a))
    }

    /// Name of state `s` for messages; `#s` if the model has no name for it.
    pub fn state_display(&self, s: usize) -> String {
        self.state_names
            .get(s)
            .cloned()
            .unwrap_or_else(|| format!("#{s}"))
    }

    /// Name of action index `a` for messages; `#a` if the model has no name for it.
    pub fn action_display(&self, a: u32) -> String {
        usize::try_from(a)
            .ok()
            .and_then(|i| self.action_names.get(i))
            .cloned()
            .unwrap_or_else(|| format!("#{a}"))
    }
}
