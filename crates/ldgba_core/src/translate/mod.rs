//! LTL → LDGBA translation (docs/translator.md): simplify, build with the symmetric and/or the
//! asymmetric construction, apply language-preserving reductions, keep the smallest.

mod asymmetric;
pub(crate) mod bdd;
mod common;
mod ctx;
mod raw;
mod reduce;
mod symmetric;

use crate::automaton::Automaton;
use crate::ltl::{Arena, FId, ParseError};

/// Which construction to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Construction {
    /// Try the constructions and keep the smallest result.
    #[default]
    Auto,
    /// Esparza–Křetínský–Sickert (J.ACM 2020), "master theorem".
    Symmetric,
    /// Sickert–Esparza–Jaax–Křetínský (CAV 2016).
    Asymmetric,
}

/// Options of the translator.
#[derive(Clone, Debug)]
pub struct TranslateOptions {
    /// Construction to use.
    pub construction: Construction,
    /// Upper bound on explored states; exceeding it is an error. It also bounds the work
    /// of each construction to [`work_budget`]`(max_states)` BDD operations: running out
    /// while building is the same error, running out while reducing stops the reductions.
    pub max_states: usize,
    /// Apply language-preserving formula and automaton simplifications.
    pub simplify: bool,
}

impl Default for TranslateOptions {
    fn default() -> Self {
        TranslateOptions {
            construction: Construction::Auto,
            max_states: 100_000,
            simplify: true,
        }
    }
}

/// BDD operations allowed per state of `max_states`: about 17 µs of work per state, so
/// the default cap of 100 000 states costs at most a few seconds per construction.
pub const WORK_PER_STATE: u64 = 500;

/// BDD operations any construction may use whatever its state cap: a few times what the
/// largest formula of the Owl size snapshot needs (8.5 million), so that small caps still
/// translate small formulas.
pub const MIN_WORK: u64 = 10_000_000;

/// The BDD operation budget of one construction under a state cap.
pub fn work_budget(max_states: usize) -> u64 {
    (max_states as u64)
        .saturating_mul(WORK_PER_STATE)
        .saturating_add(MIN_WORK)
}

/// Why a translation failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TranslateError {
    /// The formula text does not parse.
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// The construction needed more states than allowed.
    #[error("state limit of {limit} exceeded while translating the formula")]
    StateLimit {
        /// The configured cap.
        limit: usize,
    },
    /// More atomic propositions than a letter bitmask holds.
    #[error("formula has {count} atomic propositions; at most 64 are supported")]
    TooManyAps {
        /// Number of APs in the formula.
        count: usize,
    },
    /// More acceptance sets than a mark bitmask holds.
    #[error("translation needs {count} acceptance sets; at most 64 are supported")]
    TooManySets {
        /// Number of sets needed.
        count: usize,
    },
}

/// One construction with one monitor layout.
#[derive(Clone, Copy)]
enum Variant {
    Symmetric { round_robin: bool },
    Asymmetric { merged: bool },
}

/// The portfolio of a construction choice, in order of preference on ties: parallel
/// monitors first (the learner may then satisfy obligations in any order), the symmetric
/// construction before the asymmetric one.
fn variants(construction: Construction) -> &'static [Variant] {
    use Variant::*;
    match construction {
        Construction::Auto => &[
            Symmetric { round_robin: false },
            Symmetric { round_robin: true },
            Asymmetric { merged: false },
            Asymmetric { merged: true },
        ],
        Construction::Symmetric => &[
            Symmetric { round_robin: false },
            Symmetric { round_robin: true },
        ],
        Construction::Asymmetric => &[Asymmetric { merged: false }, Asymmetric { merged: true }],
    }
}

/// Parse and translate an LTL formula.
pub fn translate(text: &str, opts: &TranslateOptions) -> Result<Automaton, TranslateError> {
    let mut arena = Arena::new();
    let f = crate::ltl::parse(&mut arena, text)?;
    translate_formula(&mut arena, f, opts)
}

/// Translate a formula already in an arena.
pub fn translate_formula(
    arena: &mut Arena,
    f: FId,
    opts: &TranslateOptions,
) -> Result<Automaton, TranslateError> {
    let ap_ids = arena.aps_of(f);
    if ap_ids.len() > 64 {
        return Err(TranslateError::TooManyAps {
            count: ap_ids.len(),
        });
    }
    let names: Vec<String> = ap_ids
        .iter()
        .map(|&i| arena.ap_names()[i as usize].clone())
        .collect();
    let g = if opts.simplify {
        crate::ltl::simplify(arena, f)
    } else {
        crate::ltl::nnf(arena, f)
    };
    let max = opts.max_states.max(1);
    let mut best: Option<Automaton> = None;
    let mut first_err = None;
    for &variant in variants(opts.construction) {
        // A fresh context per variant keeps each result independent of the others, so
        // the portfolio returns exactly the smallest of them.
        let mut ctx = ctx::Ctx::new(arena, &ap_ids);
        ctx.bdd.set_budget(work_budget(max));
        let built = match variant {
            Variant::Symmetric { round_robin } => symmetric::build(&mut ctx, g, max, round_robin),
            Variant::Asymmetric { merged } => asymmetric::build(&mut ctx, g, max, merged),
        };
        // One layout can blow up where another does not: only fail if all do.
        let mut raw = match built {
            Ok(r) => r,
            Err(e) => {
                first_err.get_or_insert(e);
                continue;
            }
        };
        if opts.simplify {
            reduce::reduce(&mut raw, &mut ctx.bdd);
        } else {
            reduce::prune_useless(&mut raw);
        }
        if best
            .as_ref()
            .is_none_or(|b| raw.states.len() < b.num_states())
        {
            best = Some(raw.to_automaton(&mut ctx.bdd, names.clone()));
        }
    }
    best.ok_or_else(|| first_err.unwrap_or(TranslateError::StateLimit { limit: max }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phi1(a: &mut Arena) -> FId {
        let mut parts = Vec::new();
        for name in ["b1", "b2", "b3"] {
            let b = a.ap(name);
            let fb = a.finally(b);
            parts.push(a.globally(fb));
        }
        let obs = a.ap("obs");
        let nobs = a.not(obs);
        parts.push(a.globally(nobs));
        a.and(parts)
    }

    #[test]
    fn case1_is_one_state_three_sets() {
        for construction in [
            Construction::Auto,
            Construction::Symmetric,
            Construction::Asymmetric,
        ] {
            let mut a = Arena::new();
            let f = phi1(&mut a);
            let opts = TranslateOptions {
                construction,
                ..TranslateOptions::default()
            };
            let aut = translate_formula(&mut a, f, &opts).unwrap();
            assert_eq!((aut.num_states(), aut.num_sets), (1, 3), "{aut:?}");
            assert!(crate::automaton::is_limit_deterministic(&aut));
        }
    }

    #[test]
    fn state_cap_is_an_error_for_every_construction() {
        for construction in [
            Construction::Auto,
            Construction::Symmetric,
            Construction::Asymmetric,
        ] {
            let opts = TranslateOptions {
                construction,
                max_states: 3,
                ..TranslateOptions::default()
            };
            let r = translate("G(a | Fb) & G(c | Fd) & F(e & X X f)", &opts);
            assert_eq!(
                r,
                Err(TranslateError::StateLimit { limit: 3 }),
                "{construction:?}"
            );
        }
    }

    /// Nine disjuncts of `G(a | X b)`: the initial part has few states per BDD operation, so
    /// only the work budget stops it (it used to run for minutes at any state cap).
    fn wide_disjunction() -> String {
        let parts: Vec<String> = (0..9).map(|i| format!("G(a{i} | X b{i})")).collect();
        format!("({}) & GF c", parts.join(" | "))
    }

    #[test]
    fn work_budget_turns_a_blow_up_into_the_state_limit_error() {
        for construction in [
            Construction::Auto,
            Construction::Symmetric,
            Construction::Asymmetric,
        ] {
            let opts = TranslateOptions {
                construction,
                max_states: 1000,
                ..TranslateOptions::default()
            };
            let r = translate(&wide_disjunction(), &opts);
            assert_eq!(
                r.map(|a| a.num_states()),
                Err(TranslateError::StateLimit { limit: 1000 }),
                "{construction:?}"
            );
        }
    }

    #[test]
    fn work_budget_grows_with_the_state_cap_and_has_a_floor() {
        assert_eq!(work_budget(0), MIN_WORK);
        assert!(work_budget(100_000) > work_budget(1000));
        assert_eq!(work_budget(usize::MAX), u64::MAX);
    }

    #[test]
    fn auto_falls_back_when_one_construction_hits_the_cap() {
        let opts = |construction| TranslateOptions {
            construction,
            max_states: 3,
            ..TranslateOptions::default()
        };
        let f = "Fa & GFb";
        assert!(translate(f, &opts(Construction::Symmetric)).is_err());
        let asym = translate(f, &opts(Construction::Asymmetric)).unwrap();
        let auto = translate(f, &opts(Construction::Auto)).unwrap();
        assert_eq!(auto.num_states(), asym.num_states());
    }
}

#[cfg(test)]
mod paper_sizes {
    use super::*;

    const PHI1: &str = "GF b1 & GF b2 & GF b3 & G !obs";

    fn size(f: &str) -> (usize, u32) {
        let a = translate(f, &TranslateOptions::default()).unwrap();
        assert!(crate::automaton::is_limit_deterministic(&a));
        (a.num_states(), a.num_sets)
    }

    #[test]
    fn paper_formulas_are_no_larger_than_owl() {
        let phi2 = format!("{PHI1} & GF(sply -> X(!sply U (b1 | b2 | b3)))");
        let phi3 = format!("{PHI1} & GF((b1 | b2 | b3) -> X(!(b1 | b2 | b3) U sply))");
        let phi4 = "GF s0 & GF s2 & GF s3 & GF s5 & GF s9 & GF s10 & G !obs";
        let got = [size(PHI1), size(&phi2), size(&phi3), size(phi4)];
        let owl = [(2, 3), (24, 4), (24, 4), (6, 6)];
        for (g, o) in got.iter().zip(owl) {
            assert!(g.0 <= o.0, "{got:?} vs Owl {owl:?}");
        }
        // φ1 and φ4 have one-state deterministic automata with one set per GF conjunct;
        // φ2's extra conjunct is implied by GF b1 and must vanish.
        assert_eq!(got[0], (1, 3));
        assert_eq!(got[1], (1, 3));
        assert_eq!(got[3], (1, 6));
        assert_eq!(got[2].1, 4);
    }
}
