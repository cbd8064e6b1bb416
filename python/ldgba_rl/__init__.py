"""ldgba-rl: LTL to limit-deterministic generalized Büchi automata (LDGBA), and learning
control policies for LTL tasks on probabilistic labeled MDPs.

The work is done by the Rust extension ``ldgba_rl._ldgba``; this package is its public face.
"""

from ldgba_rl._ldgba import (
    MDP,
    AnalysisError,
    Automaton,
    CheckpointError,
    Evaluation,
    Feasibility,
    Formula,
    Guidance,
    HoaError,
    InternalError,
    LdgbaError,
    MdpError,
    MemoryLimitError,
    ParseError,
    Policy,
    PolicyFileError,
    ProductError,
    RelaxedProduct,
    StateLimitError,
    Trainer,
    TrainerGroup,
    TrainError,
    TranslateError,
    UnknownApError,
    __version__,
    check_params,
    compare_optimum,
    evaluate,
    export_mdp,
    export_product,
    feasibility,
    guidance,
    optimal_policy,
    param_specs,
    parse_ltl,
)
from ldgba_rl.report import rollout_summary
from ldgba_rl.scenario import Scenario, ScenarioError
from ldgba_rl.sweeps import sweep
from ldgba_rl.training import TrainingInterrupted, TrainResult, defaults, train, train_many

Product = RelaxedProduct
"""The product of an MDP and an automaton in any mode (relaxed, standard, plain, rabin);
``RelaxedProduct`` is its older name, kept as a deprecated alias for one release."""

__all__ = [
    "MDP",
    "AnalysisError",
    "Automaton",
    "Evaluation",
    "Feasibility",
    "Formula",
    "Guidance",
    "HoaError",
    "InternalError",
    "LdgbaError",
    "MdpError",
    "MemoryLimitError",
    "ParseError",
    "Policy",
    "PolicyFileError",
    "Product",
    "CheckpointError",
    "ProductError",
    "RelaxedProduct",
    "Scenario",
    "ScenarioError",
    "StateLimitError",
    "TrainError",
    "TrainResult",
    "Trainer",
    "TrainerGroup",
    "TrainingInterrupted",
    "TranslateError",
    "UnknownApError",
    "__version__",
    "check_params",
    "compare_optimum",
    "defaults",
    "evaluate",
    "export_mdp",
    "export_product",
    "feasibility",
    "guidance",
    "optimal_policy",
    "param_specs",
    "parse_ltl",
    "rollout_summary",
    "sweep",
    "train",
    "train_many",
]
