"""The parts the case schema (case/schema.py) is written in: a Key's type, default and check, an array
of tables, a section whose keys depend on its kind, and the checks of a value (a range, a choice, a
pattern) that print themselves the way the messages read."""
import math
import re
from typing import NamedTuple


REQUIRED = type("Required", (), {"__repr__": lambda self: "REQUIRED"})()


class Key(NamedTuple):
    type: object              # float, int, str, bool, or Tables(...)
    default: object = REQUIRED
    check: object = None      # callable(value) -> None, or why it is wrong


class Tables(NamedTuple):
    """An array of tables ([[probes.pressure]]), each checked against `item`."""
    item: dict


class Variant(NamedTuple):
    """A section whose keys depend on the value of one of its keys (scene.kind)."""
    on: str
    kinds: dict               # value of `on` -> {key: Key}


class Range:
    """An interval written the way the messages print it:
    '> 0', '>= 1', '(0, 1)', '[1.0, 10.0]', '(0, 1]'."""

    def __init__(self, spec, below=""):
        self.spec, self.below = spec, below      # `below`: hint when under the low end
        if m := re.fullmatch(r"(>=?)\s*(\S+)", spec):
            self.lo, self.lo_open = float(m[2]), m[1] == ">"
            self.hi, self.hi_open = math.inf, False
        elif m := re.fullmatch(r"([\[(])\s*([^,]+?)\s*,\s*([^\])]+?)\s*([\])])", spec):
            self.lo, self.lo_open = float(m[2]), m[1] == "("
            self.hi, self.hi_open = float(m[3]), m[4] == ")"
        else:
            raise ValueError(f"bad range {spec!r}")

    def __call__(self, v):
        low = v < self.lo or (self.lo_open and v == self.lo)
        high = v > self.hi or (self.hi_open and v == self.hi)
        if not (low or high):
            return None
        how = self.spec if self.spec[0] == ">" else "in " + self.spec
        hint = f" ({self.below})" if low and self.below else ""
        return f"must be {how}, got {v!r}{hint}"


class OneOf:
    def __init__(self, *choices):
        self.choices = choices

    def __call__(self, v):
        if v not in self.choices:
            return f"must be one of {', '.join(map(repr, self.choices))}, got {v!r}"
        return None


class Matches:
    def __init__(self, pattern, why):
        self.pattern, self.why = pattern, why

    def __call__(self, v):
        if not re.fullmatch(self.pattern, v):
            return f"must match {self.pattern} ({self.why}), got {v!r}"
        return None

