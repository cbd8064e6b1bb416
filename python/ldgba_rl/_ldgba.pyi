"""Type stubs of the Rust extension ``ldgba_rl._ldgba`` (hand-written, keep in step)."""

import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Literal, TypeAlias, TypedDict, final

from typing_extensions import Unpack

import numpy as np
import numpy.typing as npt

__version__: str
LCRL_BENCH_TASK: str

_Letter: TypeAlias = Iterable[str]
"""A letter of 2^AP: the names of the APs that are true (not a bare ``str``)."""

class LdgbaError(Exception):
    """Base class of every error raised by ldgba_rl."""

class ParseError(LdgbaError):
    """An LTL formula does not parse; the message ends with a caret excerpt."""

    offset: int
    """Byte offset of the problem in ``input``."""
    input: str
    """The input, possibly shortened around the offset."""

class HoaError(LdgbaError):
    """A HOA text is malformed or unsupported."""

    line: int
    """1-based line of the problem."""
    column: int
    """1-based column of the problem."""

class StateLimitError(LdgbaError):
    """The translation needed more states than ``max_states``."""

    limit: int
    """The cap that was exceeded."""

class TranslateError(LdgbaError):
    """The translation failed for another reason (too many APs or acceptance sets)."""

class UnknownApError(LdgbaError):
    """An AP name is not known (to the automaton or the MDP)."""

    ap: str
    """The unknown name."""
    aps: list[str]
    """The known APs."""

class MdpError(LdgbaError):
    """An MDP is invalid or its file or map is malformed; the message says where.

    JSON errors carry ``line`` and ``column``, map errors ``row`` and ``column``; errors of a
    model file read by ``from_drn``/``from_explicit`` carry ``path``, ``line`` and ``column``
    (``line``/``column`` None when the error has no position)."""

class ProductError(LdgbaError):
    """A product cannot be built: unsuitable automaton, invalid MDP, or too large."""

class MemoryLimitError(LdgbaError):
    """Q-tables or product arrays would not fit in memory (see ``LDGBA_RL_MAX_MEMORY``)."""

    needed: int
    """Estimated bytes."""
    limit: int
    """The limit in bytes."""

class InternalError(LdgbaError):
    """A bug in ldgba_rl (a Rust panic); please report it."""

class TrainError(LdgbaError):
    """A hyper-parameter (reward, discount, schedule, episodes, horizon, threads) is invalid."""

class AnalysisError(LdgbaError):
    """An exact analysis cannot be carried out (state cap, or a policy that does not fit)."""

    limit: int
    """The state cap, when that was hit."""

class CheckpointError(LdgbaError):
    """A checkpoint cannot be written or read."""

    path: str
    """The file."""

class PolicyFileError(LdgbaError):
    """A policy file cannot be written or read."""

    path: str
    """The file."""

_Legend: TypeAlias = Mapping[str, Mapping[str, float]]
"""Per map symbol (or region name), the probability of each AP in its label."""
_Schedule: TypeAlias = Mapping[str, Any] | str
"""A schedule dict such as ``{"kind": "linear", "start": 1.0, "end": 0.05, "fraction": 0.5}``."""
_Path: TypeAlias = str | os.PathLike[str]

@final
class Formula:
    """An immutable LTL formula, compared and hashed by its printed text."""

    def __new__(cls, text: str) -> Formula: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[type[Formula], tuple[str]]: ...
    @property
    def aps(self) -> list[str]:
        """AP names in order of first occurrence."""
    @property
    def size(self) -> int:
        """Number of nodes of the formula as a tree."""
    def nnf(self) -> Formula:
        """The negation normal form (same language)."""
    def simplify(self) -> Formula:
        """A simplified negation normal form (same language)."""

def parse_ltl(text: str) -> Formula:
    """Parse an LTL formula; raises ``ParseError``."""

@final
class Automaton:
    """An ω-automaton over 2^AP with transition-based acceptance and explicit ε-jumps."""

    @staticmethod
    def from_ltl(
        formula: str | Formula,
        construction: Literal["auto", "symmetric", "asymmetric"] = "auto",
        max_states: int = 100000,
        simplify: bool = True,
    ) -> Automaton:
        """Translate an LTL formula into an LDGBA."""
    @staticmethod
    def from_hoa(text: str, index: int | None = None) -> Automaton:
        """Read an automaton in HOA v1/v1.1 format; ``index`` picks one of several."""
    @staticmethod
    def from_hoa_guessing(text: str, index: int | None = None) -> tuple[Automaton, bool]:
        """``from_hoa``, and whether it took an AP named "epsilon" as the ε-jump marker by its name."""
    @staticmethod
    def hoa_count(text: str) -> int:
        """Number of automata in a HOA text."""
    def to_ldgba(self, max_states: int = 100000) -> Automaton:
        """An equivalent LDGBA with one start state, from any acceptance condition."""
    def is_product_ready(self) -> bool:
        """Whether products take the automaton as is (ε-jumps its only choices; else ``to_ldgba()``)."""
    @property
    def aps(self) -> list[str]:
        """AP names; AP i is bit i of a letter."""
    @property
    def num_states(self) -> int:
        """Number of states."""
    @property
    def num_acceptance_sets(self) -> int:
        """Number of acceptance sets."""
    @property
    def num_epsilon_edges(self) -> int:
        """Number of ε-jumps."""
    @property
    def initial_states(self) -> list[int]:
        """Start states."""
    def is_limit_deterministic(self) -> bool:
        """Whether the automaton is structurally limit-deterministic."""
    def deterministic_states(self) -> int:
        """Number of states of the deterministic part, 0 when there is none."""
    def to_ldba(self) -> Automaton:
        """The LDBA baseline: degeneralized to one Büchi set."""
    def to_dra(self, max_states: int = ...) -> Automaton:
        """The DRA baseline: a deterministic Rabin automaton for the same language."""
    def to_hoa(self, epsilon: Literal["fold", "keep"] = "fold") -> str:
        """HOA v1 text."""
    @staticmethod
    def from_json(text: str) -> Automaton:
        """Read the exact JSON form written by :meth:`to_json`; raises ``ValueError``."""
    def to_json(self) -> str:
        """The exact JSON form (every edge and ε-jump in order, the acceptance)."""
    def __eq__(self, value: object, /) -> bool:
        """Equal exact JSON forms (state names are not compared)."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def to_dot(self) -> str:
        """Graphviz DOT text."""
    def accepts(self, prefix: Iterable[_Letter], loop: Iterable[_Letter]) -> bool:
        """Whether the automaton accepts ``prefix · loop^ω``."""
    def edges(self, state: int) -> list[tuple[int, str, list[int]]]:
        """Letter edges of a state as ``(target, guard text, acceptance sets)``."""
    def epsilon_targets(self, state: int) -> list[int]:
        """Targets of the ε-jumps of a state."""

class _TrainParams(TypedDict, total=False):
    """The training parameters of ``param_specs()`` (group "train"), as keywords."""

    episodes: int
    horizon: int
    seed: int
    exploration: _Schedule
    learning_rate: _Schedule
    random_start: bool
    zero_cost_exploration: float
    counterfactual: bool
    counterfactual_cap: int
    q_init: float
    sat_tolerance: float

class _ProductParams(TypedDict, total=False):
    """The product parameters of ``param_specs()`` (group "product"), as keywords."""

    mode: Literal["relaxed", "standard", "plain", "rabin"]
    reward: Literal["lexicographic", "multi-discount", "paper"]
    beta: float
    gamma: float
    gamma_b: float
    r_acc: float
    sat_gamma: float
    sat_gamma_b: float
    hard_penalty: float | None
    max_pairs: int

def param_specs() -> list[dict[str, Any]]:
    """Every parameter: ``name``, ``group`` ("train" or "product"), ``default``, ``range``, ``doc``."""

def check_params(table: Mapping[str, Any], group: Literal["train", "product"] | None = None) -> dict[str, Any]:
    """Check a parameter table and return it complete; raises ``TrainError`` with ``key``."""

def normalize_schedule(
    which: Literal["exploration", "learning_rate"], spec: _Schedule
) -> dict[str, Any]:
    """Check a schedule dict and return it in canonical form; raises ``TrainError``."""

@final
class MDP:
    """A probabilistic labeled MDP (docs/formats.md); immutable."""

    @staticmethod
    def from_json(text: str) -> MDP:
        """Read the JSON schema of docs/formats.md; raises ``MdpError``."""
    @staticmethod
    def from_drn(
        source: str | os.PathLike[str],
        labels: Sequence[str] | None = None,
        declared_labels: Sequence[str] | None = None,
    ) -> MDP:
        """Read Storm's DRN (MDP or DTMC) from a path or the text (a str with a line break)."""
    @staticmethod
    def from_arrays(
        state_choices: npt.NDArray[np.uint64],
        choice_branches: npt.NDArray[np.uint64],
        targets: npt.NDArray[np.uint64],
        probs: npt.NDArray[np.float64],
        choice_actions: npt.NDArray[np.uint32] | None,
        action_strings: Sequence[str],
        labels: Sequence[tuple[str, npt.NDArray[np.uint64]]],
        variables: Sequence[tuple[str, bool, npt.NDArray[np.int64]]],
        keep_labels: Sequence[str] | None = None,
        declared_labels: Sequence[str] | None = None,
    ) -> MDP:
        """Build an MDP from a model's arrays (Storm's sparse matrix, labels, valuations)."""
    @staticmethod
    def from_explicit(
        tra: str | os.PathLike[str],
        lab: str | os.PathLike[str],
        sta: str | os.PathLike[str] | None = None,
        labels: Sequence[str] | None = None,
    ) -> MDP:
        """Read PRISM's explicit ``.tra``/``.lab`` (and optional ``.sta``) files or texts."""
    @staticmethod
    def from_prism(
        path: str | os.PathLike[str], constants: Mapping[str, bool | int | float] | str | None = None
    ) -> MDP:
        """Build a PRISM-language MDP or DTMC with Storm (extra ``prism``)."""
    @staticmethod
    def from_jani(
        path: str | os.PathLike[str], constants: Mapping[str, bool | int | float] | str | None = None
    ) -> MDP:
        """Build a JANI MDP or DTMC with Storm (extra ``prism``)."""
    @staticmethod
    def unicycle_grid(
        map: str, legend: _Legend, start: Sequence[int], refine: int = 1
    ) -> MDP:
        """The paper's unicycle robot; ``start`` is (row, col[, heading]) on the map as written."""
    @staticmethod
    def slippery_grid(
        map: str, legend: _Legend, start: Sequence[int], p: float, refine: int = 1
    ) -> MDP:
        """LCRL's slippery grid (actions right, up, left, down, stay)."""
    @staticmethod
    def csrl_grid(
        map: str, legend: _Legend, start: Sequence[int], p: float, refine: int = 1
    ) -> MDP:
        """csrl's grid (the intended move with ``p``, else a perpendicular one)."""
    @staticmethod
    def region_graph(
        regions: _Legend, edges: Iterable[tuple[str, str]], start: str, success: float = 0.9
    ) -> MDP:
        """Regions with label legends, connected by undirected edges."""
    @staticmethod
    def office(doors_closed: Sequence[str] = ...) -> MDP:
        """The paper's office (docs/reproduction.md case 4)."""
    def to_json(self) -> str:
        """JSON text in the schema of docs/formats.md."""
    @property
    def num_states(self) -> int:
        """Number of states."""
    @property
    def num_choices(self) -> int:
        """Number of (state, action) pairs."""
    @property
    def num_transitions(self) -> int:
        """Number of stored transitions."""
    @property
    def aps(self) -> list[str]:
        """AP names."""
    @property
    def state_names(self) -> list[str]:
        """One name per state."""
    def state_name(self, state: int) -> str:
        """The name of one state (without building the list of every name)."""
    @property
    def action_names(self) -> list[str]:
        """The action alphabet."""
    @property
    def initial_state(self) -> int:
        """The start state."""
    def labels(self, state: int) -> list[tuple[list[str], float]]:
        """The label distribution of a state."""
    def actions(self, state: int) -> list[str]:
        """Names of the actions enabled in a state."""
    def successors(self, state: int, action: str) -> list[tuple[int, float]]:
        """Successors of an action as (state, probability) pairs."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

@final
class RelaxedProduct:
    """The product MDP (docs/learning.md), compiled for learning; immutable."""

    def __copy__(self) -> RelaxedProduct:
        """The product itself (it is immutable)."""
    def __deepcopy__(self, memo: Any, /) -> RelaxedProduct:
        """The product itself (it is immutable)."""

    def __new__(
        cls,
        mdp: MDP,
        automaton: Automaton | None = None,
        *,
        soft: Automaton | None = None,
        hard: str | Formula | Automaton | None = None,
        **params: Unpack[_ProductParams],
    ) -> RelaxedProduct: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]:
        """Pickling stores ``to_json()`` and rebuilds with ``from_json``."""
    def __eq__(self, value: object, /) -> bool:
        """Built from the same MDP, automaton, hard task and parameters."""
    @property
    def params(self) -> dict[str, Any]:
        """Every product parameter (the keywords that rebuild this product)."""
    def to_json(self) -> str:
        """The product's description as JSON text (what policy files store)."""
    @staticmethod
    def from_json(text: str) -> RelaxedProduct:
        """Rebuild a product from ``to_json`` text."""
    @property
    def num_states(self) -> int:
        """Number of product states."""
    @property
    def num_pairs(self) -> int:
        """Number of state-action pairs."""
    @property
    def num_mdp_states(self) -> int:
        """Number of MDP states."""
    @property
    def num_automaton_states(self) -> int:
        """Number of automaton states."""
    @property
    def num_acceptance_sets(self) -> int:
        """Number of acceptance sets."""
    @property
    def mode(self) -> str:
        """"relaxed", "standard" or "plain"."""
    @property
    def reward(self) -> str:
        """"lexicographic", "multi-discount" or "paper"."""
    @property
    def beta(self) -> float:
        """Weight of the violation cost."""
    @property
    def gamma(self) -> float:
        """Discount of non-earning moves."""
    @property
    def gamma_b(self) -> float:
        """Discount of earning moves (multi-discount)."""
    @property
    def r_acc(self) -> float:
        """Accepting reward (paper)."""
    @property
    def mdp(self) -> MDP:
        """The MDP."""
    @property
    def automaton(self) -> Automaton:
        """The automaton."""
    def decode(self, x: int) -> tuple[int, int, int, int]:
        """``(s, label_index, q, frontier)`` of a product state."""
    def encode(self, s: int, label: int, q: int, frontier: int, hard: int = 0) -> int:
        """The product state of its parts."""
    def hard_state(self, x: int) -> int:
        """The hard task's monitor state of a product state."""
    def is_terminal(self, x: int) -> bool:
        """Whether the hard task rejects the label of a product state."""
    @property
    def hard(self) -> Automaton | None:
        """The hard task's monitor, or None."""
    @property
    def hard_penalty(self) -> float | None:
        """Penalty of a hard violation, or None."""
    @property
    def num_hard_states(self) -> int:
        """States of the hard task's monitor (1 without one)."""
    def label_names(self, s: int, label: int) -> list[str]:
        """AP names of a label of an MDP state."""
    def row(self, x: int) -> tuple[int, int]:
        """Offset and length of the Q-row of a product state."""
    def action_info(self, x: int, u: int) -> tuple[str, str | None, int, int]:
        """``(kind, MDP action, edge or ε target, cost)`` of an action."""

@final
class Trainer:
    """One Q-learning run; ``run`` continues it chunk by chunk."""

    def __new__(
        cls,
        product: RelaxedProduct,
        **params: Unpack[_TrainParams],
    ) -> Trainer: ...
    def save_checkpoint(self, path: _Path) -> None:
        """Write the run's complete state atomically; raises ``CheckpointError``."""
    @staticmethod
    def load_checkpoint(path: _Path) -> Trainer:
        """Resume a run from a checkpoint file; raises ``CheckpointError``."""
    def run(self, n: int) -> int:
        """Run up to ``n`` more episodes with the GIL released; returns how many ran."""
    @property
    def q(self) -> npt.NDArray[np.float64]:
        """A copy of the Q-table."""
    @property
    def q_sat(self) -> npt.NDArray[np.float64]:
        """A copy of the satisfaction Q-table of the lexicographic reward (empty otherwise)."""
    @property
    def visits(self) -> npt.NDArray[np.uint32]:
        """A copy of the visit counts."""
    def stats(self, start: int = 0) -> dict[str, np.ndarray]:
        """Per-episode ``return``, ``accepting``, ``violation``, ``rounds`` from ``start`` on."""
    @property
    def steps_done(self) -> int:
        """Steps taken so far."""
    @property
    def updates_done(self) -> int:
        """Q-updates so far (steps plus counterfactual updates)."""
    @property
    def episodes_done(self) -> int:
        """Episodes completed so far."""
    @property
    def finished(self) -> bool:
        """Whether every configured episode has run."""
    @property
    def config(self) -> dict[str, Any]:
        """The hyper-parameters."""
    @property
    def product(self) -> RelaxedProduct:
        """The product being learned on."""
    def greedy_policy(self, seed: int = 0) -> Policy:
        """The greedy policy of the current Q-table."""

@final
class TrainerGroup:
    """Independent runs, one per seed, advanced in parallel."""

    def __new__(
        cls,
        product: RelaxedProduct,
        *,
        seeds: Sequence[int],
        **params: Unpack[_TrainParams],
    ) -> TrainerGroup: ...
    def run(self, n: int, threads: int | None = None) -> int:
        """Run up to ``n`` more episodes of every run; returns the episodes advanced."""
    @property
    def steps_done(self) -> int:
        """Total steps of all runs."""
    @property
    def updates_done(self) -> int:
        """Total Q-updates of all runs."""
    @property
    def episodes_done(self) -> int:
        """Episodes completed by every run."""
    @property
    def finished(self) -> bool:
        """Whether every run has finished."""
    def take_trainers(self) -> list[Trainer]:
        """The runs as separate trainers; the group is empty after."""
    def __len__(self) -> int: ...

@final
class EnvBatch:
    """Episodes of one product stepped together in Rust, each with its own PCG stream."""

    def __new__(
        cls,
        product: RelaxedProduct,
        num_envs: int,
        *,
        random_start: bool = False,
        horizon: int | None = None,
        invalid_action: Literal["wrap", "raise"] = "wrap",
    ) -> EnvBatch: ...
    @property
    def num_envs(self) -> int:
        """Number of episodes."""
    @property
    def max_actions(self) -> int:
        """Size of the action space: the longest row of the product."""
    @property
    def max_labels(self) -> int:
        """Most labels any MDP state has."""
    def states(self) -> npt.NDArray[np.int64]:
        """Current product state of every episode."""
    def masks(self) -> npt.NDArray[np.int8]:
        """Action masks of the current states, one row per episode."""
    def reset(self, i: int, seed: int | None = None) -> int:
        """Restart episode ``i`` (re-seeded when ``seed`` is given); its new state."""
    def step(
        self, actions: npt.NDArray[np.int64], autoreset: bool = True
    ) -> tuple[
        npt.NDArray[np.int64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.int64],
        npt.NDArray[np.int8],
    ]:
        """``(next, reward, cost, discount, earned, round, terminated, truncated, taken,
        masks)`` of one step of every episode."""

@final
class Policy:
    """A deterministic policy on a product."""

    def save(self, path: _Path) -> None:
        """Write the policy file atomically; raises ``PolicyFileError``."""
    @staticmethod
    def load(path: _Path) -> Policy:
        """Read a policy file; raises ``PolicyFileError``."""
    def to_json(self) -> str:
        """The policy file's content."""
    @staticmethod
    def from_json(text: str) -> Policy:
        """Read a policy from ``to_json`` text."""
    @staticmethod
    def from_actions(
        product: RelaxedProduct, actions: npt.NDArray[np.uint32], origin: str = "<actions>"
    ) -> Policy:
        """The policy taking ``actions[x]`` in product state ``x``; raises
        ``PolicyFileError`` (naming `origin`) when the array does not fit the product."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def rollout(self, steps: int, seed: int = 0) -> dict[str, np.ndarray]:
        """Follow the policy from the start state: numpy arrays per step."""
    @property
    def actions(self) -> npt.NDArray[np.uint32]:
        """The action of every product state."""
    @property
    def product(self) -> RelaxedProduct:
        """The product the policy acts on."""
    @property
    def state_names(self) -> list[str]:
        """MDP state names."""
    @property
    def action_names(self) -> list[str]:
        """MDP action names."""
    def label_names(self, s: int, label: int) -> list[str]:
        """AP names of a real label."""
    def step_labels(self, rollout: Mapping[str, Any]) -> list[list[str]]:
        """AP names of the real label at every step of a rollout."""

@final
class Feasibility:
    """max Pr(φ) of an MDP and an automaton, with the scheduler that attains it."""

    @property
    def max_p_phi(self) -> float:
        """max Pr(φ): the midpoint of ``lower`` and ``upper``."""
    @property
    def lower(self) -> float:
        """Sound lower bound on max Pr(φ)."""
    @property
    def upper(self) -> float:
        """Sound upper bound on max Pr(φ)."""
    @property
    def feasible(self) -> bool:
        """Whether some policy satisfies φ with positive probability."""
    @property
    def converged(self) -> bool:
        """Whether the interval iteration reached its precision."""
    @property
    def accepting_mecs(self) -> int:
        """Number of accepting maximal end components."""
    @property
    def product_states(self) -> int:
        """Reachable states of the MDP × automaton product."""
    def policy(self, product: RelaxedProduct) -> Policy:
        """The optimal scheduler as a policy on ``product`` (same MDP and automaton)."""
    def to_dict(self) -> dict[str, Any]:
        """The figures as a JSON-ready dict."""

@final
class Evaluation:
    """Exact figures of a deterministic policy on its product."""

    @property
    def p_accept(self) -> float:
        """Probability of reaching a bottom SCC that sees every acceptance set."""
    @property
    def p_exact(self) -> float:
        """Probability of exact satisfaction (lower bound on Pr(φ))."""
    @property
    def discounted_violation(self) -> float:
        """J_V, paper eq. (7)."""
    @property
    def violation_rate(self) -> float:
        """Long-run average violation cost per step."""
    @property
    def p_hard_violation(self) -> float:
        """Probability of violating the hard task."""
    @property
    def value(self) -> float:
        """Discounted training return from the start."""
    @property
    def states(self) -> int:
        """States of the induced Markov chain."""
    @property
    def residual(self) -> float:
        """Largest last-sweep change of the iterative solves."""
    @property
    def bsccs(self) -> list[dict[str, Any]]:
        """The bottom SCCs of the induced chain."""
    def to_dict(self) -> dict[str, Any]:
        """The headline figures as a JSON-ready dict."""

@final
class Guidance:
    """Theorem 1 parameter guidance for a product."""

    @property
    def ratio(self) -> float:
        """The current r_acc/β as the theorem reads it."""
    @property
    def gamma(self) -> float:
        """The discount γ."""
    @property
    def worst_case(self) -> dict[str, Any]:
        """Worst-case bounds over all policies."""
    @property
    def witness(self) -> dict[str, Any] | None:
        """Bounds of the witness policy, if one was given."""
    def explain(self) -> str:
        """A human-readable account of the bounds and which one binds."""

def feasibility(
    mdp: MDP,
    automaton: Automaton,
    *,
    hard: str | Formula | Automaton | None = None,
    epsilon: float = ...,
    max_states: int = ...,
) -> Feasibility:
    """max Pr(φ) over all policies (maximal end components, interval iteration)."""

def feasibility_of(
    product: RelaxedProduct,
    *,
    epsilon: float = ...,
    max_states: int = ...,
) -> Feasibility:
    """``feasibility`` of the product's MDP, automaton and hard task, without copying the MDP."""

def evaluate(
    product: RelaxedProduct,
    policy: Policy,
    *,
    tolerance: float = 1e-14,
    max_states: int = ...,
    max_sweeps: int = 2000000,
) -> Evaluation:
    """Exact evaluation of ``policy`` on ``product``."""

def compare_optimum(
    product: RelaxedProduct,
    policy: Policy | None = None,
    q: npt.NDArray[np.float64] | None = None,
    *,
    tolerance: float = 1e-10,
) -> dict[str, Any]:
    """A policy (or a Q-table's greedy policy) against the optimum of the training objective."""

def optimal_policy(
    product: RelaxedProduct, *, tolerance: float = 1e-10, learned: bool = False
) -> Policy:
    """An optimal policy of the product's training objective (value iteration); with the
    lexicographic reward and ``learned=True``, of the learner's discounted stand-in for it."""

def least_violation(
    product: RelaxedProduct,
    *,
    tolerance: float = 1e-10,
    epsilon: float = ...,
    max_states: int = ...,
    max_sweeps: int = 1000000,
) -> dict[str, Any]:
    """The exact least-violation optimum: max Pr(relaxed acceptance), then the least
    long-run violation rate among the policies attaining it; a dict (docs/objective.md)."""

def guidance(product: RelaxedProduct, witness: Policy | None = None) -> Guidance:
    """Theorem 1 bounds on r_acc/β and γ."""

def export_mdp(mdp: MDP, format: Literal["drn", "prism"] = "drn") -> dict[str, Any]:
    """The MDP with labels folded into the state, for Storm."""

def export_product(
    product: RelaxedProduct, format: Literal["drn", "prism"] = "drn", *, max_states: int = ...
) -> dict[str, Any]:
    """The reachable product with reward and cost models, for Storm."""

def lcrl_bench_grid(size: int, slip: float = 0.1) -> MDP:
    """The LCRL-compatible slippery benchmark grid; raises ``MdpError`` for size < 3."""
