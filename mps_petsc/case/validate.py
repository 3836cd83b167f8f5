"""Checking a raw case (the parsed TOML) against SCHEMA: types, finiteness, ranges, unknown and
missing keys, defaults filled in; then the CROSS_CHECKS on the filled-in case."""
import difflib
import math

from .cross_checks import CROSS_CHECKS
from .errors import fail
from .keys import REQUIRED, Key, OneOf, Tables, Variant
from .schema import SCHEMA


TYPE_NAMES = {bool: "boolean", int: "integer", float: "float", str: "string",
              list: "array", dict: "table"}
EXPECTED = {float: "a number", int: "an integer", str: "a string", bool: "a boolean"}


def _show(v):
    """A value as TOML would write it, cut short so the message stays one line."""
    text = ("true" if v else "false") if isinstance(v, bool) else repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _expected(what, v):
    name = TYPE_NAMES.get(type(v), type(v).__name__)   # TOML dates fall through
    return f"expected {what}, got {name} {_show(v)}"


def unknown(name, known, what="key"):
    close = difflib.get_close_matches(name, list(known), n=1)
    return f"unknown {what}" + (f" (did you mean {close[0]!r}?)" if close else "")


def _value(spec, v, key):
    """Check one value's type, finiteness and range; return it normalised."""
    t = spec.type
    if isinstance(t, Tables):
        if not isinstance(v, list):
            fail(key, _expected("an array of tables", v))
        out = []
        for i, entry in enumerate(v):
            if not isinstance(entry, dict):
                fail(f"{key}[{i}]", _expected("a table", entry))
            out.append(_table(t.item, entry, f"{key}[{i}]"))
        return out
    if t is float:
        # bool is an int in Python but not a number in TOML; an int is fine
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            fail(key, _expected("a number", v))
        try:
            v = float(v)
        except OverflowError:                    # an int beyond any float
            v = math.inf
        if not math.isfinite(v):
            fail(key, f"must be finite, got {v!r}")
    elif t is int:
        if isinstance(v, bool) or not isinstance(v, int):
            fail(key, _expected("an integer", v))
    elif not isinstance(v, t):
        fail(key, _expected(EXPECTED[t], v))
    if spec.check is not None and (why := spec.check(v)):
        fail(key, why)
    return v


def _table(keys, raw, where):
    """Check a table against {key: Key}: no strangers, required keys present,
    defaults filled in."""
    for k in raw:
        if k not in keys:
            fail(f"{where}.{k}", unknown(k, keys))
    out = {}
    for k, spec in keys.items():
        if k in raw:
            out[k] = _value(spec, raw[k], f"{where}.{k}")
        elif spec.default is REQUIRED:
            fail(f"{where}.{k}", "required")
        else:
            out[k] = _value(spec, spec.default, f"{where}.{k}")   # fresh copy, floats
    return out


def _variant_key(spec):
    return Key(str, REQUIRED, OneOf(*spec.kinds))


def _variant(spec, raw, where):
    """The kind first, since it decides which other keys belong."""
    on = spec.on
    kind = _table({on: _variant_key(spec)}, {on: raw[on]} if on in raw else {}, where)[on]
    keys = {on: _variant_key(spec), **spec.kinds[kind]}
    for k in raw:
        if k not in keys and any(k in other for other in spec.kinds.values()):
            fail(f"{where}.{k}", f"not a key of {where} {on} {kind!r}")
    return _table(keys, raw, where)


def section_keys(spec):
    """Every key a section can hold (for a Variant: of any kind)."""
    if isinstance(spec, Variant):
        return {spec.on: _variant_key(spec)} | {k: v for keys in spec.kinds.values()
                                                for k, v in keys.items()}
    return spec


def validate(raw):
    """The filled-in case: every section and key checked, defaults in, then the cross-checks."""
    for name in raw:
        if name not in SCHEMA:
            fail(name, unknown(name, SCHEMA, "section"))
    case = {}
    for name, spec in SCHEMA.items():
        section = raw.get(name)
        if section is None:
            needed = isinstance(spec, Variant) or any(k.default is REQUIRED for k in spec.values())
            if needed:
                fail(name, f"required (the [{name}] section is missing)")
            section = {}
        elif not isinstance(section, dict):
            fail(name, _expected("a table", section))
        case[name] = (_variant if isinstance(spec, Variant) else _table)(spec, section, name)
    for check in CROSS_CHECKS:
        check(case)
    return case
