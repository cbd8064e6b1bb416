//! Conversion of any ω-automaton (any Emerson–Lei acceptance, nondeterministic, ε-jumps,
//! several start states) into an equivalent limit-deterministic generalized Büchi automaton
//! with one start state, the form the products need.
//!
//! * Already limit-deterministic generalized Büchi ([`is_limit_deterministic`]) with one
//!   start state and no letter nondeterminism (ε-jumps its only choices, see
//!   [`is_product_ready`]): kept, its sets renumbered to `0..k` if some are unused.
//! * Otherwise ε-jumps are folded, start states merged, the acceptance put in DNF, and the
//!   accepting part D computed (components an accepting run can end in, closed under
//!   successors). The initial part of the result is the subset construction of the input
//!   (`subset.rs`: deterministic, so that every choice is a jump that can wait). D
//!   deterministic (deterministic and limit-deterministic inputs of any acceptance): the copy
//!   construction of `copy.rs`. D nondeterministic: the breakpoint construction of
//!   `breakpoint.rs`. The result is what Seminator calls cut-deterministic.
//! * Sets that mark no edge are resolved first (`Fin` holds, `Inf` fails): an input that is
//!   then generalized Büchi and limit-deterministic is kept without copies.
//! * The result is trimmed (`trim.rs`): unreachable states and states without an accepting
//!   future are dropped; then bisimilar states are merged (`bisim.rs`).
//!
//! Work is bounded: more than `max_states` states, more than
//! [`crate::translate::work_budget`]`(max_states)` subset steps, a DNF of more than
//! [`MAX_DISJUNCTS`] disjuncts or subset states whose edges mention more than
//! [`MAX_SUPPORT`] APs end in an error.

mod bisim;
mod breakpoint;
mod copy;
mod prepare;
mod subset;
mod trim;

use std::borrow::Cow;

use super::model::{AccCond, Automaton, State};
use super::structure::is_limit_deterministic;

pub use breakpoint::MAX_SUPPORT;
pub use prepare::MAX_DISJUNCTS;

/// Why an automaton could not be converted.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ConvertError {
    /// The conversion needed more states (or work) than allowed.
    #[error(
        "state limit of {limit} exceeded while converting the automaton to an LDGBA: give a \
         deterministic or limit-deterministic automaton (e.g. from Spot's `autfilt -D` or \
         `ltl2tgba -D`), or the LTL formula itself"
    )]
    StateLimit {
        /// The configured cap.
        limit: usize,
    },
    /// The acceptance condition's disjunctive normal form is too large.
    #[error(
        "the acceptance condition has more than {limit} disjuncts in disjunctive normal form \
         (a Streett condition of n pairs has 2^n): give an automaton with a parity or Rabin \
         condition (e.g. from Spot's `autfilt --parity`), or the LTL formula"
    )]
    AcceptanceTooLarge {
        /// Most disjuncts supported.
        limit: usize,
    },
    /// A subset state's edges mention too many APs for the breakpoint construction.
    #[error(
        "the breakpoint construction enumerates letters of at most {limit} APs per state, \
         got {count}"
    )]
    TooManyLetters {
        /// APs mentioned.
        count: u32,
        /// The supported maximum.
        limit: u32,
    },
    /// State or set numbers out of range.
    #[error("malformed automaton: {0}")]
    Malformed(String),
}

/// A deliberate fault in the constructions, for mutation testing only.
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mutation {
    /// The correct constructions.
    None,
    /// Copy construction: keep the edges that carry a Fin set of the disjunct.
    KeepFinEdges,
    /// Copy construction: do not mark the edges of a copy with its unused sets.
    SkipPadding,
    /// Breakpoint construction: a breakpoint as soon as `Q'` is non-empty.
    EarlyBreakpoint,
    /// Breakpoint construction: `Q'` is not reset after a breakpoint.
    NoReset,
}

impl Automaton {
    /// An equivalent limit-deterministic generalized Büchi automaton with one start state
    /// (see [`self`](crate::automaton::convert) for the constructions).
    pub fn to_ldgba(&self, max_states: usize) -> Result<Automaton, ConvertError> {
        convert(self, max_states, Mutation::None)
    }
}

/// Whether the automaton is what the products take as is: limit-deterministic, generalized
/// Büchi over exactly the sets `0..num_sets`, one start state, and deterministic on letters
/// outside the deterministic part too, so that ε-jumps are its only choices.
///
/// The last condition is not part of limit-determinism, but a product needs it: it resolves
/// nondeterminism without seeing the future, and a nondeterministic letter edge into the
/// deterministic part can force a choice before the information it needs exists (see
/// `subset.rs`); an ε-jump can always wait.
pub fn is_product_ready(aut: &Automaton) -> bool {
    aut.initial.len() == 1
        && aut.acceptance.as_generalized_buchi() == Some((0..aut.num_sets).collect())
        && is_limit_deterministic(aut)
        && letter_deterministic(aut)
}

/// Whether no state has two letter edges sharing a letter (ε-jumps aside).
fn letter_deterministic(aut: &Automaton) -> bool {
    aut.states.iter().all(|s| {
        s.edges.iter().enumerate().all(|(i, a)| {
            s.edges[i + 1..]
                .iter()
                .all(|b| !prepare::overlap(&a.guard, &b.guard))
        })
    })
}

/// The automaton a product should be built on: the input itself when
/// [`is_product_ready`], else its [`Automaton::to_ldgba`] conversion.
pub fn for_product(aut: &Automaton, max_states: usize) -> Result<Cow<'_, Automaton>, ConvertError> {
    if is_product_ready(aut) {
        Ok(Cow::Borrowed(aut))
    } else {
        aut.to_ldgba(max_states).map(Cow::Owned)
    }
}

/// [`Automaton::to_ldgba`] with a possible fault injected (mutation tests).
#[doc(hidden)]
pub fn convert(
    aut: &Automaton,
    max_states: usize,
    mutation: Mutation,
) -> Result<Automaton, ConvertError> {
    validate(aut)?;
    if let Some(kept) = keep_ldgba(aut) {
        return Ok(kept);
    }
    let budget = crate::translate::work_budget(max_states);
    let e = prepare::epsilon_free_single_start(aut, budget, max_states)?;
    let dnf = prepare::restrict_to_used(prepare::small_dnf(&e.acceptance)?, &e);
    if let [(0, inf)] = dnf[..] {
        // Generalized Büchi once the unused sets are gone: no copy is needed when that
        // form is limit-deterministic (e.g. a DRA whose Fin sets mark no edge).
        if let Some(kept) = keep_ldgba(&as_generalized_buchi(&e, inf)) {
            return Ok(finish(kept));
        }
    }
    let n = e.states.len();
    let in_acc = prepare::accepting_part(&e, &dnf);
    let det = (0..n).all(|q| !in_acc[q] || prepare::deterministic_state(&e.states[q]));
    if dnf.is_empty() {
        return Ok(finish(empty(&e)));
    }
    let part = subset::build(&e, max_states, budget)?;
    let built = if det {
        let size = part.members.len() + dnf.len() * in_acc.iter().filter(|&&b| b).count();
        if size > max_states {
            return Err(ConvertError::StateLimit { limit: max_states });
        }
        copy::build(&e, &dnf, &in_acc, &part, mutation)
    } else {
        breakpoint::build(&e, &dnf, &in_acc, &part, max_states, mutation)?
    };
    Ok(finish(built))
}

/// Trim, merge bisimilar states, trim again (renumbering), name the acceptance.
fn finish(built: Automaton) -> Automaton {
    let mut out = trim::trim(&bisim::merge_bisimilar(&trim::trim(&built)));
    out.acc_name = Some(match out.num_sets {
        0 => "all".to_string(),
        1 => "Buchi".to_string(),
        k => format!("generalized-Buchi {k}"),
    });
    out
}

/// The automaton with acceptance `⋀_{s ∈ inf} Inf(s)`, its sets renumbered `0..|inf|`;
/// for `inf = ∅` (every run accepting) one set on every edge.
fn as_generalized_buchi(aut: &Automaton, inf: u64) -> Automaton {
    let order: Vec<u32> = (0..64).filter(|s| inf >> s & 1 == 1).collect();
    let mut out = aut.clone();
    for st in &mut out.states {
        for e in &mut st.edges {
            e.marks = order
                .iter()
                .enumerate()
                .fold(u64::from(order.is_empty()), |m, (j, &s)| {
                    m | (e.marks >> s & 1) << j
                });
        }
    }
    out.num_sets = order.len().max(1) as u32;
    out.acceptance = AccCond::generalized_buchi(out.num_sets);
    out
}

/// Indices in range: states, start states, marks (marks above `num_sets` are ignored by
/// every consumer, so only the first two matter).
fn validate(aut: &Automaton) -> Result<(), ConvertError> {
    let n = aut.states.len() as u32;
    if let Some(q) = aut.initial.iter().find(|&&q| q >= n) {
        return Err(ConvertError::Malformed(format!("start state {q} of {n}")));
    }
    for (q, s) in aut.states.iter().enumerate() {
        let bad = s
            .edges
            .iter()
            .map(|e| e.target)
            .chain(s.epsilon.iter().copied());
        if let Some(t) = bad.into_iter().find(|&t| t >= n) {
            return Err(ConvertError::Malformed(format!(
                "state {q} has an edge to {t} of {n}"
            )));
        }
    }
    if aut.num_sets > 64 {
        return Err(ConvertError::Malformed(format!("{} sets", aut.num_sets)));
    }
    Ok(())
}

/// The input when already limit-deterministic generalized Büchi with one start state and
/// letter-deterministic (see [`is_product_ready`]), its sets renumbered in order of use.
/// Otherwise `None`: the general path then builds a deterministic initial part.
fn keep_ldgba(aut: &Automaton) -> Option<Automaton> {
    let sets = aut.acceptance.as_generalized_buchi()?;
    if aut.initial.len() != 1 || !is_limit_deterministic(aut) || !letter_deterministic(aut) {
        return None;
    }
    let mut out = aut.clone();
    if sets != (0..aut.num_sets).collect::<Vec<_>>() {
        for st in &mut out.states {
            for e in &mut st.edges {
                e.marks = sets
                    .iter()
                    .enumerate()
                    .fold(0, |m, (j, &s)| m | (e.marks >> s & 1) << j);
            }
        }
        out.num_sets = sets.len() as u32;
        out.acceptance = AccCond::generalized_buchi(out.num_sets);
    }
    Some(out)
}

/// The empty language: one start state without edges, one set.
fn empty(aut: &Automaton) -> Automaton {
    let mut out = Automaton::new(aut.aps.clone(), 1);
    out.name = aut.name.clone();
    out.states.push(State::default());
    out.initial = vec![0];
    out
}
