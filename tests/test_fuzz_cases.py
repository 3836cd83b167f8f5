"""Property-based: mutated copies of the shipped cases (keys dropped or renamed, values of the wrong
type, NaN/inf/negative/zero/huge/tiny numbers, random strings, extra keys and sections, corrupted
text) either load as a valid case or fail with one line naming the file and a key; `check`
in-process and a few `run`s exit 0 (or 3, a run that went wrong) or 2 with one line and nothing written.
Derandomized and bounded so that the file runs in well under a minute."""
import glob
import json
import math
import os
import re
import tempfile
import tomllib

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from conftest import CASES, mps_flume
from mps_petsc.app import cli
from mps_petsc.case import budget
from mps_petsc.case.errors import CaseError
from mps_petsc.case.load import load_case
from mps_petsc.case.schema import SCHEMA

SHIPPED = sorted(glob.glob(os.path.join(CASES, "*.toml")))
# the same cases made coarse, for the runs of the command line: (file, l0, dt)
COARSE = {"dam_break.toml": (0.146 / 8, 0.0005), "hydrostatic.toml": (0.05, 0.002),
          "flume_s30_T10.toml": (0.1, 0.01), "flume_s50_T20.toml": (0.1, 0.01)}
FUZZ = settings(max_examples=150, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------- writing TOML back

def _key(k):
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)          # JSON's escapes are TOML basic-string escapes
    if isinstance(v, list):
        return "[" + ", ".join(map(_value, v)) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    return str(v)


def dumps(raw):
    """TOML text of a case dict: scalars first, then [sections] and their [[arrays of tables]]."""
    lines = [f"{_key(k)} = {_value(v)}" for k, v in raw.items() if not isinstance(v, dict)]
    for name, table in raw.items():
        if not isinstance(table, dict):
            continue
        lines.append(f"[{_key(name)}]")
        arrays = {k: v for k, v in table.items() if isinstance(v, list) and v and all(isinstance(e, dict) for e in v)}
        lines += [f"{_key(k)} = {_value(v)}" for k, v in table.items() if k not in arrays]
        for k, entries in arrays.items():
            for e in entries:
                lines.append(f"[[{_key(name)}.{_key(k)}]]")
                lines += [f"{_key(a)} = {_value(b)}" for a, b in e.items()]
    return "\n".join(lines) + "\n"


def test_dumps_round_trips_every_shipped_case():
    for path in SHIPPED:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
        assert tomllib.loads(dumps(raw)) == raw, path


# ---------------------------------------------------------------- mutations

BAD_NUMBERS = [math.nan, math.inf, -math.inf, -1.0, 0.0, -0.0, 1e-300, 1e300, 2**70]
WRONG_TYPES = ["abc", "", True, [], [1, 2], {}, {"a": 1}, "0.1"]


def leaves(raw):
    """Paths to every value: (section, key) and (section, key, index, field) for probe tables."""
    out = []
    for s, table in raw.items():
        if isinstance(table, dict):
            for k, v in table.items():
                if isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
                    out += [(s, k, i, f) for i, e in enumerate(v) for f in e]
                else:
                    out.append((s, k))
    return out


def _get_parent(raw, path):
    node = raw
    for p in path[:-1]:
        node = node[p]
    return node


@st.composite
def value_for(draw, old, coarse):
    """A replacement for the value `old`: bad numbers, wrong types, random text, or (for numbers) a
    scaled copy. `coarse`: only values that cannot make a case fine enough to be slow to build."""
    pools = [st.sampled_from(BAD_NUMBERS), st.sampled_from(WRONG_TYPES),
             st.text(max_size=8), st.integers(-3, 3)]
    if isinstance(old, (int, float)) and not isinstance(old, bool):
        pools.append(st.sampled_from([0.5, 2.0]).map(lambda f: old * f))
    if not coarse:
        pools += [st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**64, 2**64)]
    return draw(st.one_of(pools))


HOSTILE = ["drop", "rename", "value", "value", "value", "extra key", "extra section", "drop section"]


@st.composite
def mutated(draw, raw, coarse=False, ops=HOSTILE):
    """1 to 3 mutations of the case dict; "scale" (x0.5 or x2 of a number) mostly keeps it valid."""
    raw = json.loads(json.dumps(raw, default=str))          # a deep copy (values are plain)
    for _ in range(draw(st.integers(1, 3))):
        paths = leaves(raw)
        op = draw(st.sampled_from(ops))
        if op == "scale":
            numbers = [p for p in paths if type(_get_parent(raw, p)[p[-1]]) in (int, float)]
            if numbers:
                p = draw(st.sampled_from(numbers))
                parent = _get_parent(raw, p)
                parent[p[-1]] = type(parent[p[-1]])(parent[p[-1]] * draw(st.sampled_from([0.5, 2])))
        elif op in ("drop", "rename", "value") and paths:
            path = draw(st.sampled_from(paths))
            parent = _get_parent(raw, path)
            if op == "drop":
                del parent[path[-1]]
            elif op == "rename":
                new = draw(st.sampled_from([path[-1] + "s", path[-1][:-1], path[-1].upper(),
                                            path[-1].replace("_", "")]))
                parent[new] = parent.pop(path[-1])
            else:
                parent[path[-1]] = draw(value_for(parent[path[-1]], coarse))
        elif op == "extra key":
            section = draw(st.sampled_from(sorted(raw) + ["mps", "time"]))
            if isinstance(raw.setdefault(section, {}), dict):
                raw[section][draw(st.sampled_from(["speed", "dtt", "betta", "x"]))] = draw(value_for(1.0, coarse))
        elif op == "extra section":
            raw[draw(st.sampled_from(["tme", "solvers", "extra", "physic"]))] = {"a": 1}
        elif raw:
            del raw[draw(st.sampled_from(sorted(raw)))]
    return raw


# every (section, key) of the schema, of every scene kind
SCHEMA_KEYS = sorted({(s, k) for s, spec in SCHEMA.items()
                      for keys in (spec.kinds.values() if hasattr(spec, "kinds") else [spec])
                      for k in keys} | {("scene", "kind")})


def _raw(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def _coarse_raw(name):
    raw = _raw(os.path.join(CASES, name))
    l0, dt = COARSE[name]
    raw["particles"]["l0"], raw["time"]["dt"] = l0, dt
    raw.setdefault("output", {})["interval"] = 10 * dt
    return raw


def assert_one_line(e, path, raw):
    section, what = re.sub(r"[\[.].*", "", e.key), " ".join(e.why.split()[:2])
    event(f"error on {section}: {what}")
    assert str(e) == f"{path}: {e.key}: {e.why}" and "\n" not in str(e)
    assert e.key and e.why
    head = re.split(r"[.\[]", e.key.removeprefix("--set "))[0]
    # "-" for the file itself (unreadable, not TOML); else a section of the schema or of the file,
    # or of a --set override
    assert e.key == "-" or head in SCHEMA or head in raw, e.key


# ---------------------------------------------------------------- load_case

@FUZZ
@given(data=st.data(), path=st.sampled_from(SHIPPED))
def test_mutated_case_loads_or_names_a_key(data, path):
    raw = data.draw(mutated(_raw(path)))
    with tempfile.TemporaryDirectory() as d:
        file = os.path.join(d, "case.toml")
        text = dumps(raw)
        if data.draw(st.integers(0, 4), label="corrupt the text") == 0:
            at = data.draw(st.integers(0, len(text)))
            text = text[:at] + data.draw(st.sampled_from(["=", "[", "\"", "]]", "\n=", "#"])) + text[at:]
        with open(file, "w") as f:
            f.write(text)
        try:
            raw = tomllib.loads(text)         # what the file now holds (the corruption may move keys)
        except tomllib.TOMLDecodeError:
            raw = {}                          # then only "-" may be named
        try:
            case = load_case(file)
        except CaseError as e:
            assert_one_line(e, file, raw)
            return
    event("loads")
    # a case that loads is complete and finite: every float is a real number, the estimate exists
    for section, table in case.items():
        for k, v in table.items():
            if isinstance(v, float):
                assert math.isfinite(v), (section, k)
    c = budget.counts(case)
    assert c["fluid"] > 0 and c["particles"] > c["fluid"] and budget.steps(case) >= 1


@FUZZ
@given(data=st.data(), path=st.sampled_from(SHIPPED))
def test_mutated_overrides_load_or_name_a_key(data, path):
    """--set with random keys and values of any kind: the same guarantee."""
    raw = _raw(path)
    sets = []
    for _ in range(data.draw(st.integers(1, 3))):
        section, key = data.draw(st.sampled_from(SCHEMA_KEYS))
        key = data.draw(st.sampled_from([key] * 4 + [key + "x", "nokey"]))
        value = data.draw(value_for(raw.get(section, {}).get(key, 1.0), False))
        sets.append(f"{section}.{key}={_value(value)}")
    try:
        load_case(path, sets)
        event("loads")
    except CaseError as e:
        assert_one_line(e, path, raw)


# ---------------------------------------------------------------- the command line

def _settings(n):
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def _case_file(d, data, name, scales):
    """A drawn mutation of the coarse case `name` (`scales`: weight of the valid "scale" mutation), in d."""
    raw = data.draw(mutated(_coarse_raw(name), coarse=True, ops=HOSTILE + ["scale"] * scales))
    file = os.path.join(d, "case.toml")
    with open(file, "w") as f:
        f.write(dumps(raw))
    return file


def _one_line_error(err, file):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {file}: "), err


def test_check_in_process_exits_0_or_2_with_one_line(capsys):
    outcomes = []

    @_settings(40)
    @given(data=st.data(), name=st.sampled_from(sorted(COARSE)))
    def one(data, name):
        with tempfile.TemporaryDirectory() as d:
            file = _case_file(d, data, name, 4)
            capsys.readouterr()
            rc = cli.main(["check", file])
            out, err = capsys.readouterr()
            assert os.listdir(d) == ["case.toml"]
        outcomes.append(rc)
        if rc == 0:
            assert "particles" in out and "memory" in out and err == ""
        else:
            assert rc == 2 and out == "" and "Traceback" not in err
            _one_line_error(err, file)

    one()
    assert outcomes.count(0) >= 5 and outcomes.count(2) >= 5, outcomes


def test_run_exits_0_3_or_2_with_nothing_written():
    """A few real runs of two steps; mostly scaled (valid) cases, so that both outcomes occur."""
    outcomes = []

    @_settings(6)
    @given(data=st.data(), name=st.sampled_from(sorted(COARSE)))
    def one(data, name):
        with tempfile.TemporaryDirectory() as d:
            file, out = _case_file(d, data, name, 12), os.path.join(d, "out")
            r = mps_flume("run", file, "--out", out, "--end-time", str(2 * COARSE[name][1]))
            outcomes.append(r.returncode)
            assert "Traceback" not in r.stderr, r.stderr
            if r.returncode == 2:
                _one_line_error(r.stderr, file)
                assert os.listdir(d) == ["case.toml"]
            else:
                assert r.returncode in (0, 3), r.stderr
                with open(os.path.join(out, "summary.json")) as f:
                    assert json.load(f)["status"] == ("ok" if r.returncode == 0 else "failed")

    one()
    assert 0 in outcomes and 2 in outcomes, outcomes
