//! The probabilistic labeled MDP of docs/formats.md (paper Def. 1).
//!
//! The choices, their successors and the label distributions are stored flat (offset
//! arrays, as a sparse matrix with row groups): a vector per state and per choice cost
//! 10⁷ allocations on a 1.9·10⁶-state model, and reading it spent half its time in the
//! allocator and in first-touch page faults (docs/performance.md, "A flat MDP").

use std::ops::Range;

/// One probabilistic successor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Successor state.
    pub next: u32,
    /// Its probability.
    pub prob: f64,
}

/// An action enabled in a state and its successor distribution, as builders give it.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// Index into [`Mdp::action_names`].
    pub action: u32,
    /// Successor distribution (sums to 1).
    pub transitions: Vec<Transition>,
}

/// A choice as the model stores it: its action and a view of its successors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChoiceRef<'a> {
    /// Index into [`Mdp::action_names`].
    pub action: u32,
    /// Successor distribution (sums to 1).
    pub transitions: &'a [Transition],
}

impl ChoiceRef<'_> {
    /// An owned copy.
    pub fn to_choice(&self) -> Choice {
        Choice {
            action: self.action,
            transitions: self.transitions.to_vec(),
        }
    }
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
    /// The start state.
    pub initial: u32,
    pub(crate) flat: Flat,
}

/// The flat storage: per state a range of choices, per choice a range of successors, per
/// labeled state a range of label entries.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Flat {
    /// First choice of each state, then the number of choices (`n + 1` entries).
    pub state_choice: Vec<u32>,
    /// Action of each choice.
    pub choice_action: Vec<u32>,
    /// First successor of each choice, then the number of successors.
    pub choice_trans: Vec<u32>,
    /// Every choice's successors, one after the other.
    pub trans: Vec<Transition>,
    /// First label entry of each state, then the number of entries (one more entry than the
    /// states that have a label distribution; validation checks it against the states).
    pub state_label: Vec<u32>,
    /// Every state's label distribution p_L(s, ·) as (label bitmask, probability).
    pub label: Vec<(u64, f64)>,
}

/// `offsets[i]..offsets[i + 1]` as indices (empty where out of range).
fn span(offsets: &[u32], i: usize) -> Range<usize> {
    let at = |j: usize| offsets.get(j).map_or(0, |&v| v as usize);
    at(i)..at(i + 1).max(at(i))
}

/// An offset as `u32`; the counts the flat arrays hold stay far below it (every count is
/// bounded by memory: 2³² successors are 64 GB).
pub(crate) fn offset(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

impl Flat {
    /// Storage of the nested lists.
    pub fn of(choices: Vec<Vec<Choice>>, labels: Vec<Vec<(u64, f64)>>) -> Flat {
        let mut f = Flat {
            state_choice: Vec::with_capacity(choices.len() + 1),
            state_label: Vec::with_capacity(labels.len() + 1),
            ..Flat::default()
        };
        f.state_choice.push(0);
        f.choice_trans.push(0);
        for state in choices {
            for c in state {
                f.choice_action.push(c.action);
                f.trans.extend(c.transitions);
                f.choice_trans.push(offset(f.trans.len()));
            }
            f.state_choice.push(offset(f.choice_action.len()));
        }
        f.state_label.push(0);
        for dist in labels {
            f.label.extend(dist);
            f.state_label.push(offset(f.label.len()));
        }
        f
    }

    /// Number of states with a label distribution.
    pub fn label_states(&self) -> usize {
        self.state_label.len().saturating_sub(1)
    }
}

/// The choices of one state, in order.
#[derive(Clone, Debug)]
pub struct Choices<'a> {
    flat: &'a Flat,
    range: Range<usize>,
}

impl<'a> Choices<'a> {
    fn at(&self, c: usize) -> ChoiceRef<'a> {
        let flat = self.flat;
        ChoiceRef {
            action: flat.choice_action.get(c).copied().unwrap_or(u32::MAX),
            transitions: flat
                .trans
                .get(span(&flat.choice_trans, c))
                .unwrap_or_default(),
        }
    }
}

impl<'a> Iterator for Choices<'a> {
    type Item = ChoiceRef<'a>;

    fn next(&mut self) -> Option<ChoiceRef<'a>> {
        let c = self.range.next()?;
        Some(self.at(c))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.range.size_hint()
    }

    fn nth(&mut self, n: usize) -> Option<ChoiceRef<'a>> {
        let c = self.range.nth(n)?;
        Some(self.at(c))
    }
}

impl ExactSizeIterator for Choices<'_> {}

impl DoubleEndedIterator for Choices<'_> {
    fn next_back(&mut self) -> Option<Self::Item> {
        let c = self.range.next_back()?;
        Some(self.at(c))
    }
}

impl Mdp {
    /// A model of nested lists (not validated: see [`Mdp::validate`] and [`Mdp::normalized`]).
    pub fn new(
        aps: Vec<String>,
        state_names: Vec<String>,
        action_names: Vec<String>,
        choices: Vec<Vec<Choice>>,
        labels: Vec<Vec<(u64, f64)>>,
        initial: u32,
    ) -> Mdp {
        Mdp {
            aps,
            state_names,
            action_names,
            initial,
            flat: Flat::of(choices, labels),
        }
    }

    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.flat.state_choice.len().saturating_sub(1)
    }

    /// Number of (state, action) pairs.
    pub fn num_choices(&self) -> usize {
        self.flat.choice_action.len()
    }

    /// Number of stored transitions.
    pub fn num_transitions(&self) -> usize {
        self.flat.trans.len()
    }

    /// The choices of state `s` (none for a state out of range).
    pub fn choices(&self, s: usize) -> Choices<'_> {
        Choices {
            flat: &self.flat,
            range: self.choice_range(s),
        }
    }

    /// The indices of state `s`'s choices among all choices (state by state, in order).
    pub fn choice_range(&self, s: usize) -> Range<usize> {
        span(&self.flat.state_choice, s)
    }

    /// The `k`-th choice of state `s`.
    pub fn choice_at(&self, s: usize, k: usize) -> Option<ChoiceRef<'_>> {
        self.choices(s).nth(k)
    }

    /// The label distribution of state `s` (empty for a state out of range).
    pub fn labels(&self, s: usize) -> &[(u64, f64)] {
        let f = &self.flat;
        f.label.get(span(&f.state_label, s)).unwrap_or_default()
    }

    /// Every state's choices as owned lists (for editing; [`Mdp::set_choices`] puts them back).
    pub fn choice_lists(&self) -> Vec<Vec<Choice>> {
        (0..self.num_states())
            .map(|s| self.choices(s).map(|c| c.to_choice()).collect())
            .collect()
    }

    /// Every state's label distribution as owned lists.
    pub fn label_lists(&self) -> Vec<Vec<(u64, f64)>> {
        (0..self.flat.label_states())
            .map(|s| self.labels(s).to_vec())
            .collect()
    }

    /// Replace every state's choices (the labels stay).
    pub fn set_choices(&mut self, choices: Vec<Vec<Choice>>) {
        let labels = self.label_lists();
        self.flat = Flat::of(choices, labels);
    }

    /// Replace every state's label distribution (the choices stay).
    pub fn set_labels(&mut self, labels: Vec<Vec<(u64, f64)>>) {
        let choices = self.choice_lists();
        self.flat = Flat::of(choices, labels);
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
    pub fn choice(&self, state: usize, action: &str) -> Option<ChoiceRef<'_>> {
        let a = self.action_index(action)?;
        self.choices(state)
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
