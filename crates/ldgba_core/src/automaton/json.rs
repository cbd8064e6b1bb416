//! An exact JSON form of automata, for files that store action indices (policies,
//! checkpoints): unlike HOA, it keeps the order of edges and cubes. The acceptance condition
//! is written unless it is generalized Büchi over all sets (the form older files assume).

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
    let mut v =
        json!({"aps": aut.aps, "initial": aut.initial, "num_sets": aut.num_sets, "states": states});
    if aut.acceptance != AccCond::generalized_buchi(aut.num_sets) {
        v["acceptance"] = acc_to_json(&aut.acceptance);
    }
    v
}

/// An acceptance condition as JSON: `true`, `false`, `{"inf": i}`, `{"fin": i}`,
/// `{"and": [a, b]}`, `{"or": [a, b]}`.
fn acc_to_json(c: &AccCond) -> Value {
    match c {
        AccCond::True => Value::Bool(true),
        AccCond::False => Value::Bool(false),
        AccCond::Inf(i) => json!({"inf": i}),
        AccCond::Fin(i) => json!({"fin": i}),
        AccCond::And(a, b) => json!({"and": [acc_to_json(a), acc_to_json(b)]}),
        AccCond::Or(a, b) => json!({"or": [acc_to_json(a), acc_to_json(b)]}),
    }
}

/// Read [`acc_to_json`] output; sets must be below `num_sets`.
fn acc_from_json(v: &Value, num_sets: u32, depth: u32) -> Result<AccCond, String> {
    if depth > 1000 {
        return Err("acceptance nested too deeply".into());
    }
    let set = |x: &Value| -> Result<u32, String> {
        x.as_u64()
            .filter(|&i| i < u64::from(num_sets))
            .map(|i| i as u32)
            .ok_or(format!(
                "acceptance set {x} is not below num_sets {num_sets}"
            ))
    };
    let pair = |x: &Value| -> Result<(Box<AccCond>, Box<AccCond>), String> {
        match x.as_array().map(Vec::as_slice) {
            Some([a, b]) => Ok((
                Box::new(acc_from_json(a, num_sets, depth + 1)?),
                Box::new(acc_from_json(b, num_sets, depth + 1)?),
            )),
            _ => Err("and/or take two operands".into()),
        }
    };
    match v {
        Value::Bool(true) => Ok(AccCond::True),
        Value::Bool(false) => Ok(AccCond::False),
        Value::Object(m) if m.len() == 1 => {
            let (k, x) = m.iter().next().ok_or("empty acceptance")?;
            match k.as_str() {
                "inf" => Ok(AccCond::Inf(set(x)?)),
                "fin" => Ok(AccCond::Fin(set(x)?)),
                "and" => pair(x).map(|(a, b)| AccCond::And(a, b)),
                "or" => pair(x).map(|(a, b)| AccCond::Or(a, b)),
                _ => Err(format!("unknown acceptance operator '{k}'")),
            }
        }
        _ => Err(format!("malformed acceptance {v}")),
    }
}

/// Read [`automaton_to_json`] output back (without `acceptance`: generalized Büchi with
/// `num_sets`).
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
            if num_sets < 64 && marks >> num_sets != 0 {
                return Err(format!(
                    "marks {marks} name a set beyond the {num_sets} sets"
                ));
            }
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
    aut.acceptance = match v.get("acceptance") {
        None | Some(Value::Null) => AccCond::generalized_buchi(num_sets),
        Some(a) => {
            aut.acc_name = None;
            acc_from_json(a, num_sets, 0)?
        }
    };
    aut.states = states;
    aut.initial = initial;
    Ok(aut)
}
