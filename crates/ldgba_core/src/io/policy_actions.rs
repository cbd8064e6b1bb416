//! A policy rebuilt from its action array and a product built again: what a policy file
//! that stores its model by reference (not embedded) reads back.

use crate::learn::{Policy, PolicyFileError};
use crate::product::Product;
use std::sync::Arc;

/// The policy that takes `actions[x]` in product state `x` of `product`; `origin` names the
/// file in errors. Refuses an array of another length or an action outside its state's row
/// (a product that is not the one the actions were learned on).
pub fn policy_from_actions(
    product: Arc<Product>,
    actions: Vec<u32>,
    origin: &str,
) -> Result<Policy, PolicyFileError> {
    let fail = |message: String| PolicyFileError::Format {
        path: origin.to_string(),
        message,
    };
    if actions.len() != product.num_states() as usize {
        return Err(fail(format!(
            "{} actions for a product of {} states (the model or the task changed since the \
             policy was written)",
            actions.len(),
            product.num_states()
        )));
    }
    for (x, &u) in actions.iter().enumerate() {
        let (_, len) = product.row(x as u32);
        if len > 0 && u as usize >= len {
            return Err(fail(format!(
                "action {u} of state {x} is out of range ({len} actions)"
            )));
        }
    }
    Ok(Policy { product, actions })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::{Choice, Mdp, Transition};
    use crate::product::{ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
    use crate::{translate, TranslateOptions};

    fn product() -> Arc<Product> {
        let go = |to: u32| Choice {
            action: 0,
            transitions: vec![Transition {
                next: to,
                prob: 1.0,
            }],
        };
        let mdp = Mdp::new(
            vec!["a".into()],
            vec!["o".into(), "a".into()],
            vec!["go".into()],
            vec![vec![go(1)], vec![go(0)]],
            vec![vec![(0, 1.0)], vec![(1, 1.0)]],
            0,
        );
        let aut = translate("GF a", &TranslateOptions::default()).unwrap();
        let p = Product::new(
            &mdp,
            &aut,
            ProductMode::Relaxed,
            RewardConfig::default(),
            DEFAULT_MAX_PAIRS,
        );
        Arc::new(p.unwrap())
    }

    #[test]
    fn actions_of_the_product_round_trip_and_others_are_refused() {
        let p = product();
        let n = p.num_states() as usize;
        let pol = policy_from_actions(p.clone(), vec![0; n], "f").unwrap();
        assert_eq!(pol.actions, vec![0; n]);
        let short = policy_from_actions(p.clone(), vec![0; n - 1], "f").unwrap_err();
        assert!(
            short.to_string().contains("actions for a product of"),
            "{short}"
        );
        let (_, len) = p.row(0);
        let mut bad = vec![0; n];
        bad[0] = len as u32;
        let err = policy_from_actions(p, bad, "f").unwrap_err();
        assert!(err.to_string().contains("out of range"), "{err}");
    }
}
