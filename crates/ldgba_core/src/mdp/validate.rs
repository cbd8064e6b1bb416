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
        for s in 0..n {
            let choices = self.choices(s);
            if choices.len() == 0 {
                return Err(MdpError::NoActions {
                    state: self.state_display(s),
                });
            }
            actions.clear();
            actions.extend(choices.clone().map(|c| c.action));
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
        for s in 0..self.flat.label_states() {
            let dist = self.labels(s);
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
        let f = &mut self.flat;
        merge_segments(
            &mut f.trans,
            &mut f.choice_trans,
            |t| t.next,
            |t| &mut t.prob,
        );
        merge_segments(&mut f.label, &mut f.state_label, |e| e.0, |e| &mut e.1);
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
        let f = &self.flat;
        let successors = (0..self.num_choices()).all(|c| {
            let t = f.trans.get(seg(&f.choice_trans, c)).unwrap_or_default();
            merged(t.iter().map(|t| (u64::from(t.next), t.prob)))
        });
        successors
            && (0..f.label_states()).all(|s| merged(self.labels(s).iter().copied()))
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
            ("labels", self.flat.label_states()),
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
        for s in 0..self.num_states() {
            for c in self.choices(s) {
                if let Some(t) = c.transitions.iter().find(|t| bad(t.prob)) {
                    return Err(MdpError::InvalidProbability {
                        state: self.state_display(s),
                        action: Some(self.action_display(c.action)),
                        prob: t.prob,
                    });
                }
            }
        }
        for s in 0..self.flat.label_states() {
            if let Some(&(_, prob)) = self.labels(s).iter().find(|(_, p)| bad(*p)) {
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

/// Whether `(key, probability)` entries are as [`merge_segments`] leaves them: keys strictly
/// increasing, no zero probability.
fn merged<K: Ord>(entries: impl Iterator<Item = (K, f64)>) -> bool {
    let mut last = None;
    entries.into_iter().all(|(k, p)| {
        let ok = p != 0.0 && last.as_ref().is_none_or(|l| *l < k);
        last = Some(k);
        ok
    })
}

/// `offsets[i]..offsets[i + 1]` as indices.
fn seg(offsets: &[u32], i: usize) -> std::ops::Range<usize> {
    let at = |j: usize| offsets.get(j).map_or(0, |&v| v as usize);
    at(i)..at(i + 1).max(at(i))
}

/// Per segment `offsets[i]..offsets[i + 1]` of `entries`: sort by key, sum the
/// probabilities of equal keys, drop zeros; in place, moving each merged segment down to
/// where the previous one ends and updating the offsets.
///
/// A merged sum may exceed 1 by rounding (0.1 + 0.2 + 0.7); it is clamped so that it passes
/// the per-entry range check, which only ever needs a tolerance on the total.
fn merge_segments<T: Copy, K: Ord>(
    entries: &mut Vec<T>,
    offsets: &mut [u32],
    key: impl Fn(&T) -> K,
    prob: impl Fn(&mut T) -> &mut f64,
) {
    let mut out = 0usize;
    let mut start = offsets.first().map_or(0, |&v| v as usize);
    for i in 1..offsets.len() {
        let end = offsets.get(i).map_or(start, |&v| (v as usize).max(start));
        let Some(segment) = entries.get_mut(start..end) else {
            break;
        };
        segment.sort_by_key(&key);
        let first = out;
        for j in start..end {
            let Some(mut e) = entries.get(j).copied() else {
                break;
            };
            let merge_into = out > first
                && entries
                    .get(out - 1)
                    .is_some_and(|last| key(last) == key(&e));
            if merge_into {
                if let Some(last) = entries.get_mut(out - 1) {
                    let add = *prob(&mut e);
                    *prob(last) += add;
                }
            } else if let Some(slot) = entries.get_mut(out) {
                *slot = e;
                out += 1;
            }
        }
        // Zeros (also sums of zeros) go; every sum is clamped to 1.
        let mut kept = first;
        for j in first..out {
            let Some(mut e) = entries.get(j).copied() else {
                break;
            };
            if *prob(&mut e) != 0.0 {
                let p = prob(&mut e);
                *p = p.min(1.0);
                if let Some(slot) = entries.get_mut(kept) {
                    *slot = e;
                }
                kept += 1;
            }
        }
        out = kept;
        if let Some(o) = offsets.get_mut(i) {
            *o = super::model::offset(out);
        }
        start = end;
    }
    entries.truncate(out);
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::mdp::model::{Choice, Transition};

    /// Two states, one AP `a`; state 0 moves to 1 with 0.5 under `go`; state 1 loops.
    fn small() -> Mdp {
        Mdp::new(
            vec!["a".into()],
            vec!["s0".into(), "s1".into()],
            vec!["go".into(), "stay".into()],
            vec![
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
            vec![vec![(0, 1.0)], vec![(1, 0.25), (0, 0.75)]],
            0,
        )
    }

    /// `m` with its choices and labels edited as lists.
    fn edit(m: &Mdp, f: impl FnOnce(&mut Vec<Vec<Choice>>, &mut Vec<Vec<(u64, f64)>>)) -> Mdp {
        let (mut c, mut l) = (m.choice_lists(), m.label_lists());
        f(&mut c, &mut l);
        let mut out = m.clone();
        out.flat = super::super::model::Flat::of(c, l);
        out
    }

    /// `small()` with the transitions of state 0's choice replaced.
    fn with_t0(t: Vec<Transition>) -> Mdp {
        edit(&small(), |c, _| c[0][0].transitions = t)
    }

    /// The merge of one list by the rule of [`Mdp::normalized`], written plainly.
    fn merged_list<K: Ord + Copy>(mut v: Vec<(K, f64)>) -> Vec<(K, f64)> {
        v.sort_by_key(|e| e.0);
        let mut out: Vec<(K, f64)> = Vec::new();
        for (k, p) in v {
            match out.last_mut() {
                Some(last) if last.0 == k => last.1 += p,
                _ => out.push((k, p)),
            }
        }
        out.retain(|e| e.1 != 0.0);
        out.into_iter().map(|(k, p)| (k, p.min(1.0))).collect()
    }

    proptest::proptest! {
        /// The flat, in-place merge gives every list what merging it alone gives.
        #[test]
        fn flat_merge_equals_the_merge_of_each_list(
            raw in proptest::collection::vec(
                (
                    proptest::collection::vec(
                        proptest::collection::vec((0u32..4, 0usize..4), 0..5),
                        1..4,
                    ),
                    proptest::collection::vec((0u64..3, 0usize..4), 0..4),
                ),
                1..6,
            )
        ) {
            // Probabilities from a small set, zeros included, so that duplicates and zeros
            // are common; the sums need not be 1 (only the merge is compared).
            let p = |i: usize| [0.0, 0.25, 0.5, 1.0][i];
            let n = raw.len() as u32;
            let choices: Vec<Vec<Choice>> = raw
                .iter()
                .map(|(cs, _)| {
                    cs.iter()
                        .enumerate()
                        .map(|(a, ts)| Choice {
                            action: a as u32,
                            transitions: ts
                                .iter()
                                .map(|&(t, i)| Transition { next: t % n, prob: p(i) })
                                .collect(),
                        })
                        .collect()
                })
                .collect();
            let labels: Vec<Vec<(u64, f64)>> = raw
                .iter()
                .map(|(_, ls)| ls.iter().map(|&(l, i)| (l, p(i))).collect())
                .collect();
            let names = (0..n).map(|i| format!("s{i}")).collect();
            let m = Mdp::new(vec!["a".into(), "b".into()], names, (0..3).map(|i| format!("a{i}")).collect(), choices.clone(), labels.clone(), 0);
            let mut flat = m.clone();
            let f = &mut flat.flat;
            merge_segments(&mut f.trans, &mut f.choice_trans, |t| t.next, |t| &mut t.prob);
            merge_segments(&mut f.label, &mut f.state_label, |e| e.0, |e| &mut e.1);
            let want_choices: Vec<Vec<Choice>> = choices
                .into_iter()
                .map(|cs| {
                    cs.into_iter()
                        .map(|c| {
                            let pairs = c.transitions.iter().map(|t| (t.next, t.prob)).collect();
                            Choice {
                                action: c.action,
                                transitions: merged_list(pairs)
                                    .into_iter()
                                    .map(|(next, prob)| Transition { next, prob })
                                    .collect(),
                            }
                        })
                        .collect()
                })
                .collect();
            let want_labels: Vec<Vec<(u64, f64)>> = labels.into_iter().map(merged_list).collect();
            proptest::prop_assert_eq!(flat.choice_lists(), want_choices);
            proptest::prop_assert_eq!(flat.label_lists(), want_labels);
            proptest::prop_assert!(flat.is_normalized_but_state_names() || flat.validate().is_err());
        }
    }

    #[test]
    fn valid_model_passes() {
        small().validate().unwrap();
    }

    #[test]
    fn normalized_merges_sorts_and_drops_zeros() {
        let m = with_t0(vec![
            Transition { next: 1, prob: 0.1 },
            Transition { next: 0, prob: 0.0 },
            Transition { next: 1, prob: 0.2 },
            Transition { next: 0, prob: 0.7 },
        ]);
        let m = edit(&m, |_, l| {
            l[1] = vec![(1, 0.1), (0, 0.5), (1, 0.4), (0, 0.0)]
        });
        let m = m.normalized().unwrap();
        let t = m.choice_at(0, 0).unwrap().transitions;
        assert_eq!(t.len(), 2);
        assert_eq!((t[0].next, t[0].prob), (0, 0.7));
        assert_eq!(t[1].next, 1);
        assert!((t[1].prob - 0.3).abs() < 1e-15);
        assert_eq!(m.labels(1), [(0, 0.5), (1, 0.5)]);
        assert_eq!(m.labels(0), [(0, 1.0)]);
        assert_eq!(m.choice_at(1, 0).unwrap().transitions.len(), 1);
        assert!(m.is_normalized());
    }

    #[test]
    fn merged_rounding_above_one_is_clamped() {
        let m = with_t0(vec![
            Transition { next: 0, prob: 0.1 },
            Transition { next: 0, prob: 0.2 },
            Transition { next: 0, prob: 0.7 },
        ]);
        let m = m.normalized().unwrap();
        assert_eq!(
            m.choice_at(0, 0).unwrap().transitions,
            [Transition { next: 0, prob: 1.0 }]
        );
    }

    #[test]
    fn invalid_probability_names_state_and_action() {
        for bad in [f64::NAN, f64::INFINITY, -0.1, 1.5] {
            let m = edit(&small(), |c, _| c[0][0].transitions[0].prob = bad);
            let e = m.clone().validate().unwrap_err();
            assert!(
                matches!(&e, MdpError::InvalidProbability { state, action: Some(a), .. }
                    if state == "s0" && a == "go"),
                "{e}"
            );
            // Compared as text: NaN != NaN.
            assert_eq!(m.normalized().unwrap_err().to_string(), e.to_string());
        }
        let m = edit(&small(), |_, l| l[1][0].1 = -1.0);
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::InvalidProbability { action: None, .. }
        ));
    }

    #[test]
    fn sums_are_checked_after_merging() {
        let m = edit(&small(), |c, _| c[0][0].transitions[0].prob = 0.4);
        let e = m.validate().unwrap_err();
        assert!(
            matches!(&e, MdpError::NotNormalized { state, action: Some(a), sum }
                if state == "s0" && a == "go" && (sum - 0.9).abs() < 1e-12),
            "{e}"
        );
        let m = edit(&small(), |_, l| l[1] = vec![(1, 0.5), (1, 0.25)]);
        assert!(matches!(
            m.normalized().unwrap_err(),
            MdpError::NotNormalized { action: None, sum, .. } if sum == 0.75
        ));
        let m = with_t0(Vec::new());
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::NotNormalized { sum, .. } if sum == 0.0
        ));
    }

    #[test]
    fn within_tolerance_passes() {
        let m = edit(&small(), |c, _| c[0][0].transitions[0].prob = 0.5 + 5e-10);
        m.validate().unwrap();
        let m = edit(&small(), |c, _| c[0][0].transitions[0].prob = 0.5 + 2e-9);
        assert!(m.validate().is_err());
    }

    #[test]
    fn state_without_actions() {
        let m = edit(&small(), |c, _| c[1].clear());
        assert_eq!(
            m.validate().unwrap_err(),
            MdpError::NoActions { state: "s1".into() }
        );
    }

    #[test]
    fn indices_out_of_range() {
        let m = edit(&small(), |c, _| c[1][0].transitions[0].next = 2);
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
        let m = edit(&small(), |c, _| c[1][0].action = 9);
        assert!(matches!(
            m.validate().unwrap_err(),
            MdpError::ActionOutOfRange {
                index: 9,
                num_actions: 2,
                ..
            }
        ));
        let m = edit(&small(), |_, l| l[0] = vec![(2, 1.0)]);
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
        let mut m = edit(&small(), |_, l| l[0] = vec![(u64::MAX, 1.0)]);
        m.aps = (0..64).map(|i| format!("p{i}")).collect();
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
        let m = edit(&small(), |c, _| {
            let dup = c[1][0].clone();
            c[1].push(dup);
        });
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
        let m = edit(&small(), |_, l| {
            l.pop();
        });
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
