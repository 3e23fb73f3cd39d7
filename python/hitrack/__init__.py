"""hitrack: hierarchical tracking control with arbitrary task dimensions.

The C++ core (``hitrack._hitrack``) with numpy in and out: robot models, tasks,
references, the truncated dynamically consistent hierarchy (eqs. 5-15), the
control laws (20) and (22), the baseline of [13], simulation and scenario
files; and, in Python, sweeps over scenario variants (``hitrack.sweep``) and
logs as pandas data frames (``RunResult.log_frame``). docs/python.md is the
guide.
"""

from ._hitrack import *  # noqa: F401,F403  (the module's public names)
from ._hitrack import RunResult as _RunResult
from ._log import log_frame as _log_frame

from .sweep import sweep  # noqa: F401

__version__ = "0.1.0"

_RunResult.log_frame = _log_frame
