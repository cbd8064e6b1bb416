//! Every model format of the MDP side, reader and writer side by side: our JSON, Storm's
//! DRN, PRISM's explicit files (`.tra`/`.lab`/`.sta`) and the PRISM language (written only;
//! read through Storm in the Python package, which hands Storm's model over as arrays).

mod arrays;
mod build;
mod drn_read;
mod explicit_read;
mod export;
pub(crate) mod flat;
mod json;
pub(crate) mod write;

pub use arrays::{read_arrays, SparseModel, Variable};
pub use build::ReadOptions;
pub use drn_read::read_drn;
pub use explicit_read::read_explicit;
pub use export::Export;
