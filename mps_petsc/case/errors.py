"""A case file's errors: CaseError, one line naming the file and the dotted key at fault."""
import re


class CaseError(Exception):
    """A problem with a case file or a --set override; str(e) is one line."""

    def __init__(self, path, key, why):
        # keep args == (path, key, why) so the error survives pickling (MPI ranks)
        super().__init__(path, key, why)
        self.path = str(path)
        self.key = key
        # one line whatever the OS or tomllib said, so logs stay greppable
        self.why = re.sub(r"\s*\n\s*", " ", str(why)).strip()

    def __str__(self):
        return f"{self.path}: {self.key}: {self.why}"


class Invalid(Exception):
    """Raised deep in the checks; load_case adds the path and makes a CaseError."""

    def __init__(self, key, why):
        super().__init__(key, why)
        self.key, self.why = key, why


def fail(key, why):
    raise Invalid(key, why)
