//! Comparing an automaton with the reference evaluator on many lassos.

use super::eval::{identity_bits, Evaluator, Lasso};
use super::gen::{letters_over, random_lasso, render, small_lassos};
use ldgba_core::automaton::{accepts_lasso, is_limit_deterministic};
use ldgba_core::{Arena, Automaton, FId};
use rand::Rng;

/// How many lassos a check uses.
#[derive(Clone, Copy, Debug)]
pub struct CheckConfig {
    /// Number of random lassos (prefix 0–4, loop 1–4).
    pub random: usize,
    /// Also try every lasso with `|u| ≤ 1`, `|v| ≤ 2` when the formula has at most this many APs.
    pub exhaustive_max_aps: usize,
}

impl CheckConfig {
    /// The usual check: 20 random lassos plus the exhaustive small ones for up to 4 APs.
    pub const STANDARD: CheckConfig = CheckConfig {
        random: 20,
        exhaustive_max_aps: 4,
    };
}

/// The formula as the library prints it, plus a fully parenthesised rendering.
pub fn formula_text(arena: &Arena, f: FId) -> String {
    format!(
        "{}   [tree: {}]",
        ldgba_core::ltl::to_string(arena, f),
        render(arena, f)
    )
}

/// Lassos with the evaluator's verdicts for one formula, reusable against several automata.
///
/// Letters are bitmasks whose bit `i` is the arena's AP `i`; bits of APs that the formula
/// does not mention are random, and feed automaton APs unknown to the arena.
pub struct Checker<'a> {
    arena: &'a Arena,
    f: FId,
    evaluator: Evaluator<'a>,
    cases: Vec<(Lasso, bool)>,
}

impl<'a> Checker<'a> {
    /// Draw the lassos of `cfg` and evaluate `f` on each.
    pub fn new<R: Rng>(arena: &'a Arena, f: FId, cfg: CheckConfig, rng: &mut R) -> Checker<'a> {
        let fbits: Vec<u32> = arena.aps_of(f);
        assert!(
            arena.ap_names().len() <= 64,
            "at most 64 APs fit in a letter"
        );
        let fmask = fbits.iter().fold(0u64, |m, &b| m | 1 << b);
        let mut words: Vec<Lasso> = (0..cfg.random)
            .map(|_| random_lasso(rng, u64::MAX))
            .collect();
        if fbits.len() <= cfg.exhaustive_max_aps {
            let mut noisy = |l: &u64| l | (rng.random::<u64>() & !fmask);
            for w in small_lassos(&letters_over(&fbits)) {
                let prefix = w.prefix.iter().map(&mut noisy).collect();
                words.push(Lasso::new(prefix, w.cycle.iter().map(&mut noisy).collect()));
            }
        }
        let evaluator = Evaluator::new(arena, f, &identity_bits(arena));
        let cases = words.into_iter().map(|w| {
            let v = evaluator.holds(&w);
            (w, v)
        });
        Checker {
            arena,
            f,
            cases: cases.collect(),
            evaluator,
        }
    }

    /// Number of lassos tried per automaton.
    pub fn num_cases(&self) -> usize {
        self.cases.len()
    }

    /// Compare `aut` with the evaluator on every lasso, and check limit-determinism.
    ///
    /// Automaton APs are matched to formula APs by name. Formula APs missing from the
    /// automaton must not matter: the word with those bits flipped must get the same verdict.
    pub fn check(&self, aut: &Automaton, label: &str) -> Result<(), String> {
        if !is_limit_deterministic(aut) {
            return Err(format!(
                "[{label}] automaton is not limit-deterministic\n  formula: {}\n{}",
                formula_text(self.arena, self.f),
                summary(aut)
            ));
        }
        self.check_language(aut, label)
    }

    /// Compare `aut` (any acceptance condition) with the evaluator on every lasso.
    pub fn check_language(&self, aut: &Automaton, label: &str) -> Result<(), String> {
        let text = || formula_text(self.arena, self.f);
        // Bit of the lasso letter feeding each automaton AP.
        let narena = self.arena.ap_names().len() as u32;
        let mut extra = 0u32;
        let mut map = Vec::with_capacity(aut.aps.len());
        for name in &aut.aps {
            map.push(self.arena.find_ap(name).unwrap_or_else(|| {
                extra += 1;
                narena + extra - 1
            }));
        }
        if map.iter().any(|&b| b >= 64) {
            return Err(format!(
                "[{label}] too many APs to map\n  formula: {}\n{}",
                text(),
                summary(aut)
            ));
        }
        let project = |l: u64| {
            map.iter()
                .enumerate()
                .fold(0u64, |acc, (j, &b)| acc | (l >> b & 1) << j)
        };
        let absent: u64 = self
            .arena
            .aps_of(self.f)
            .into_iter()
            .filter(|&i| !aut.aps.contains(&self.arena.ap_names()[i as usize]))
            .fold(0, |m, i| m | 1 << i);
        for (w, expected) in &self.cases {
            let aw = w.map(project);
            let got = accepts_lasso(aut, &aw.prefix, &aw.cycle);
            let flipped = w.map(|l| l ^ absent);
            let also = if absent != 0 {
                Some(self.evaluator.holds(&flipped))
            } else {
                None
            };
            if got != *expected || also.is_some_and(|v| v != got) {
                let names = self.arena.ap_names();
                let mut msg = format!(
                    "[{label}] automaton and evaluator disagree\n  formula: {}\n  word: {}\n  \
                     automaton letters: {}\n  automaton accepts: {got}\n  formula holds: {expected}\n",
                    text(),
                    w.map(|l| l & ((1u128 << names.len()) - 1) as u64).show(names),
                    aw.show(&aut.aps),
                );
                if let Some(v) = also {
                    let absent_names: Vec<&String> = names
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| absent >> i & 1 == 1)
                        .map(|(_, n)| n)
                        .collect();
                    msg +=
                        &format!(
                        "  APs {absent_names:?} are missing from the automaton; with them flipped \
                         ({}) the formula holds: {v}\n",
                        flipped.map(|l| l & ((1u128 << names.len()) - 1) as u64).show(names)
                    );
                }
                return Err(msg + &summary(aut));
            }
        }
        Ok(())
    }
}

/// A short description of an automaton for failure messages (full dump when small).
pub fn summary(aut: &Automaton) -> String {
    let mut s = format!(
        "  automaton: {} states, {} sets, APs {:?}, initial {:?}, acceptance {:?}\n",
        aut.num_states(),
        aut.num_sets,
        aut.aps,
        aut.initial,
        aut.acceptance
    );
    if aut.num_states() <= 12 {
        for (q, st) in aut.states.iter().enumerate() {
            s += &format!("    state {q} {:?}: eps {:?}\n", st.name, st.epsilon);
            for e in &st.edges {
                s += &format!(
                    "      -> {} marks {:#b} guard {:?}\n",
                    e.target, e.marks, e.guard.cubes
                );
            }
        }
    }
    s
}

/// Check one automaton against `f` (panics with the formula, lasso and verdicts on mismatch).
pub fn check_formula<R: Rng>(
    arena: &Arena,
    f: FId,
    aut: &Automaton,
    label: &str,
    cfg: CheckConfig,
    rng: &mut R,
) {
    if let Err(msg) = Checker::new(arena, f, cfg, rng).check(aut, label) {
        panic!("{msg}");
    }
}

/// Parse `text` with the library parser into a fresh arena.
pub fn parse_text(text: &str) -> Result<(Arena, FId), String> {
    let mut arena = Arena::new();
    match ldgba_core::ltl::parse(&mut arena, text) {
        Ok(f) => Ok((arena, f)),
        Err(e) => Err(format!("cannot parse {text:?}: {e}")),
    }
}

/// Parse `text` and check `aut` against it, as [`check_formula`].
pub fn check_text<R: Rng>(text: &str, aut: &Automaton, label: &str, cfg: CheckConfig, rng: &mut R) {
    let (arena, f) = parse_text(text).unwrap_or_else(|e| panic!("{e}"));
    check_formula(&arena, f, aut, &format!("{label}: {text}"), cfg, rng);
}
