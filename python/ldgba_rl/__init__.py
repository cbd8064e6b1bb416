"""ldgba-rl: LTL to limit-deterministic generalized Büchi automata (LDGBA), and learning
control policies for LTL tasks on probabilistic labeled MDPs.

The work is done by the Rust extension ``ldgba_rl._ldgba``; this package is its public face.
"""

from ldgba_rl._ldgba import (
    MDP,
    Automaton,
    Formula,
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
    parse_ltl,
)
from ldgba_rl.report import rollout_summary
from ldgba_rl.scenario import Scenario, ScenarioError
from ldgba_rl.training import TrainingInterrupted, TrainResult, train, train_many

__all__ = [
    "MDP",
    "Automaton",
    "Formula",
    "HoaError",
    "InternalError",
    "LdgbaError",
    "MdpError",
    "MemoryLimitError",
    "ParseError",
    "Policy",
    "PolicyFileError",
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
    "parse_ltl",
    "rollout_summary",
    "train",
    "train_many",
]
