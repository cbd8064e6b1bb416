"""Type stubs of the Rust extension ``ldgba_rl._ldgba`` (hand-written, keep in step)."""

from collections.abc import Iterable
from typing import Literal, TypeAlias, final

__version__: str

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
    """A letter names an AP the automaton does not know."""

    ap: str
    """The unknown name."""
    aps: list[str]
    """The automaton's APs."""

@final
class Formula:
    """An immutable LTL formula, compared and hashed by its printed text."""

    def __new__(cls, text: str) -> Formula: ...
    def __eq__(self, other: object) -> bool: ...
    def __ne__(self, other: object) -> bool: ...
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
    def from_hoa(text: str) -> Automaton:
        """Read one automaton in HOA v1 format; raises ``HoaError``."""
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
    def to_hoa(self, epsilon: Literal["fold", "keep"] = "fold") -> str:
        """HOA v1 text."""
    def to_dot(self) -> str:
        """Graphviz DOT text."""
    def accepts(self, prefix: Iterable[_Letter], loop: Iterable[_Letter]) -> bool:
        """Whether the automaton accepts ``prefix · loop^ω``."""
    def edges(self, state: int) -> list[tuple[int, str, list[int]]]:
        """Letter edges of a state as ``(target, guard text, acceptance sets)``."""
    def epsilon_targets(self, state: int) -> list[int]:
        """Targets of the ε-jumps of a state."""
