//! DOT writer. PLACEHOLDER: being written in a helper branch.

use super::model::Automaton;

/// Graphviz text showing states, guards, marks and ε-jumps.
pub fn to_dot(_aut: &Automaton) -> String {
    String::new()
}
