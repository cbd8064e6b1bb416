//! An explicit model handed over in bulk as arrays: a sparse matrix with row groups (Storm's
//! layout, CSR with one row per choice), the choice labels as indices into a string table,
//! each label as a bit set over the states, and the state valuations as one value column per
//! variable. The Python package reads these from the binary UMB export of a model Storm has
//! built, so a large PRISM model reaches the core without a text format in between.
//!
//! The naming rules are those of [`super::build`], and the valuations name the states as the
//! DRN reader does with Storm's `//[...]` lines: `name=v` for an integer, `!name` for a false
//! Boolean, nothing for a true one, joined by ` & `. The same model read from these arrays or
//! from Storm's DRN export of it gives equal [`Mdp`]s.

use super::build::{Builder, Pos, ReadOptions};
use crate::mdp::error::{MdpError, MAX_STATES};
use crate::mdp::model::{Mdp, Transition};

const FORMAT: &str = "Storm model";

/// One state variable: its name and its value in every state.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Variable {
    /// Variable name.
    pub name: String,
    /// Boolean variable (values 0 and 1) rather than an integer one.
    pub boolean: bool,
    /// Value per state.
    pub values: Vec<i64>,
}

/// The arrays of an explicit model (see the module doc).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SparseModel {
    /// First choice of each state, and the number of choices at the end (`n + 1` entries).
    pub state_choices: Vec<u64>,
    /// First branch of each choice, and the number of branches at the end.
    pub choice_branches: Vec<u64>,
    /// Successor state of each branch.
    pub targets: Vec<u64>,
    /// Probability of each branch.
    pub probs: Vec<f64>,
    /// Per choice, an index into `action_strings` (`None`: no choice is labeled).
    pub choice_actions: Option<Vec<u32>>,
    /// Action names; the empty string is an unlabeled choice.
    pub action_strings: Vec<String>,
    /// Per label, its name and its states as a bit set (bit `s % 64` of word `s / 64`).
    pub labels: Vec<(String, Vec<u64>)>,
    /// State variables, in the order Storm prints them (empty: states are named `s<i>`).
    pub variables: Vec<Variable>,
}

/// A malformed-array error.
fn bad(message: String) -> MdpError {
    MdpError::Unsupported {
        // Read as "Storm's model not supported: ...".
        format: "Storm's",
        message,
    }
}

/// Check an offset array: `len + 1` entries, starting at 0, non-decreasing, ending at `end`.
fn check_offsets(name: &str, offsets: &[u64], len: usize, end: usize) -> Result<(), MdpError> {
    if offsets.len() != len + 1 {
        return Err(bad(format!(
            "{name} has {} entries, expected {}",
            offsets.len(),
            len + 1
        )));
    }
    if offsets.first() != Some(&0) || offsets.last().copied() != u64::try_from(end).ok() {
        return Err(bad(format!("{name} must run from 0 to {end}")));
    }
    if let Some(i) = offsets.windows(2).position(|w| w.first() > w.last()) {
        return Err(bad(format!("{name} decreases at entry {}", i + 1)));
    }
    Ok(())
}

impl SparseModel {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.state_choices.len().saturating_sub(1)
    }

    /// The shape checks: every offset array consistent, every index in range.
    fn check(&self) -> Result<(), MdpError> {
        let n = self.num_states();
        if n == 0 || n > MAX_STATES {
            return Err(bad(format!(
                "{n} states; a model has 1 to {MAX_STATES} states"
            )));
        }
        let choices = self.choice_branches.len().saturating_sub(1);
        check_offsets("state_choices", &self.state_choices, n, choices)?;
        check_offsets(
            "choice_branches",
            &self.choice_branches,
            choices,
            self.targets.len(),
        )?;
        if self.probs.len() != self.targets.len() {
            return Err(bad(format!(
                "{} probabilities for {} branches",
                self.probs.len(),
                self.targets.len()
            )));
        }
        if let Some(actions) = &self.choice_actions {
            if actions.len() != choices {
                return Err(bad(format!(
                    "{} choice labels for {choices} choices",
                    actions.len()
                )));
            }
            if let Some(a) = actions
                .iter()
                .find(|&&a| usize::try_from(a).map_or(true, |a| a >= self.action_strings.len()))
            {
                return Err(bad(format!(
                    "choice label {a} is not below the {} action names",
                    self.action_strings.len()
                )));
            }
        }
        let words = n.div_ceil(64);
        for (name, bits) in &self.labels {
            if bits.len() < words {
                return Err(bad(format!(
                    "label {name}: {} words for {n} states",
                    bits.len()
                )));
            }
        }
        if let Some(v) = self.variables.iter().find(|v| v.values.len() != n) {
            return Err(bad(format!(
                "variable {}: {} values for {n} states",
                v.name,
                v.values.len()
            )));
        }
        Ok(())
    }

    /// The name of state `s` by the DRN reader's valuation rule (see the module doc).
    fn state_name(&self, s: usize, out: &mut String) {
        use std::fmt::Write;
        out.clear();
        for v in &self.variables {
            let value = v.values.get(s).copied().unwrap_or_default();
            if v.boolean && value != 0 {
                continue;
            }
            if !out.is_empty() {
                out.push_str(" & ");
            }
            if v.boolean {
                out.push('!');
                out.push_str(&v.name);
            } else {
                let _ = write!(out, "{}={value}", v.name);
            }
        }
    }
}

/// The validated MDP of `model` (see the module doc), labels filtered by `opts`.
pub fn read_arrays(model: &SparseModel, opts: &ReadOptions) -> Result<Mdp, MdpError> {
    model.check()?;
    let n = model.num_states();
    let pos = Pos {
        format: FORMAT,
        line: 0,
    };
    let mut b = Builder::new(opts, n)?;
    let mut name = String::new();
    for s in 0..n {
        b.add_state();
        if !model.variables.is_empty() {
            model.state_name(s, &mut name);
            b.name_state(s, name.clone());
        }
        add_choices(&mut b, &pos, model, s)?;
    }
    for (label, bits) in &model.labels {
        b.declare_label(&pos, label)?;
        for (w, &word) in bits.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                let s = w * 64 + word.trailing_zeros() as usize;
                word &= word - 1;
                if s < n {
                    b.label(&pos, s, label)?;
                }
            }
        }
    }
    b.finish(FORMAT)
}

/// The index range `offsets[i]..offsets[i + 1]` (empty where out of range; `check` made
/// every offset valid).
fn span(offsets: &[u64], i: usize) -> std::ops::Range<usize> {
    let at = |j: usize| {
        offsets
            .get(j)
            .and_then(|&v| usize::try_from(v).ok())
            .unwrap_or(0)
    };
    at(i)..at(i + 1).max(at(i))
}

/// The choices of state `s` with their branches.
fn add_choices(b: &mut Builder, pos: &Pos, model: &SparseModel, s: usize) -> Result<(), MdpError> {
    for c in span(&model.state_choices, s) {
        let label = model
            .choice_actions
            .as_ref()
            .and_then(|a| a.get(c))
            .and_then(|&a| model.action_strings.get(usize::try_from(a).ok()?))
            .map(String::as_str)
            .filter(|l| !l.is_empty());
        let k = b.add_choice(pos, 0, s, label)?;
        let r = span(&model.choice_branches, c);
        let targets = model.targets.get(r.clone()).unwrap_or_default();
        let probs = model.probs.get(r).unwrap_or_default();
        let branches = targets.iter().zip(probs).map(|(&t, &prob)| Transition {
            next: u32::try_from(t).unwrap_or(u32::MAX),
            prob,
        });
        b.add_transitions(s, k, branches);
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn two_states() -> SparseModel {
        SparseModel {
            state_choices: vec![0, 2, 3],
            choice_branches: vec![0, 2, 3, 4],
            targets: vec![0, 1, 1, 1],
            probs: vec![0.5, 0.5, 1.0, 1.0],
            choice_actions: Some(vec![1, 2, 0]),
            action_strings: vec![String::new(), "go".into(), "stay".into()],
            labels: vec![("init".into(), vec![1]), ("goal".into(), vec![2])],
            variables: vec![
                Variable {
                    name: "x".into(),
                    boolean: false,
                    values: vec![0, 3],
                },
                Variable {
                    name: "b".into(),
                    boolean: true,
                    values: vec![1, 0],
                },
            ],
        }
    }

    #[test]
    fn arrays_read_as_the_same_drn() {
        let drn = "@type: MDP\n@nr_states\n2\n@model\nstate 0 init\n//[x=0\t& ]\n\
                   action go\n0 : 0.5\n1 : 0.5\naction stay\n1 : 1\nstate 1 goal\n\
                   //[x=3\t& !b]\naction __NOLABEL__\n1 : 1\n";
        let opts = ReadOptions {
            labels: None,
            declared: vec!["init".into(), "goal".into()],
        };
        let from_drn = super::super::read_drn(drn.as_bytes(), &opts).unwrap();
        let from_arrays = read_arrays(&two_states(), &opts).unwrap();
        assert_eq!(from_arrays, from_drn);
        assert_eq!(from_arrays.state_names, vec!["x=0", "x=3 & !b"]);
        assert_eq!(from_arrays.action_names, vec!["go", "stay", "c0"]);
    }

    #[test]
    fn malformed_arrays_are_errors() {
        let opts = ReadOptions::default();
        let mut m = two_states();
        m.state_choices = vec![0, 2, 1];
        assert!(read_arrays(&m, &opts).is_err());
        let mut m = two_states();
        m.targets[0] = 7;
        assert!(read_arrays(&m, &opts).is_err());
        let mut m = two_states();
        m.choice_actions = Some(vec![1, 9, 0]);
        let e = read_arrays(&m, &opts).unwrap_err().to_string();
        assert!(e.contains("choice label 9"), "{e}");
        let mut m = two_states();
        m.probs[0] = 0.2;
        assert!(read_arrays(&m, &opts).is_err());
        let mut m = two_states();
        m.labels[0].1 = vec![3];
        let e = read_arrays(&m, &opts).unwrap_err().to_string();
        assert!(e.contains("2 initial states"), "{e}");
    }
}
