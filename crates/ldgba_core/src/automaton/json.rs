//! An exact JSON form of generalized Büchi automata, for files that store action indices
//! (policies, checkpoints): unlike HOA, it keeps the order of edges and cubes.

use super::model::{AccCond, Automaton, Cube, Edge, Guard, State};
use serde_json::{json, Value};

/// The automaton as JSON (`aps`, `initial`, `num_sets`, and per state its edges as
/// `[target, marks, [[care, value], ...]]` and its ε-targets).
pub fn automaton_to_json(aut: &Automaton) -> Value {
    let states: Vec<Value> = aut
        .states
        .iter()
        .map(|s| {
            let edges: Vec<Value> = s
                .edges
                .iter()
                .map(|e| {
                    let cubes: Vec<Value> = e
                        .guard
                        .cubes
                        .iter()
                        .map(|c| json!([c.care, c.value]))
                        .collect();
                    json!([e.target, e.marks, cubes])
                })
                .collect();
            json!({"edges": edges, "epsilon": s.epsilon})
        })
        .collect();
    json!({"aps": aut.aps, "initial": aut.initial, "num_sets": aut.num_sets, "states": states})
}

/// Read [`automaton_to_json`] output back (acceptance: generalized Büchi with `num_sets`).
pub fn automaton_from_json(v: &Value) -> Result<Automaton, String> {
    let u = |v: &Value, what: &str| v.as_u64().ok_or(format!("{what} must be an integer"));
    let aps: Vec<String> = v["aps"]
        .as_array()
        .ok_or("missing aps")?
        .iter()
        .map(|a| {
            a.as_str()
                .map(str::to_string)
                .ok_or("AP names must be strings")
        })
        .collect::<Result<_, _>>()?;
    let num_sets = u(&v["num_sets"], "num_sets")? as u32;
    if aps.len() > 64 || num_sets > 64 {
        return Err("at most 64 APs and 64 acceptance sets".into());
    }
    let raw_states = v["states"].as_array().ok_or("missing states")?;
    let n = raw_states.len() as u64;
    let state_ref = |x: &Value| -> Result<u32, String> {
        let i = u(x, "state index")?;
        if i < n {
            Ok(i as u32)
        } else {
            Err(format!("state index {i} out of range"))
        }
    };
    let initial: Vec<u32> = v["initial"]
        .as_array()
        .ok_or("missing initial")?
        .iter()
        .map(state_ref)
        .collect::<Result<_, _>>()?;
    let mut states = Vec::with_capacity(raw_states.len());
    for s in raw_states {
        let mut edges = Vec::new();
        for e in s["edges"].as_array().ok_or("missing edges")? {
            let target = state_ref(&e[0])?;
            let marks = u(&e[1], "marks")?;
            let cubes = e[2]
                .as_array()
                .ok_or("missing guard")?
                .iter()
                .map(|c| {
                    Ok(Cube {
                        care: u(&c[0], "cube")?,
                        value: u(&c[1], "cube")?,
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            edges.push(Edge {
                target,
                marks,
                guard: Guard { cubes },
            });
        }
        let epsilon = s["epsilon"]
            .as_array()
            .ok_or("missing epsilon")?
            .iter()
            .map(state_ref)
            .collect::<Result<_, _>>()?;
        states.push(State {
            name: None,
            edges,
            epsilon,
        });
    }
    let mut aut = Automaton::new(aps, num_sets);
    aut.acceptance = AccCond::generalized_buchi(num_sets);
    aut.states = states;
    aut.initial = initial;
    Ok(aut)
}
