//! The arrays reader (Storm's model handed over in bulk, `SparseModel`) returns `Ok` or `Err`
//! on any arrays; what it accepts is a valid MDP with one state per row group. The bytes
//! are decoded into a small model that is mostly well formed (so the reader gets past its
//! shape checks) with a byte that breaks one array, out-of-range targets, odd probabilities
//! (NaN, negative, > 1), labels and valuations.
#![no_main]

use ldgba_core::mdp::{read_arrays, ReadOptions, SparseModel, Variable};
use libfuzzer_sys::fuzz_target;

/// The fuzz input, one byte at a time (0 once it runs out).
struct Bytes<'a>(std::slice::Iter<'a, u8>);

impl Bytes<'_> {
    fn next(&mut self) -> u8 {
        self.0.next().copied().unwrap_or(0)
    }
}

fn prob(b: u8) -> f64 {
    match b {
        250 => f64::NAN,
        251 => -0.5,
        252 => 1.5,
        253 => f64::INFINITY,
        254 => 1e-12,
        _ => f64::from(b % 5) / 4.0,
    }
}

fn model(input: &mut Bytes<'_>) -> SparseModel {
    let n = usize::from(input.next() % 7);
    let mut m = SparseModel {
        state_choices: vec![0],
        choice_branches: vec![0],
        ..SparseModel::default()
    };
    for _ in 0..n {
        for _ in 0..input.next() % 3 {
            for _ in 0..input.next() % 3 {
                m.targets.push(u64::from(input.next() % 8));
                m.probs.push(prob(input.next()));
            }
            m.choice_branches.push(m.targets.len() as u64);
        }
        m.state_choices.push(m.choice_branches.len() as u64 - 1);
    }
    let choices = m.choice_branches.len() - 1;
    m.action_strings = vec![String::new(), "a".into(), "b".into()];
    if input.next() % 2 == 1 {
        m.choice_actions = Some((0..choices).map(|_| u32::from(input.next() % 4)).collect());
    }
    let words = n.div_ceil(64).max(1);
    for name in ["init", "goal", "goal", "x y"].iter().take(usize::from(input.next() % 5)) {
        let bits = (0..words).map(|_| u64::from(input.next())).collect();
        m.labels.push(((*name).to_string(), bits));
    }
    for name in ["x", "b"].iter().take(usize::from(input.next() % 3)) {
        let boolean = *name == "b";
        let values = (0..n).map(|_| i64::from(input.next() % 3) - 1).collect();
        m.variables.push(Variable {
            name: (*name).to_string(),
            boolean,
            values,
        });
    }
    break_one(&mut m, input.next());
    m
}

/// Damage one array (or none): the reader must refuse, not panic.
fn break_one(m: &mut SparseModel, how: u8) {
    match how % 16 {
        0 => m.state_choices.reverse(),
        1 => m.choice_branches.push(0),
        2 => drop(m.probs.pop()),
        3 => m.targets.push(1 << 40),
        4 => m.state_choices.clear(),
        5 => m.choice_branches.iter_mut().for_each(|v| *v = v.saturating_mul(3)),
        6 => m.labels.iter_mut().for_each(|(_, bits)| bits.clear()),
        7 => m.variables.iter_mut().for_each(|v| drop(v.values.pop())),
        8 => m.choice_actions = m.choice_actions.take().map(|mut a| {
            a.push(9);
            a
        }),
        _ => {}
    }
}

fuzz_target!(|data: &[u8]| {
    let mut input = Bytes(data.iter());
    let m = model(&mut input);
    let opts = ReadOptions {
        labels: (input.next() % 2 == 1).then(|| vec!["goal".to_string()]),
        declared: vec!["init".into()],
    };
    match read_arrays(&m, &opts) {
        Ok(mdp) => {
            mdp.validate().expect("a model the reader accepts is valid");
            assert_eq!(mdp.num_states(), m.num_states());
        }
        Err(e) => drop(e.to_string()),
    }
});
