"""What the probe and snapshot writers share: the check of names that become HDF5 links, and closing
the file at the end of a `with` block."""


def _check_name(name: str, what: str):
    # names become HDF5 link names: '/' would silently create subgroups
    if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
        raise ValueError(f"invalid {what} name {name!r}")


class _Closing:
    """`with Writer(...) as w:` closes the file however the block ends."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
