"""ldgba-rl: LTL to limit-deterministic generalized Büchi automata (LDGBA).

The work is done by the Rust extension ``ldgba_rl._ldgba``; this package is its public face.
"""

from ldgba_rl._ldgba import (
    Automaton,
    Formula,
    HoaError,
    LdgbaError,
    ParseError,
    StateLimitError,
    TranslateError,
    UnknownApError,
    __version__,
    parse_ltl,
)

__all__ = [
    "Automaton",
    "Formula",
    "HoaError",
    "LdgbaError",
    "ParseError",
    "StateLimitError",
    "TranslateError",
    "UnknownApError",
    "__version__",
    "parse_ltl",
]
