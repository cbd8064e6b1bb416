//! HOA labels as DNF over the file's own AP numbering. Cubes are 128 bits wide so that a file
//! with 64 ordinary APs plus the reserved `epsilon` AP still fits; `lower` then drops the
//! `epsilon` bit and yields model guards over at most 64 APs.
//!
//! Handles user input, so nothing here may panic on it: the lints below are denied, tests
//! excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::HashSet;

use super::model::{Cube, Guard};

/// Largest DNF a label may expand to.
pub(crate) const MAX_CUBES: usize = 100_000;
/// Largest number of cube pairs one conjunction may examine, so that time stays bounded too.
const MAX_PRODUCT: usize = 1 << 22;
/// Absorption is quadratic: past this size only duplicates are removed.
const ABSORB_LIMIT: usize = 256;

/// A cube over up to 128 APs (same meaning as [`Cube`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct PCube {
    pub care: u128,
    pub value: u128,
}

impl PCube {
    const TRUE: PCube = PCube { care: 0, value: 0 };

    fn and(&self, o: &PCube) -> Option<PCube> {
        if (self.value ^ o.value) & self.care & o.care != 0 {
            return None;
        }
        Some(PCube {
            care: self.care | o.care,
            value: self.value | o.value,
        })
    }

    fn implies(&self, o: &PCube) -> bool {
        o.care & !self.care == 0 && (self.value ^ o.value) & o.care == 0
    }
}

/// A disjunction of cubes; empty means false.
pub(crate) type Dnf = Vec<PCube>;

/// The label `t`.
pub(crate) fn tt() -> Dnf {
    vec![PCube::TRUE]
}

/// The literal `i` or `!i` (`i < 128`).
pub(crate) fn literal(i: u32, positive: bool) -> Dnf {
    let bit = 1u128 << (i & 127);
    vec![PCube {
        care: bit,
        value: if positive { bit } else { 0 },
    }]
}

/// The implicit label of the `index`-th edge of a state: the letter `index` over `n` APs.
pub(crate) fn letter(n: u32, index: u128) -> Dnf {
    let care = if n >= 128 {
        u128::MAX
    } else {
        (1u128 << n) - 1
    };
    vec![PCube {
        care,
        value: index & care,
    }]
}

/// Order-preserving dedup, then absorption while small: keeps labels as the file wrote them.
fn normalize(v: Dnf) -> Dnf {
    let mut seen: HashSet<PCube> = HashSet::with_capacity(v.len());
    let v: Dnf = v.into_iter().filter(|c| seen.insert(*c)).collect();
    if v.len() > ABSORB_LIMIT {
        return v;
    }
    v.iter()
        .enumerate()
        .filter(|&(i, c)| !v.iter().enumerate().any(|(j, d)| i != j && c.implies(d)))
        .map(|(_, c)| *c)
        .collect()
}

/// Conjunction.
pub(crate) fn and(a: &[PCube], b: &[PCube]) -> Result<Dnf, String> {
    if a.len().saturating_mul(b.len()) > MAX_PRODUCT {
        return Err(format!(
            "label too complex (conjunction of {} and {} cubes)",
            a.len(),
            b.len()
        ));
    }
    let mut out = Vec::new();
    for x in a {
        for y in b {
            if let Some(c) = x.and(y) {
                out.push(c);
            }
        }
    }
    let out = normalize(out);
    if out.len() > MAX_CUBES {
        return Err(format!(
            "label too complex (more than {MAX_CUBES} cubes in DNF)"
        ));
    }
    Ok(out)
}

/// Disjunction.
pub(crate) fn or(mut a: Dnf, b: Dnf) -> Result<Dnf, String> {
    a.extend(b);
    let out = normalize(a);
    if out.len() > MAX_CUBES {
        return Err(format!(
            "label too complex (more than {MAX_CUBES} cubes in DNF)"
        ));
    }
    Ok(out)
}

/// Negation by De Morgan: the conjunction of the negated cubes.
pub(crate) fn not(a: &[PCube]) -> Result<Dnf, String> {
    let mut acc = tt();
    for c in a {
        let mut neg: Dnf = Vec::new();
        let mut rest = c.care;
        while rest != 0 {
            let bit = rest & rest.wrapping_neg();
            rest &= !bit;
            neg.push(PCube {
                care: bit,
                value: !c.value & bit,
            });
        }
        acc = and(&acc, &neg)?;
        if acc.is_empty() {
            break;
        }
    }
    Ok(acc)
}

/// A label mapped to the model.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Lowered {
    /// Every cube requires `epsilon`: the edge is an ε-jump.
    Epsilon,
    /// An ordinary edge (possibly false).
    Letters(Guard),
}

/// How a label uses the AP at index `eps`, read as Mungojerrie's ε marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EpsilonUse {
    /// Not at all, or only as `!eps`: a letter edge (or a false one).
    Letters,
    /// An ε-edge: every cube is `eps` alone, un-negated (`[eps]`).
    Jump,
    /// Not the marker's use: a cube needs `eps` with another literal, or the label joins an
    /// `eps` cube to letter cubes (`[eps | a]`).
    Other,
}

/// How `dnf` uses AP `eps` (see [`EpsilonUse`]).
pub(crate) fn epsilon_use(dnf: &[PCube], eps: u32) -> EpsilonUse {
    let bit = 1u128 << (eps & 127);
    let needs = |c: &PCube| c.care & c.value & bit != 0;
    let jumps = dnf.iter().filter(|c| needs(c)).count();
    if dnf.iter().any(|c| needs(c) && c.care != bit) || (jumps > 0 && jumps < dnf.len()) {
        EpsilonUse::Other
    } else if jumps > 0 {
        EpsilonUse::Jump
    } else {
        EpsilonUse::Letters
    }
}

/// Drop bit `e` and shift the higher bits down; callers guarantee at most 64 bits remain.
fn squeeze(x: u128, e: Option<u32>) -> u64 {
    match e {
        None => x as u64,
        Some(e) => {
            let e = e & 127;
            let low = x & ((1u128 << e) - 1);
            let high = x.checked_shr(e + 1).unwrap_or(0) << e;
            (low | high) as u64
        }
    }
}

/// Map a label to a guard over the APs without `epsilon` (at AP index `eps`, if any).
///
/// An edge all of whose cubes need `epsilon` is an ε-jump; any other edge keeps the letters it
/// allows when `epsilon` is false, which is how an ε-free reader would see it.
pub(crate) fn lower(dnf: &[PCube], eps: Option<u32>) -> Lowered {
    let eps_bit = eps.map(|e| 1u128 << (e & 127));
    if let Some(bit) = eps_bit {
        if !dnf.is_empty() && dnf.iter().all(|c| c.care & c.value & bit != 0) {
            return Lowered::Epsilon;
        }
    }
    let mut cubes: Vec<Cube> = Vec::with_capacity(dnf.len());
    let mut seen: HashSet<Cube> = HashSet::with_capacity(dnf.len());
    for c in dnf {
        if let Some(bit) = eps_bit {
            if c.care & c.value & bit != 0 {
                continue;
            }
        }
        let cube = Cube {
            care: squeeze(c.care & !eps_bit.unwrap_or(0), eps),
            value: squeeze(c.value & !eps_bit.unwrap_or(0), eps),
        };
        if seen.insert(cube) {
            cubes.push(cube);
        }
    }
    if cubes.len() <= ABSORB_LIMIT {
        let all = cubes.clone();
        cubes = all
            .iter()
            .enumerate()
            .filter(|&(i, c)| !all.iter().enumerate().any(|(j, d)| i != j && c.implies(d)))
            .map(|(_, c)| *c)
            .collect();
    }
    Lowered::Letters(Guard { cubes })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn eval(d: &[PCube], letter: u128) -> bool {
        d.iter().any(|c| (letter ^ c.value) & c.care == 0)
    }

    #[test]
    fn boolean_operations_agree_with_truth_tables() {
        let a = literal(0, true);
        let b = literal(1, false);
        let c = literal(2, true);
        let ab = and(&a, &b).unwrap();
        let f = or(ab.clone(), c.clone()).unwrap();
        let nf = not(&f).unwrap();
        for l in 0u128..8 {
            let (x, y, z) = (l & 1 != 0, l & 2 != 0, l & 4 != 0);
            assert_eq!(eval(&f, l), (x && !y) || z);
            assert_eq!(eval(&nf, l), !((x && !y) || z));
        }
        assert_eq!(not(&tt()).unwrap(), Vec::<PCube>::new());
        assert_eq!(not(&[]).unwrap(), tt());
        assert_eq!(or(a.clone(), tt()).unwrap(), tt());
    }

    #[test]
    fn blowup_is_an_error() {
        // (0|1)&(2|3)&... doubles at every step.
        let mut acc = tt();
        let mut failed = false;
        for i in 0..30 {
            let pair = or(literal(2 * i, true), literal(2 * i + 1, true)).unwrap();
            match and(&acc, &pair) {
                Ok(d) => acc = d,
                Err(_) => {
                    failed = true;
                    break;
                }
            }
        }
        assert!(failed);
    }

    #[test]
    fn lowering_removes_epsilon() {
        let eps = literal(1, true);
        assert_eq!(lower(&eps, Some(1)), Lowered::Epsilon);
        let e_and_a = and(&eps, &literal(0, true)).unwrap();
        assert_eq!(lower(&e_and_a, Some(1)), Lowered::Epsilon);
        // 2 & !1 over APs {0, eps=1, 2}: AP 2 becomes AP 1.
        let d = and(&literal(2, true), &literal(1, false)).unwrap();
        let Lowered::Letters(g) = lower(&d, Some(1)) else {
            panic!("not ε")
        };
        assert_eq!(g.cubes, vec![Cube { care: 2, value: 2 }]);
        // The 65th AP of a file is representable when one AP is epsilon.
        let d = literal(64, false);
        let Lowered::Letters(g) = lower(&d, Some(0)) else {
            panic!("not ε")
        };
        assert_eq!(
            g.cubes,
            vec![Cube {
                care: 1 << 63,
                value: 0
            }]
        );
        assert_eq!(lower(&tt(), Some(0)), Lowered::Letters(Guard::tt()));
    }
}
