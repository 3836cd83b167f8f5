"""Numpy-aware JSON, and HDF5 attributes that hold it: dicts, lists, tuples and None as JSON strings,
decoded back exactly."""

from __future__ import annotations

import json
import os

import numpy as np

# Root attribute listing which attributes were JSON-encoded, so decoding is exact
# (a user string that happens to look like JSON stays a string).
_JSON_KEYS = "__json_keys__"


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _dumps(obj, **kw) -> str:
    return json.dumps(obj, default=_json_default, **kw)


def set_attrs(h5obj, attrs: dict):
    """dict/list/tuple/None -> JSON string (recorded in __json_keys__); scalars, str, arrays as-is."""
    json_keys = set(json.loads(h5obj.attrs.get(_JSON_KEYS, "[]")))
    for key, val in attrs.items():
        if key == _JSON_KEYS:
            raise ValueError(f"attribute name {key!r} is reserved")
        if isinstance(val, (dict, list, tuple)) or val is None:
            h5obj.attrs[key] = _dumps(val)
            json_keys.add(key)
        else:
            if isinstance(val, os.PathLike):
                val = os.fspath(val)
            h5obj.attrs[key] = val
            json_keys.discard(key)
    h5obj.attrs[_JSON_KEYS] = _dumps(sorted(json_keys))


def get_attrs(h5obj) -> dict:
    json_keys = set(json.loads(h5obj.attrs.get(_JSON_KEYS, "[]")))
    out = {}
    for key, val in h5obj.attrs.items():
        if key == _JSON_KEYS:
            continue
        if isinstance(val, bytes):
            val = val.decode("utf-8")
        if key in json_keys:
            val = json.loads(val)
        elif isinstance(val, np.generic):
            val = val.item()  # plain Python scalars for the caller
        out[key] = val
    return out
