"""The error of a run that went wrong; raised by the step and by the checkpoint writer."""


class RunError(RuntimeError):
    """A run that went wrong (divergence, NaN, particle out of the domain): says where and when."""
