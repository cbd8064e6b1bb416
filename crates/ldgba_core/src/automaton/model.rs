//! The automaton model: explicit states, guarded edges with acceptance marks, ε-jumps.

/// A conjunction of literals over at most 64 APs: bit i of `care` says AP i is constrained,
/// bit i of `value` says it must be true.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cube {
    /// APs this cube mentions.
    pub care: u64,
    /// Required values of the mentioned APs (zero outside `care`).
    pub value: u64,
}

impl Cube {
    /// The cube with no literal (true).
    pub const TRUE: Cube = Cube { care: 0, value: 0 };

    /// Whether a letter (bitmask of true APs) satisfies the cube.
    #[inline]
    pub fn matches(&self, letter: u64) -> bool {
        (letter ^ self.value) & self.care == 0
    }

    /// Number of literals the letter violates (Hamming distance to the cube).
    #[inline]
    pub fn distance(&self, letter: u64) -> u32 {
        ((letter ^ self.value) & self.care).count_ones()
    }

    /// Conjunction of two cubes, `None` when contradictory.
    pub fn and(&self, o: &Cube) -> Option<Cube> {
        let both = self.care & o.care;
        if (self.value ^ o.value) & both != 0 {
            return None;
        }
        Some(Cube {
            care: self.care | o.care,
            value: self.value | o.value,
        })
    }

    /// Whether every letter of `self` is a letter of `o`.
    pub fn implies(&self, o: &Cube) -> bool {
        o.care & !self.care == 0 && (self.value ^ o.value) & o.care == 0
    }
}

/// A Boolean guard in disjunctive normal form; no cube means false.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct Guard {
    /// The disjuncts.
    pub cubes: Vec<Cube>,
}

impl Guard {
    /// The guard true.
    pub fn tt() -> Guard {
        Guard {
            cubes: vec![Cube::TRUE],
        }
    }

    /// The guard false.
    pub fn ff() -> Guard {
        Guard { cubes: vec![] }
    }

    /// Whether a letter satisfies the guard.
    #[inline]
    pub fn matches(&self, letter: u64) -> bool {
        self.cubes.iter().any(|c| c.matches(letter))
    }

    /// Minimum Hamming distance from a letter to a satisfying letter (`None` if false).
    pub fn distance(&self, letter: u64) -> Option<u32> {
        self.cubes.iter().map(|c| c.distance(letter)).min()
    }

    /// Whether the guard is the constant false.
    pub fn is_false(&self) -> bool {
        self.cubes.is_empty()
    }

    /// Whether some cube is `true`.
    pub fn is_true(&self) -> bool {
        self.cubes.iter().any(|c| c.care == 0)
    }

    /// Drop cubes implied by another cube.
    pub fn simplify(&mut self) {
        self.cubes
            .sort_unstable_by_key(|c| (c.care.count_ones(), c.care, c.value));
        self.cubes.dedup();
        let mut kept: Vec<Cube> = Vec::with_capacity(self.cubes.len());
        for c in &self.cubes {
            if !kept.iter().any(|k| c.implies(k)) {
                kept.push(*c);
            }
        }
        self.cubes = kept;
    }
}

/// A labelled edge: on letters satisfying `guard`, go to `target` and see the sets in `marks`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edge {
    /// Target state index.
    pub target: u32,
    /// Letters enabling the edge.
    pub guard: Guard,
    /// Bitmask of acceptance sets seen on the edge.
    pub marks: u64,
}

/// One automaton state.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct State {
    /// Optional human-readable name (formula of the state, HOA name).
    pub name: Option<String>,
    /// Letter edges.
    pub edges: Vec<Edge>,
    /// Targets of ε-jumps (read no letter, carry no marks).
    pub epsilon: Vec<u32>,
}

/// An acceptance condition over mark sets, as in HOA.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AccCond {
    /// Always accepting.
    True,
    /// Never accepting.
    False,
    /// Set seen infinitely often.
    Inf(u32),
    /// Set seen finitely often.
    Fin(u32),
    /// Both hold.
    And(Box<AccCond>, Box<AccCond>),
    /// Either holds.
    Or(Box<AccCond>, Box<AccCond>),
}

impl AccCond {
    /// `Inf(0) & ... & Inf(k-1)`; `True` for k = 0.
    pub fn generalized_buchi(k: u32) -> AccCond {
        let mut c: Option<AccCond> = None;
        for i in 0..k {
            c = Some(match c {
                None => AccCond::Inf(i),
                Some(p) => AccCond::And(Box::new(p), Box::new(AccCond::Inf(i))),
            });
        }
        c.unwrap_or(AccCond::True)
    }

    /// The sets of a pure conjunction of `Inf`, if the condition is one (generalized Büchi).
    pub fn as_generalized_buchi(&self) -> Option<Vec<u32>> {
        fn walk(c: &AccCond, out: &mut Vec<u32>) -> bool {
            match c {
                AccCond::True => true,
                AccCond::Inf(i) => {
                    out.push(*i);
                    true
                }
                AccCond::And(a, b) => walk(a, out) && walk(b, out),
                _ => false,
            }
        }
        let mut v = Vec::new();
        if walk(self, &mut v) {
            v.sort_unstable();
            v.dedup();
            Some(v)
        } else {
            None
        }
    }

    /// Disjunctive normal form as `(fin, inf)` mask pairs: the condition holds iff for some
    /// pair no set of `fin` and every set of `inf` is seen infinitely often.
    pub fn to_dnf(&self) -> Vec<(u64, u64)> {
        match self {
            AccCond::True => vec![(0, 0)],
            AccCond::False => vec![],
            AccCond::Inf(i) => vec![(0, 1u64 << i)],
            AccCond::Fin(i) => vec![(1u64 << i, 0)],
            AccCond::Or(a, b) => {
                let mut v = a.to_dnf();
                v.extend(b.to_dnf());
                v
            }
            AccCond::And(a, b) => {
                let (x, y) = (a.to_dnf(), b.to_dnf());
                let mut v = Vec::with_capacity(x.len() * y.len());
                for &(f1, i1) in &x {
                    for &(f2, i2) in &y {
                        v.push((f1 | f2, i1 | i2));
                    }
                }
                v
            }
        }
    }

    /// Whether a set of marks seen infinitely often satisfies the condition.
    pub fn holds(&self, inf: u64) -> bool {
        match self {
            AccCond::True => true,
            AccCond::False => false,
            AccCond::Inf(i) => inf >> i & 1 == 1,
            AccCond::Fin(i) => inf >> i & 1 == 0,
            AccCond::And(a, b) => a.holds(inf) && b.holds(inf),
            AccCond::Or(a, b) => a.holds(inf) || b.holds(inf),
        }
    }
}

/// An ω-automaton over 2^AP with transition-based acceptance and optional ε-jumps.
///
/// The LTL translator always produces generalized Büchi acceptance with sets `0..num_sets`;
/// automata read from HOA may carry any acceptance condition.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Automaton {
    /// AP names; bit i of a letter is AP i.
    pub aps: Vec<String>,
    /// The states.
    pub states: Vec<State>,
    /// Start states (HOA allows several).
    pub initial: Vec<u32>,
    /// Number of acceptance sets (marks are below this).
    pub num_sets: u32,
    /// The acceptance condition.
    pub acceptance: AccCond,
    /// HOA `acc-name` line, when known.
    pub acc_name: Option<String>,
    /// Optional name (for HOA `name:`).
    pub name: Option<String>,
}

impl Automaton {
    /// An automaton with no state over the given APs, generalized Büchi with k sets.
    pub fn new(aps: Vec<String>, num_sets: u32) -> Automaton {
        Automaton {
            aps,
            states: Vec::new(),
            initial: Vec::new(),
            num_sets,
            acceptance: AccCond::generalized_buchi(num_sets),
            acc_name: Some(format!("generalized-Buchi {num_sets}")),
            name: None,
        }
    }

    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.states.len()
    }

    /// Number of ε-edges.
    pub fn num_epsilon_edges(&self) -> usize {
        self.states.iter().map(|s| s.epsilon.len()).sum()
    }

    /// Whether the acceptance is generalized Büchi (a conjunction of `Inf`).
    pub fn is_generalized_buchi(&self) -> bool {
        self.acceptance.as_generalized_buchi().is_some()
    }

    /// Letter successors of a state: `(target, marks)` for every enabled edge.
    pub fn successors(&self, q: u32, letter: u64) -> impl Iterator<Item = (u32, u64)> + '_ {
        self.states[q as usize]
            .edges
            .iter()
            .filter(move |e| e.guard.matches(letter))
            .map(|e| (e.target, e.marks))
    }

    /// Mask with one bit per acceptance set.
    pub fn all_sets(&self) -> u64 {
        if self.num_sets >= 64 {
            u64::MAX
        } else {
            (1u64 << self.num_sets) - 1
        }
    }
}
