"""LTL formulas in Spot's syntax, parsed with Spot's precedence, rendered for Storm.

The manifest stores every formula in Spot's syntax.  Storm's property parser has a different
precedence (``GF "a" & FG "b"`` is read by Storm as ``G F ("a" & F G "b")``) and lacks some
operators (``R``, ``W``, ``M``, ``xor``, ``<->``), so :func:`to_storm` writes every operator
fully parenthesised and desugars the missing ones.

Spot's precedence, lowest first: ``<->`` and ``->`` (right-associative), ``|``, ``xor``
(``^``), ``&``, then the binary temporal operators ``U R W M`` (right-associative), then the
unary ``! X F G``.  An identifier such as ``GFp`` or ``Xp`` is, as in Spot, a run of unary
temporal operators followed by an atomic proposition; APs that start with an upper-case
``F``, ``G`` or ``X`` (or contain other characters) must be double-quoted, e.g. ``"Goal"``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Union

__all__ = ["Node", "parse", "to_storm", "to_spot", "aps"]


@dataclass(frozen=True)
class Node:
    op: str  # "ap", "true", "false", "!", "X", "F", "G", "&", "|", "->", "<->", "xor", "U", "R", "W", "M"
    args: tuple["Node", ...] = ()
    name: str = ""


Tree = Union[Node]

_TOKEN = re.compile(
    r"\s*(?:(?P<quoted>\"[^\"]*\")|(?P<ident>[A-Za-z_][A-Za-z0-9_.']*)|"
    r"(?P<op><->|<=>|->|=>|\|\||&&|[!()&|^~\[\]]))"
)
_BINARY_TEMPORAL = {"U", "R", "W", "M"}
_UNARY = {"!": "!", "~": "!", "X": "X", "F": "F", "G": "G"}


def _tokens(text: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise ValueError(f"cannot read the formula {text!r} at column {pos + 1}")
        pos = m.end()
        if m.group("quoted"):
            out.append(("ap", m.group("quoted")[1:-1]))
        elif m.group("ident"):
            word = m.group("ident")
            if word in ("true", "1"):
                out.append(("true", word))
            elif word in ("false", "0"):
                out.append(("false", word))
            elif word in _BINARY_TEMPORAL or word == "xor":
                out.append(("bin", word))
            else:
                # Spot: a leading run of F/G/X letters is a run of unary operators.
                run = re.match(r"[FGX]*", word).group(0)  # type: ignore[union-attr]
                rest = word[len(run):]
                if run and (rest == "" or not rest[0].isupper()):
                    out.extend(("un", c) for c in run)
                    if rest:
                        out.append(("ap", rest))
                else:
                    out.append(("ap", word))
        else:
            op = m.group("op")
            op = {"<=>": "<->", "=>": "->", "||": "|", "&&": "&", "^": "xor", "~": "!"}.get(op, op)
            if op in ("(", ")", "[", "]"):
                out.append(("paren", {"[": "(", "]": ")"}.get(op, op)))
            elif op == "!":
                out.append(("un", "!"))
            else:
                out.append(("bin", op))
    return out


class _Parser:
    # Binding power of the binary operators (higher binds tighter) and associativity.
    LEVELS = [({"<->", "->"}, "right"), ({"|"}, "left"), ({"xor"}, "left"), ({"&"}, "left"),
              (_BINARY_TEMPORAL, "right")]

    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = _tokens(text)
        self.i = 0

    def peek(self) -> tuple[str, str] | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self) -> tuple[str, str]:
        tok = self.peek()
        if tok is None:
            raise ValueError(f"unexpected end of the formula {self.text!r}")
        self.i += 1
        return tok

    def parse(self) -> Node:
        node = self.level(0)
        if self.peek() is not None:
            raise ValueError(f"unexpected {self.peek()[1]!r} in the formula {self.text!r}")  # type: ignore[index]
        return node

    def level(self, k: int) -> Node:
        if k == len(self.LEVELS):
            return self.unary()
        ops, assoc = self.LEVELS[k]
        left = self.level(k + 1)
        while True:
            tok = self.peek()
            if tok is None or tok[0] != "bin" or tok[1] not in ops:
                return left
            self.take()
            if assoc == "right":
                right = self.level(k)
                return Node(tok[1], (left, right))
            right = self.level(k + 1)
            left = Node(tok[1], (left, right))

    def unary(self) -> Node:
        tok = self.take()
        kind, val = tok
        if kind == "un":
            return Node(_UNARY[val], (self.unary(),))
        if kind == "ap":
            return Node("ap", name=val)
        if kind in ("true", "false"):
            return Node(kind)
        if tok == ("paren", "("):
            node = self.level(0)
            if self.take() != ("paren", ")"):
                raise ValueError(f"missing ')' in the formula {self.text!r}")
            return node
        raise ValueError(f"unexpected {val!r} in the formula {self.text!r}")


def parse(text: str) -> Node:
    """Parse a formula in Spot's syntax."""
    return _Parser(text).parse()


def aps(node: Node) -> set[str]:
    """The atomic propositions of a formula."""
    if node.op == "ap":
        return {node.name}
    out: set[str] = set()
    for a in node.args:
        out |= aps(a)
    return out


def to_storm(node: Node | str) -> str:
    """The formula in Storm's property syntax, every operator parenthesised, APs quoted."""
    n = parse(node) if isinstance(node, str) else node
    op = n.op
    if op == "ap":
        return f'"{n.name}"'
    if op in ("true", "false"):
        return op
    if op in ("!", "X", "F", "G"):
        return f"({op} {to_storm(n.args[0])})"
    a, b = (to_storm(x) for x in n.args)
    if op in ("&", "|", "U"):
        return f"({a} {op} {b})"
    if op == "->":
        return f"((!{a}) | {b})"
    if op == "<->":
        return f"(({a} & {b}) | ((!{a}) & (!{b})))"
    if op == "xor":
        return f"(({a} & (!{b})) | ((!{a}) & {b}))"
    if op == "R":  # a R b = !(!a U !b)
        return f"(!((!{a}) U (!{b})))"
    if op == "W":  # a W b = (a U b) | G a
        return f"(({a} U {b}) | (G {a}))"
    if op == "M":  # a M b = b U (a & b)
        return f"({b} U ({a} & {b}))"
    raise ValueError(f"unknown operator {op}")


def to_spot(node: Node | str) -> str:
    """The formula in Spot's syntax, fully parenthesised, APs quoted."""
    n = parse(node) if isinstance(node, str) else node
    if n.op == "ap":
        return f'"{n.name}"'
    if n.op in ("true", "false"):
        return n.op
    if len(n.args) == 1:
        return f"({n.op} {to_spot(n.args[0])})"
    return f"({to_spot(n.args[0])} {n.op} {to_spot(n.args[1])})"
