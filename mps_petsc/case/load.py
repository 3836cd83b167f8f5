"""Case files: TOML, checked against SCHEMA when loaded.

A typo or an impossible value should stop a run before any particle exists,
and the message should name the file and the dotted key at fault, e.g.
``cases/dam_break.toml: mps.beta: must be in (0, 1), got 1.2``.

The per-key rules live in the one table SCHEMA (case/schema.py); the few rules that
relate several keys are the CROSS_CHECKS (case/cross_checks.py).
"""
import tomllib

from . import presets, schemes
from .errors import CaseError, Invalid, fail
from .schema import SCHEMA
from .validate import section_keys, unknown, validate

__all__ = ["CaseError", "complete", "load_case", "parse_override"]


def parse_override(text):
    """'time.dt=0.001' -> ('time', 'dt', 0.001). The value is read as TOML,
    else kept as a plain string (so gradient=seed needs no quotes)."""
    name, eq, value = text.partition("=")
    section, dot, key = name.strip().partition(".")
    section, key, value = section.strip(), key.strip(), value.strip()
    if not (eq and dot and section and key):
        raise CaseError("<command line>", f"--set {text}",
                        "expected section.key=value, e.g. time.dt=0.001")
    try:
        parsed = tomllib.loads("v = " + value)
        # anything beyond one value (e.g. an embedded newline) is not a TOML value
        if parsed.keys() == {"v"}:
            value = parsed["v"]
    except tomllib.TOMLDecodeError:
        pass
    return section, key, value


def _apply_override(raw, section, key, value):
    where = f"--set {section}.{key}"
    if section not in SCHEMA:
        fail(where, unknown(section, SCHEMA, "section"))
    known = section_keys(SCHEMA[section])
    if key not in known:
        fail(where, unknown(key, known))
    target = raw.setdefault(section, {})
    if isinstance(target, dict):   # else the file's own error is reported by validate
        target[key] = value


def load_case(path, overrides=()):
    """Read, override and check a case file; return a nested dict with every
    default filled in. Raises CaseError for any problem."""
    if isinstance(overrides, str):     # a lone "--set" string, not its characters
        overrides = (overrides,)
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except OSError as e:
        raise CaseError(path, "-", f"cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise CaseError(path, "-", f"not UTF-8 text ({e.reason} at byte {e.start})") from None
    except tomllib.TOMLDecodeError as e:
        raise CaseError(path, "-", str(e)) from None
    try:
        explicit = set()
        for text in overrides:
            try:
                section, key, value = parse_override(text)
            except CaseError as e:
                fail(e.key, e.why)
            _apply_override(raw, section, key, value)
            explicit.add((section, key))
        case = complete(raw)
        presets.scale_dt(case, explicit)
        return case
    except Invalid as e:
        raise CaseError(path, e.key, e.why) from None


def complete(raw):
    """The case with the preset's and the scheme's keys where raw has none (under the file's keys and
    --set), then every default, checked (Invalid if not). raw is filled in place."""
    presets.fill(raw)
    schemes.fill(raw, {k: SCHEMA["mps"][k].default for k in ("re_density", "re_laplacian")})
    return validate(raw)
