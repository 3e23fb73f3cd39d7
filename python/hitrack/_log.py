"""A run's log (RunResult.log, numpy arrays) as a pandas DataFrame."""


def log_frame(result):
    """The log as a pandas DataFrame with the columns of the CLI's log.csv.

    Columns: t, q1..qn, qd1..qdn, tau1..taun, and per task i (1-based)
    taskI.x1.., taskI.xd1.. (x_d), taskI.error (the norm of x (-) x_d),
    taskI.rank and, for gated tasks, taskI.gate; then s_norm and status (the
    StepStatus name). Raises ImportError without pandas, ValueError for a run
    without a log.
    """
    import numpy as np
    import pandas as pd

    from ._hitrack import StepStatus

    log = result.log
    if log is None:
        raise ValueError("this run kept no log (log=False)")
    columns = {"t": log["t"]}
    if len(log["t"]) == 0:
        return pd.DataFrame(columns)
    n = log["q"].shape[1]
    for name in ("q", "qd", "tau"):
        for j in range(n):
            columns[f"{name}{j + 1}"] = log[name][:, j]
    offset = 0
    for i, dim in enumerate(log["task_dims"]):
        prefix = f"task{i + 1}."
        for k in range(dim):
            columns[f"{prefix}x{k + 1}"] = log["x"][:, offset + k]
        for k in range(dim):
            columns[f"{prefix}xd{k + 1}"] = log["x_desired"][:, offset + k]
        columns[prefix + "error"] = log["error_norm"][:, i]
        columns[prefix + "rank"] = log["ranks"][:, i]
        gate = log["gate"][:, i]
        if not np.isnan(gate).all():  # NaN throughout: not a gated task
            columns[prefix + "gate"] = gate
        offset += dim
    columns["s_norm"] = log["s_norm"]
    names = {int(s): s.name for s in StepStatus.__members__.values()}
    columns["status"] = [names[int(c)] for c in log["status"]]
    return pd.DataFrame(columns)
