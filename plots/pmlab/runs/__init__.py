"""The experiments that are not sweeps, registered by name with
@experiment(group) (pmlab.experiments), one module a group."""
from . import paper, cache, accuracy, libraries, performance, scale  # noqa: F401
