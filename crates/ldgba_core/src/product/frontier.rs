//! The E-LDGBA tracking frontier (docs/learning.md, paper Def. 4).

/// One frontier update for an edge carrying `marks`, with `all` the mask of every set.
///
/// Returns `(new frontier, earned, round completed)`: the move earns iff it shows a set still
/// in the frontier; the frontier loses the shown sets; when it empties, the round is complete
/// and the next round starts at once without the sets this edge already showed (or with all
/// sets if it showed every one).
#[inline]
pub fn advance(frontier: u64, marks: u64, all: u64) -> (u64, bool, bool) {
    let earned = marks & frontier != 0;
    let mut t = frontier & !marks;
    let round = t == 0;
    if round {
        t = all & !marks;
        if t == 0 {
            t = all;
        }
    }
    (t, earned, round)
}

#[cfg(test)]
mod tests {
    use super::advance;
    use proptest::prelude::*;

    #[test]
    fn rounds_and_multi_mark_edges() {
        let all = 0b111;
        // One set at a time: earn each time, the round ends with the third.
        assert_eq!(advance(all, 0b001, all), (0b110, true, false));
        assert_eq!(advance(0b110, 0b010, all), (0b100, true, false));
        assert_eq!(advance(0b100, 0b100, all), (0b111 & !0b100, true, true));
        // A set already seen this round earns nothing.
        assert_eq!(advance(0b110, 0b001, all), (0b110, false, false));
        // A multi-mark edge that completes the round carries its other marks into the next.
        assert_eq!(advance(0b100, 0b101, all), (0b010, true, true));
        // An edge with every mark completes the round and resets to all sets.
        assert_eq!(advance(0b010, 0b111, all), (0b111, true, true));
        assert_eq!(advance(all, 0b111, all), (0b111, true, true));
        // No mark: nothing changes.
        assert_eq!(advance(0b011, 0, all), (0b011, false, false));
    }

    proptest! {
        #[test]
        fn frontier_invariants(k in 1u32..8, t in any::<u64>(), m in any::<u64>()) {
            let all = (1u64 << k) - 1;
            let t = (t & all).max(1);
            let m = m & all;
            let (t2, earned, round) = advance(t, m, all);
            prop_assert!(t2 != 0 && t2 & !all == 0);
            prop_assert_eq!(earned, m & t != 0);
            prop_assert_eq!(round, t & !m == 0);
            if round {
                prop_assert!(t2 == all & !m || (all & !m == 0 && t2 == all));
            } else {
                prop_assert_eq!(t2, t & !m);
            }
        }
    }
}
