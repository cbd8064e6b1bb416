//! Python bindings: thin wrappers that convert, call `ldgba_core`, and convert back.
//!
//! The extension module `ldgba_rl._ldgba` stays flat; `python/ldgba_rl` builds the public
//! namespace on top of it.

mod analysis;
mod automaton;
mod bench;
mod env;
mod errors;
mod formula;
mod least_violation;
mod mdp;
mod model_files;
mod params;
mod policy;
mod product;
mod train;
mod word;

use pyo3::prelude::*;

/// The extension's allocator. The core builds models, products and analyses out of millions
/// of small vectors; with mimalloc reading a 1.9·10⁶-state DRN file and checking `FG stop`
/// took 5.3–5.9 s instead of 7.8–8.1 s, and peak RSS fell by 100 MB (docs/performance.md,
/// "mimalloc"). The training loop allocates nothing and is not affected. Built without
/// transparent huge pages (`no_thp`): their first touch stalled the exact phase of `train`
/// by 1.5–2 s on that model ("Without huge pages"); `MIMALLOC_ALLOW_THP=1` turns them back on.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The `ldgba_rl._ldgba` extension module.
#[pymodule]
fn _ldgba(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(formula::parse_ltl, m)?)?;
    m.add_function(wrap_pyfunction!(params::normalize_schedule, m)?)?;
    m.add_function(wrap_pyfunction!(params::param_specs, m)?)?;
    m.add_function(wrap_pyfunction!(params::check_params, m)?)?;
    m.add_function(wrap_pyfunction!(bench::lcrl_bench_grid, m)?)?;
    m.add("LCRL_BENCH_TASK", ldgba_core::mdp::LCRL_BENCH_TASK)?;
    m.add_class::<formula::PyFormula>()?;
    m.add_class::<automaton::PyAutomaton>()?;
    m.add_class::<mdp::PyMdp>()?;
    m.add_class::<product::PyProduct>()?;
    m.add_class::<train::PyTrainer>()?;
    m.add_class::<train::PyTrainerGroup>()?;
    m.add_class::<policy::PyPolicy>()?;
    m.add_class::<env::PyEnvBatch>()?;
    m.add_class::<analysis::PyFeasibility>()?;
    m.add_class::<analysis::PyEvaluation>()?;
    m.add_class::<analysis::PyGuidance>()?;
    m.add_function(wrap_pyfunction!(analysis::feasibility, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::feasibility_of, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::compare_optimum, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::guidance, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::optimal_policy, m)?)?;
    m.add_function(wrap_pyfunction!(least_violation::least_violation, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::export_mdp, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::export_product, m)?)?;
    m.add("LdgbaError", py.get_type::<errors::LdgbaError>())?;
    m.add("ParseError", py.get_type::<errors::ParseError>())?;
    m.add("HoaError", py.get_type::<errors::HoaError>())?;
    m.add("StateLimitError", py.get_type::<errors::StateLimitError>())?;
    m.add("TranslateError", py.get_type::<errors::TranslateError>())?;
    m.add("UnknownApError", py.get_type::<errors::UnknownApError>())?;
    m.add("MdpError", py.get_type::<errors::MdpError>())?;
    m.add("ProductError", py.get_type::<errors::ProductError>())?;
    m.add("TrainError", py.get_type::<errors::TrainError>())?;
    m.add("AnalysisError", py.get_type::<errors::AnalysisError>())?;
    m.add("CheckpointError", py.get_type::<errors::CheckpointError>())?;
    m.add("PolicyFileError", py.get_type::<errors::PolicyFileError>())?;
    m.add(
        "MemoryLimitError",
        py.get_type::<errors::MemoryLimitError>(),
    )?;
    m.add("InternalError", py.get_type::<errors::InternalError>())?;
    Ok(())
}
