//! Validation and normalization of an [`Mdp`] (docs/formats.md): every consumer (product, learner,
//! analysis) may then rely on finite probabilities that sum to 1, indices in range, and at least
//! one action per state, without re-checking.

use rustc_hash::FxHashSet;

use super::error::{MdpError, MAX_APS, MAX_STATES, SUM_TOLERANCE};
use super::model::Mdp;

impl Mdp {
    /// Check the model; the first problem found is returned.
    ///
    /// Duplicate successors or labels and zero-probability entries are accepted here (the sum
    /// is what matters); [`Mdp::normalized`] removes them.
    pub fn validate(&self) -> Result<(), MdpError> {
        self.validate_with(false)
    }

    /// [`Mdp::validate`], but the state names are not checked when `states_distinct`.
    fn validate_with(&self, states_distinct: bool) -> Result<(), MdpError> {
        self.check_shape(states_distinct)?;
        self.check_entries()?;
        self.check_choices_and_labels()
    }

    /// The checks of [`Mdp::validate`] after the shape and the single entries.
    fn check_choices_and_labels(&self) -> Result<(), MdpError> {
        let n = self.num_states();
        let num_aps = self.aps.len();
        // Reused across states: a set per state would allocate millions of times on big grids.
        let mut actions: Vec<u32> = Vec::new();
        for (s, choices) in self.choices.iter().enumerate() {
            if choices.is_empty() {
                return Err(MdpError::NoActions {
                    state: self.state_display(s),
                });
            }
            actions.clear();
            actions.extend(choices.iter().map(|c| c.action));
            actions.sort_unstable();
            if let Some(w) = actions.windows(2).find(|w| w.first() == w.last()) {
                let action = w.first().map_or(0, |&a| a);
                return Err(MdpError::DuplicateAction {
                    state: self.state_display(s),
                    action: self.action_display(action),
                });
            }
            for c in choices {
                let Some(name) = usize::try_from(c.action)
                    .ok()
                    .and_then(|a| self.action_names.get(a))
                else {
                    return Err(MdpError::ActionOutOfRange {
                        state: self.state_display(s),
                        index: c.action,
                        num_actions: self.action_names.len(),
                    });
                };
                if let Some(t) = c
                    .transitions
                    .iter()
                    .find(|t| usize::try_from(t.next).map_or(true, |i| i >= n))
                {
                    return Err(MdpError::StateOutOfRange {
                        context: format!(
                            "a successor of state '{}', action '{name}'",
                            self.state_display(s)
                        ),
                        index: u64::from(t.next),
                        num_states: n,
                    });
                }
                let sum: f64 = c.transitions.iter().map(|t| t.prob).sum();
                if (sum - 1.0).abs() > SUM_TOLERANCE {
                    return Err(MdpError::NotNormalized {
                        state: self.state_display(s),
                        action: Some(name.clone()),
                        sum,
                    });
                }
            }
        }
        for (s, dist) in self.labels.iter().enumerate() {
            // Bits at or above `aps.len()` have no AP name; with 64 APs every bit is named.
            let unnamed = |l: u64| num_aps < 64 && l >> num_aps != 0;
            if let Some(&(label, _)) = dist.iter().find(|(l, _)| unnamed(*l)) {
                return Err(MdpError::LabelOutOfRange {
                    state: self.state_display(s),
                    label,
                    num_aps,
                });
            }
            let sum: f64 = dist.iter().map(|(_, p)| p).sum();
            if (sum - 1.0).abs() > SUM_TOLERANCE {
                return Err(MdpError::NotNormalized {
                    state: self.state_display(s),
                    action: None,
                    sum,
                });
            }
        }
        Ok(())
    }

    /// Merge duplicate successors and labels (summing their probabilities), drop
    /// zero-probability entries, sort successors by state and labels by bitmask, then validate.
    ///
    /// Choices keep their order: builders and JSON files give actions a meaningful order.
    pub fn normalized(self) -> Result<Mdp, MdpError> {
        self.normalize(false)
    }

    /// [`Mdp::normalized`] of a model whose state names its reader has already made
    /// distinct (hashing millions of names again took a fifth of reading a large file).
    pub(crate) fn normalized_distinct_states(self) -> Result<Mdp, MdpError> {
        self.normalize(true)
    }

    fn normalize(mut self, states_distinct: bool) -> Result<Mdp, MdpError> {
        // Reject NaN and out-of-range values before merging, where they would be summed away
        // or hidden inside a merged total and reported with a less useful value.
        self.check_shape(states_distinct)?;
        self.check_entries()?;
        for choice in self.choices.iter_mut().flatten() {
            merge(&mut choice.transitions, |t| t.next, |t| &mut t.prob);
        }
        for dist in &mut self.labels {
            merge(dist, |e| e.0, |e| &mut e.1);
        }
        // Merging changes neither the shape nor the names: only the entries are checked again.
        self.check_entries()?;
        self.check_choices_and_labels()?;
        Ok(self)
    }

    /// Whether [`Mdp::normalized`] would return the model unchanged: it is valid and every
    /// choice's successors and every state's labels are strictly ordered with no zero entry.
    /// Analyses share such a model instead of copying and normalizing it again.
    pub fn is_normalized(&self) -> bool {
        self.is_normalized_but_state_names() && self.state_names_distinct()
    }

    /// [`Mdp::is_normalized`] but for the distinct state names, which no product reads:
    /// the analyses check those beside building their product (hashing millions of names
    /// took 0.65 s of 0.85 s on a 1.9·10⁶-state DRN file).
    pub(crate) fn is_normalized_but_state_names(&self) -> bool {
        let successors = self
            .choices
            .iter()
            .flatten()
            .all(|c| merged(c.transitions.iter().map(|t| (u64::from(t.next), t.prob))));
        successors
            && self.labels.iter().all(|d| merged(d.iter().copied()))
            && self.validate_with(true).is_ok()
    }

    /// Whether no two states have the same name.
    pub(crate) fn state_names_distinct(&self) -> bool {
        default_names(&self.state_names) || first_duplicate(&self.state_names).is_none()
    }

    /// Map formula AP names to indices into [`Mdp::aps`] (an unknown name is an error that
    /// lists the MDP's APs, so a typo in a formula is caught before any learning starts).
    pub fn check_aps(&self, names: &[String]) -> Result<Vec<usize>, MdpError> {
        names
            .iter()
            .map(|name| {
                self.ap_index(name).ok_or_else(|| MdpError::UnknownAp {
                    name: name.clone(),
                    context: "the formula".into(),
                    aps: self.aps.clone(),
                })
            })
            .collect()
    }

    /// Sizes, lengths of the per-state vectors, the initial state and unique names (of the
    /// states only when not `states_distinct`).
    fn check_shape(&self, states_distinct: bool) -> Result<(), MdpError> {
        let n = self.num_states();
        if self.aps.len() > MAX_APS {
            return Err(MdpError::too_large(
                "number of APs",
                len_u64(self.aps.len()),
                MAX_APS,
            ));
        }
        if n > MAX_STATES {
            return Err(MdpError::too_large(
                "number of states",
                len_u64(n),
                MAX_STATES,
            ));
        }
        for (what, len) in [
            ("state_names", self.state_names.len()),
            ("labels", self.labels.len()),
        ] {
            if len != n {
                return Err(MdpError::ShapeMismatch {
                    what,
                    expected: n,
                    actual: len,
                });
            }
        }
        if usize::try_from(self.initial).map_or(true, |i| i >= n) {
            return Err(MdpError::StateOutOfRange {
                context: "the initial state".into(),
                index: u64::from(self.initial),
                num_states: n,
            });
        }
        // Default `s<i>` names are distinct by construction: no hashing of millions.
        let states = !(states_distinct || default_names(&self.state_names));
        let kinds = [
            ("AP", &self.aps, true),
            ("action", &self.action_names, true),
            ("state", &self.state_names, states),
        ];
        for (kind, names, _) in kinds.into_iter().filter(|k| k.2) {
            if let Some(dup) = first_duplicate(names) {
                return Err(MdpError::DuplicateName {
                    kind,
                    name: dup.clone(),
                });
            }
        }
        Ok(())
    }

    /// Every single probability is finite and in [0, 1].
    fn check_entries(&self) -> Result<(), MdpError> {
        let bad = |p: f64| !(0.0..=1.0).contains(&p);
        for (s, choices) in self.choices.iter().enumerate() {
            for c in choices {
                if let Some(t) = c.transitions.iter().find(|t| bad(t.prob)) {
                    return Err(MdpError::InvalidProbability {
                        state: self.state_display(s),
                        action: Some(self.action_display(c.action)),
                        prob: t.prob,
                    });
                }
            }
        }
        for (s, dist) in self.labels.iter().enumerate() {
            if let Some(&(_, prob)) = dist.iter().find(|(_, p)| bad(*p)) {
                return Err(MdpError::InvalidProbability {
                    state: self.state_display(s),
                    action: None,
                    prob,
                });
            }
        }
        Ok(())
    }
}

/// A length as `u64` (saturating, for error messages).
pub(crate) fn len_u64(n: usize) -> u64 {
    u64::try_from(n).unwrap_or(u64::MAX)
}

/// The first name that an earlier one equals.
fn first_duplicate(names: &[String]) -> Option<&String> {
    let mut seen = FxHashSet::default();
    seen.reserve(names.len());
    names.iter().find(|name| !seen.insert(name.as_str()))
}

/// Whether every name is the default `s<i>` of its index `i` (distinct without hashing: a
/// name determines its index).
fn default_names(names: &[String]) -> bool {
    names.iter().enumerate().all(|(i, n)| {
        n.strip_prefix('s')
            .filter(|d| d.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|d| d.parse::<usize>().ok())
            == Some(i)
    })
}

/// Whether `(key, probability)` entries are as [`merge`] leaves them: keys strictly
/// increasing, no zero probability.
fn merged<K: Ord>(entries: impl Iterator<Item = (K, f64)>) -> bool {
    let mut last = None;
    entries.into_iter().all(|(k, p)| {
        let ok = p != 0.0 && last.as_ref().is_none_or(|l| *l < k);
        last = Some(k);
        ok
    })
}

/// Sort by key, sum the probabilities of equal keys, drop zeros; in place, because big grids
/// have tens of millions of these small vectors.
///
/// A merged sum may exceed 1 by rounding (0.1 + 0.2 + 0.7); it is clamped so that it passes
/// the per-entry range check, which only ever needs a tolerance on the total.
fn merge<T, K: Ord>(
    entries: &mut Vec<T>,
    key: impl Fn(&T) -> K,
    prob: impl Fn(&mut T) -> &mut f64,
) {
    entries.sort_by_key(&key);
    // `dedup_by` passes (later, kept earlier) for equal neighbours.
    entries.dedup_by(|later, kept| {
        let same = key(later) == key(kept);
        if same {
            *prob(kept) += *prob(later);
        }
        same
    });
    entries.retain_mut(|e| *prob(e) != 0.0);
    for e in entries.iter_mut() {
        let p = prob(e);
        *p = p.min(1.0);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::mdp::model::{Choice, Transition};

    /// Two states, one AP `a`; state 0 moves to 1 with 0.5 under `go`; state 1 loops.
    fn small() -> Mdp {
        Mdp {
            aps: vec!["a".into()],
            state_names: vec!["s0".into(), "s1".into()],
            action_names: vec!["go".into(), "stay".into()],
            choices: vec![
                vec![Choice {
                    action: 0,
                    transitions: vec![
                        Transition { next: 1, prob: 0.5 },
                        Transition { next: 0, prob: 0.5 },
                    ],
                }],
                vec![Choice {
                    action: 1,
                    transitions: vec![Transition { next: 1, prob: 1.0 }],
                }],
            ],
            labels: vec![vec![(0, 1.0)], vec![(1, 0.25), (0, 0.75)]],
            initial: 0,
        }
    }

    #[test]
    fn valid_model_passes() {
        small().validate().unwrap();
    }

    #[test]
    fn normalized_merges_sorts_and_drops_zeros() {
        let mut m = small();
        m.choices[0][0].transitions = vec![
            Transition { next: 1, prob: 0.1 },
            Transition { next: 0, prob: 0.0 },
            Transition { next: 1, prob: 0.2 },
            Transition { next: 0, prob: 0.7 },
        ];
        m.labels[1] = vec![(1, 0.1), (0, 0.5), (1, 0.4), (0, 0.0)];
        let m = m.normalized().unwrap();
        let t = &m.choices[0][0].transitions;
        assert_eq!(t.len(), 2);
        assert_eq!((t[0].next, t[0].prob), (0, 0.7));
        assert_eq!(t[1].next, 1);
        assert!((t[1].prob - 0.3).abs() < 1e-15);
        assert_eq!(m.labels[1], vec![(0, 0.5), (1, 0.5)]);
    }

    #[test]
    fn merged_rounding_above_one_is_clamped() {
        let mut m = small();
        m.choices[0][0].transitions = vec![
            Transition { next: 0, prob: 0.1 },
            Transition { next: 0, prob: 0.2 },
            Transition { next: 0, prob: 0.7 },
        ];
        let m = m.normalized().unwrap();
        assert_eq!(
            m.choices[0][0].transitions,
            vec![Transition { next: 0, prob: 1.0 }]
        );
    }

    #[test]
    fn invalid_probability_names_state_and_action() {
        for bad in [f64::NAN, f64::INFINITY, -0.1, 1.5] {
            let mut m = small();
            m.choices[0][0].transitions[0].prob = bad;
            let e = m.clone().validate().unwrap_err();
            assert!(
                matches!(&e, MdpError::InvalidProbability { state, action: Some(a), .. }
                    if state == "s0" && a == "go"),
                "{e}"
            );
            // Compared as text: NaN != NaN.
            assert_eq!(m.normalized().unwrap_err().to_string(), e.to_string());
        }
        let mut m = small();
        m.labels[1][0].1 = -1.0;
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::InvalidProbability { action: None, .. }
        ));
    }

    #[test]
    fn sums_are_checked_after_merging() {
        let mut m = small();
        m.choices[0][0].transitions[0].prob = 0.4;
        let e = m.validate().unwrap_err();
        assert!(
            matches!(&e, MdpError::NotNormalized { state, action: Some(a), sum }
                if state == "s0" && a == "go" && (sum - 0.9).abs() < 1e-12),
            "{e}"
        );
        let mut m = small();
        m.labels[1] = vec![(1, 0.5), (1, 0.25)];
        assert!(matches!(
            m.normalized().unwrap_err(),
            MdpError::NotNormalized { action: None, sum, .. } if sum == 0.75
        ));
        let mut m = small();
        m.choices[0][0].transitions.clear();
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::NotNormalized { sum, .. } if sum == 0.0
        ));
    }

    #[test]
    fn within_tolerance_passes() {
        let mut m = small();
        m.choices[0][0].transitions[0].prob = 0.5 + 5e-10;
        m.validate().unwrap();
        m.choices[0][0].transitions[0].prob = 0.5 + 2e-9;
        assert!(m.validate().is_err());
    }

    #[test]
    fn state_without_actions() {
        let mut m = small();
        m.choices[1].clear();
        assert_eq!(
            m.validate().unwrap_err(),
            MdpError::NoActions { state: "s1".into() }
        );
    }

    #[test]
    fn indices_out_of_range() {
        let mut m = small();
        m.choices[1][0].transitions[0].next = 2;
        let e = m.validate().unwrap_err();
        assert!(
            matches!(&e, MdpError::StateOutOfRange { index: 2, num_states: 2, context }
                if context.contains("'s1'") && context.contains("'stay'")),
            "{e}"
        );
        let mut m = small();
        m.initial = 7;
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::StateOutOfRange { index: 7, .. }
        ));
        let mut m = small();
        m.choices[1][0].action = 9;
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::ActionOutOfRange {
                index: 9,
                num_actions: 2,
                ..
            }
        ));
        let mut m = small();
        m.labels[0] = vec![(2, 1.0)];
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::LabelOutOfRange {
                label: 2,
                num_aps: 1,
                ..
            }
        ));
    }

    #[test]
    fn all_64_bits_are_named_with_64_aps() {
        let mut m = small();
        m.aps = (0..64).map(|i| format!("p{i}")).collect();
        m.labels[0] = vec![(u64::MAX, 1.0)];
        m.validate().unwrap();
        m.aps.push("p64".into());
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::TooLarge {
                count: 65,
                limit: 64,
                ..
            }
        ));
    }

    #[test]
    fn duplicate_action_in_a_state() {
        let mut m = small();
        let c = m.choices[1][0].clone();
        m.choices[1].push(c);
        assert_eq!(
            m.validate().unwrap_err(),
            MdpError::DuplicateAction {
                state: "s1".into(),
                action: "stay".into()
            }
        );
    }

    #[test]
    fn duplicate_names_and_shapes() {
        let mut m = small();
        m.state_names[1] = "s0".into();
        assert_eq!(
            m.validate().unwrap_err(),
            MdpError::DuplicateName {
                kind: "state",
                name: "s0".into()
            }
        );
        let mut m = small();
        m.aps.push("a".into());
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::DuplicateName { kind: "AP", .. }
        ));
        let mut m = small();
        m.labels.pop();
        assert_eq!(
            m.validate().unwrap_err(),
            MdpError::ShapeMismatch {
                what: "labels",
                expected: 2,
                actual: 1
            }
        );
    }

    #[test]
    fn check_aps_maps_and_reports() {
        let mut m = small();
        m.aps = vec!["a".into(), "obs".into()];
        assert_eq!(
            m.check_aps(&["obs".into(), "a".into()]).unwrap(),
            vec![1, 0]
        );
        let e = m.check_aps(&["a".into(), "b1".into()]).unwrap_err();
        assert_eq!(
            e,
            MdpError::UnknownAp {
                name: "b1".into(),
                context: "the formula".into(),
                aps: vec!["a".into(), "obs".into()]
            }
        );
        assert!(e.to_string().contains("\"obs\""));
    }
}
