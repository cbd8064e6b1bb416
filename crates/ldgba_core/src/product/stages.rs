//! The stages of [`Product::with_hard`](super::Product::with_hard), each building one group
//! of the product's flat arrays.

use super::acceptance::ProductAcceptance;
use super::build::{ProductError, DEAD};
use super::hard::{ap_bits, check_monitor, letters_of, mdp_labels, to_letter, HardError};
use crate::automaton::Automaton;
use crate::mdp::Mdp;

/// The automaton's one start state.
pub(super) fn single_start(aut: &Automaton) -> Result<u32, ProductError> {
    match aut.initial.as_slice() {
        [] => Err(ProductError::Automaton("no start state".into())),
        [q0] => Ok(*q0),
        _ => Err(ProductError::Automaton(
            "several start states; use one start state".into(),
        )),
    }
}

fn cumulative(probs: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut acc = 0.0;
    let mut out: Vec<f64> = probs
        .map(|p| {
            acc += p;
            acc
        })
        .collect();
    // Guard against rounding: the last bucket always catches the draw.
    if let Some(last) = out.last_mut() {
        *last = f64::INFINITY;
    }
    out
}

/// The MDP's actions and successor distributions as flat arrays.
pub(super) struct MdpArrays {
    pub act_start: Vec<u32>,
    pub choice_action: Vec<u32>,
    pub succ_start: Vec<u32>,
    pub succ_state: Vec<u32>,
    pub succ_cum: Vec<f64>,
}

impl MdpArrays {
    pub fn of(mdp: &Mdp) -> MdpArrays {
        let mut a = MdpArrays {
            act_start: vec![0],
            choice_action: Vec::new(),
            succ_start: vec![0],
            succ_state: Vec::new(),
            succ_cum: Vec::new(),
        };
        for s in 0..mdp.num_states() {
            for c in mdp.choices(s) {
                a.choice_action.push(c.action);
                a.succ_state.extend(c.transitions.iter().map(|t| t.next));
                a.succ_cum
                    .extend(cumulative(c.transitions.iter().map(|t| t.prob)));
                a.succ_start.push(a.succ_state.len() as u32);
            }
            a.act_start.push(a.choice_action.len() as u32);
        }
        a
    }
}

/// The (state, label) pairs: their letters over the automaton's APs and their weights.
pub(super) struct Labels {
    /// Distinct letters, numbered in order of appearance.
    pub letters: Vec<u64>,
    pub lab_start: Vec<u32>,
    pub lab_letter: Vec<u32>,
    pub lab_cum: Vec<f64>,
    pub sl_state: Vec<u32>,
}

impl Labels {
    pub fn of(mdp: &Mdp, aut: &Automaton) -> Result<Labels, ProductError> {
        let ap_map = ap_bits(aut, mdp).map_err(|name| ProductError::UnknownAp {
            name,
            aps: mdp.aps.clone(),
        })?;
        let mut letter_id = rustc_hash::FxHashMap::default();
        let mut l = Labels {
            letters: Vec::new(),
            lab_start: vec![0],
            lab_letter: Vec::new(),
            lab_cum: Vec::new(),
            sl_state: Vec::new(),
        };
        for s in 0..mdp.num_states() {
            let dist = mdp.labels(s);
            // An unlabeled state reads the empty label (`label_names` gives it no names).
            let dist: &[(u64, f64)] = if dist.is_empty() { &[(0, 1.0)] } else { dist };
            for &(label, _) in dist {
                let letter = to_letter(&ap_map, label);
                let letters = &mut l.letters;
                let id = *letter_id.entry(letter).or_insert_with(|| {
                    letters.push(letter);
                    letters.len() as u32 - 1
                });
                l.lab_letter.push(id);
                l.sl_state.push(s as u32);
            }
            l.lab_cum.extend(cumulative(dist.iter().map(|d| d.1)));
            l.lab_start.push(l.lab_letter.len() as u32);
        }
        Ok(l)
    }

    /// Copy every (state, label) pair once per monitor state; `(n_h, next monitor state per
    /// sl)`.
    pub fn with_monitor(
        &mut self,
        mdp: &Mdp,
        monitor: &Automaton,
    ) -> Result<(u32, Vec<u32>), ProductError> {
        let table = monitor_table(mdp, monitor, &self.lab_start)?;
        let n_h = monitor.states.len();
        let repeat = |v: &[u32]| -> Vec<u32> {
            v.iter()
                .flat_map(|&x| std::iter::repeat_n(x, n_h))
                .collect()
        };
        self.sl_state = repeat(&self.sl_state);
        self.lab_letter = repeat(&self.lab_letter);
        Ok((n_h as u32, table))
    }
}

/// The automaton's moves, ε-jumps, per-letter costs and zero-cost moves.
pub(super) struct Moves {
    pub move_start: Vec<u32>,
    pub move_target: Vec<u32>,
    pub move_marks: Vec<u64>,
    pub move_rejecting: Vec<bool>,
    pub eps_start: Vec<u32>,
    pub eps_target: Vec<u32>,
    pub cost_start: Vec<u32>,
    pub cost: Vec<u8>,
    pub free_start: Vec<u32>,
    pub free_moves: Vec<u32>,
}

impl Moves {
    pub fn of(aut: &Automaton, acc: &ProductAcceptance, letters: &[u64]) -> Moves {
        let mut m = Moves {
            move_start: vec![0],
            move_target: Vec::new(),
            move_marks: Vec::new(),
            move_rejecting: Vec::new(),
            eps_start: vec![0],
            eps_target: Vec::new(),
            cost_start: Vec::new(),
            cost: Vec::new(),
            free_start: vec![0],
            free_moves: Vec::new(),
        };
        let rabin = matches!(acc, ProductAcceptance::Rabin { .. });
        for st in &aut.states {
            for e in &st.edges {
                m.move_target.push(e.target);
                m.move_marks.push(acc.frontier_marks(e.marks));
                if rabin {
                    m.move_rejecting.push(acc.rejecting(e.marks));
                }
            }
            m.move_start.push(m.move_target.len() as u32);
            m.eps_target.extend(st.epsilon.iter().copied());
            m.eps_start.push(m.eps_target.len() as u32);
            m.cost_start.push(m.cost.len() as u32);
            for &l in letters {
                for (k, e) in st.edges.iter().enumerate() {
                    let w = e.guard.distance(l).unwrap_or(u32::MAX);
                    m.cost.push(w.min(255) as u8);
                    if w == 0 {
                        m.free_moves.push(k as u32);
                    }
                }
                m.free_start.push(m.free_moves.len() as u32);
            }
        }
        m
    }
}

/// Where each (sl, q) block's Q-rows start and how long they are.
pub(super) struct Layout {
    pub block_start: Vec<u64>,
    pub block_len: Vec<u32>,
}

impl Layout {
    pub fn of(
        a: &MdpArrays,
        labels: &Labels,
        moves: &Moves,
        n_q: u32,
        n_t: u32,
        max_pairs: u64,
    ) -> Result<Layout, ProductError> {
        let n_sl = labels.sl_state.len() as u64;
        // The block tables are the one product allocation that grows with states × automaton
        // states before the pair cap below can refuse it.
        let blocks = n_sl.saturating_mul(u64::from(n_q));
        crate::learn::check_bytes(
            || format!("the product's {blocks} (state, label, automaton state) blocks"),
            blocks.saturating_mul(8 + 4),
        )?;
        let states = n_sl * n_q as u64 * n_t as u64;
        let mut l = Layout {
            block_start: Vec::with_capacity(blocks as usize + 1),
            block_len: Vec::with_capacity(blocks as usize),
        };
        let mut off = 0u64;
        for &s in &labels.sl_state {
            let na = (a.act_start[s as usize + 1] - a.act_start[s as usize]) as u64;
            for q in 0..n_q as usize {
                l.block_start.push(off);
                let nm = (moves.move_start[q + 1] - moves.move_start[q]) as u64;
                let ne = (moves.eps_start[q + 1] - moves.eps_start[q]) as u64;
                l.block_len.push((na * nm + ne).min(u32::MAX as u64) as u32);
                off += (na * nm + ne) * n_t as u64;
                if off > max_pairs {
                    return Err(ProductError::TooLarge {
                        states,
                        actions: off,
                        limit: max_pairs,
                    });
                }
            }
        }
        l.block_start.push(off);
        if states >= u32::MAX as u64 {
            return Err(ProductError::TooLarge {
                states,
                actions: off,
                limit: max_pairs,
            });
        }
        Ok(l)
    }
}

/// Per (state-label pair, monitor state): the monitor's next state under that label, or
/// [`DEAD`].
fn monitor_table(mdp: &Mdp, monitor: &Automaton, lab_start: &[u32]) -> Result<Vec<u32>, HardError> {
    let labels = mdp_labels(mdp);
    let letters = letters_of(monitor, mdp, &labels)?;
    check_monitor(monitor, &letters)?;
    let letter_of = |label: u64| letters[labels.binary_search(&label).unwrap_or(0)];
    let mut out = Vec::new();
    for s in 0..mdp.num_states() {
        let dist = mdp.labels(s);
        let shown: Vec<u64> = if dist.is_empty() {
            vec![0]
        } else {
            dist.iter().map(|d| d.0).collect()
        };
        debug_assert_eq!(shown.len() as u32, lab_start[s + 1] - lab_start[s]);
        for label in shown {
            let l = letter_of(label);
            for st in &monitor.states {
                let t = st.edges.iter().find(|e| e.guard.matches(l));
                out.push(t.map_or(DEAD, |e| e.target));
            }
        }
    }
    Ok(out)
}
