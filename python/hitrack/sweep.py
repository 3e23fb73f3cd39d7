"""Parameter sweeps: one scenario file run under many variations, in parallel.

A sweep answers questions such as "does Fig. 4 (d) track the whole trajectory
from every initial state near q_d(0)?" or "how do the errors depend on the SVD
threshold epsilon?" by running one scenario file many times, each time with a
few of its values replaced, and collecting one row of numbers per run::

    import numpy as np, hitrack
    rng = np.random.default_rng(1)
    variations = [{"initial.q.offset": rng.uniform(-0.05, 0.05, 2)} for _ in range(100)]
    if __name__ == "__main__":          # the local workers are spawned processes
        frame = hitrack.sweep("scenarios/fig4d.yaml", variations)  # local cores
        frame["ee_position.final_error"].max()

        from dask.distributed import Client
        frame = hitrack.sweep("scenarios/fig4d.yaml", variations, client=Client(...))

The rows do not depend on where they were computed: the same variant gives the
same row, bit for bit, locally and on a Dask cluster (the runs are
deterministic and the rows hold no wall-clock time).

How a variant becomes a run. The scenario file is read once, in the calling
process, with ``yaml.safe_load``. Each variant is applied to a deep copy of
that document and dumped back to YAML text (``yaml.safe_dump``); the worker
builds the scenario from the text with ``hitrack.parse_scenario`` (relative
paths, e.g. a URDF file, resolved against the scenario file's folder, which
must therefore be readable by the workers too) and runs it without a log
(``Scenario.run(log=False)``). Key paths are checked in the calling process
before anything runs, so a mistyped path fails at once; whether the changed
scenario is valid is found out by the parser, in the worker. Line numbers in
its messages refer to the dumped text, not to the original file.
"""

import builtins
import concurrent.futures
import copy
import math
import multiprocessing
import os
import re
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

import pandas as pd
import yaml  # type: ignore[import]  # PyYAML has no annotations of its own

from . import _hitrack

__all__ = ["sweep", "run_variant", "apply_overrides"]

# Columns every row may carry besides the overrides and the per-task ones.
_RESULT_COLUMNS = ("variant", "completed", "stop_reason", "stopped_at", "steps", "max_abs_tau",
                   "error", "error_type")
# Per-task statistics of the run summary (docs/scenarios.md, summary.json `tasks`).
_TASK_STATISTICS = ("final_error", "max_error", "min_rank", "final_rank", "rank_changes",
                    "closest_singular_value_to_threshold")
# The chart-free error norms of Fig. 7 (summary.json `metrics`), each with these samples.
_METRIC_NORMS = ("e_O", "e_p", "e_q")
_METRIC_SAMPLES = ("at_1s", "at_3s", "final", "max_after_3s")

# A key path: map keys separated by dots, list indices in brackets, e.g.
# "stack[0].gains.stiffness" or "trajectories.qd.waypoints[1][0]".
_KEY = r"[^.\[\]]+"
_PATH_SYNTAX = re.compile(r"%s(\[\d+\])*(\.%s(\[\d+\])*)*\Z" % (_KEY, _KEY))
_PATH_TOKEN = re.compile(r"(%s)|\[(\d+)\]" % _KEY)


def sweep(scenario: Union[str, "os.PathLike[str]", "_hitrack.Scenario"],
          variations: Sequence[Mapping[str, Any]], client: Any = None,
          max_workers: Optional[int] = None, *, errors: str = "raise",
          progress: Optional[Callable[[float], Any]] = None) -> pd.DataFrame:
    """Runs `scenario` once per variant and returns one row of results per run.

    Parameters
    ----------
    scenario : str, os.PathLike or hitrack.Scenario
        The scenario file (YAML). A ``hitrack.Scenario`` stands for the file
        it was loaded from (its ``source``); its in-memory changes are not
        seen, and one parsed from text (no file) is rejected with ValueError.
    variations : list of dict
        One dict per run, mapping key paths of the scenario document to new
        values, e.g. ``{"initial.q.offset": [0.03, -0.02]}``,
        ``{"controller.svd_threshold": 0.02}`` or
        ``{"stack[0].gains.stiffness": 50}``: map keys separated by dots, list
        indices (0-based) in brackets. Every key on the way must exist (a
        missing map key or an index out of range raises KeyError naming the
        path and the variant); the last key of a path into a map may be new,
        it is then added (e.g. ``simulation.max_abs_tau`` where the file does
        not set it). Values are anything YAML can hold; numpy arrays and
        scalars are converted to lists and numbers. An empty dict runs the
        file unchanged. The overrides of one variant are applied in order.
    client : dask.distributed.Client, optional
        Runs the variants on its cluster (``client.map`` and
        ``client.gather``). The workers must be able to import ``hitrack``
        (e.g. PYTHONPATH=build/python in their environment) and to read the
        scenario's folder. Without a client the variants run in a
        ``concurrent.futures.ProcessPoolExecutor`` on this machine.
    max_workers : int, optional
        Local processes (default ``os.cpu_count()``, never more than there
        are variants). Ignored with a client.
    errors : {"raise", "record"}
        What a failing variant does (an invalid scenario after the overrides,
        hitrack.ScenarioError, or a run that cannot start). ``"raise"``
        (default): the sweep raises for the failing variant of lowest index,
        an exception of the same type (ScenarioError, a ValueError, keeps its
        ``file``, ``key_path`` and ``message`` attributes) whose text starts
        with ``variant <index> (<key path>=<value>, ...):``; runs not yet
        started are cancelled. ``"record"``: the sweep goes on; the failed variant's row
        has its overrides, ``error`` (the exception's text) and
        ``error_type`` (its class name), and NaN in the result columns;
        successful rows have NaN in ``error`` and ``error_type`` (the two
        columns exist only if some variant failed). A run that starts but
        stops early (e.g. the [13] baseline at a singularity) is not an
        error: its row says ``completed`` False and the ``stop_reason``.
    progress : callable, optional
        Called in the calling process as ``progress(fraction)`` after each
        finished variant, fraction in (0, 1], in the order the variants finish.

    Returns
    -------
    pandas.DataFrame
        One row per variant, in the order of `variations` (RangeIndex);
        ``frame.to_dict("records")`` gives the rows as dicts. Columns, in this
        order:

        - ``variant``: the index into `variations`.
        - the overrides, one column per number: a scalar value is one column
          named by its key path; a list is spread over one column per element
          and a map over one per key, each named by its own key path, e.g.
          ``initial.q.offset[0]``, ``initial.q.offset[1]`` (so every column
          name is again a key path into the variant's document). Variants
          that override different keys leave NaN in each other's columns.
        - ``completed``, ``stop_reason`` (None if completed), ``stopped_at``
          (s, NaN if completed), ``steps``, ``max_abs_tau`` (Nm).
        - per task of the stack, in stack order: ``<task>.final_error``,
          ``.max_error`` (of the error norm), ``.min_rank``, ``.final_rank``,
          ``.rank_changes`` (rank of the truncated J-bar_i, Section IV),
          ``.closest_singular_value_to_threshold``; for gated tasks also
          ``<task>.gate_switches``.
        - with a ``metrics`` section in the scenario (Fig. 7):
          ``e_O.at_1s``, ``e_O.at_3s``, ``e_O.final``, ``e_O.max_after_3s``
          and the same for ``e_p`` and ``e_q``.

        Statistics the run could not compute (never finite) are NaN. No
        wall-clock time is included, so that the rows are reproducible; a run
        stopped by its wall-clock budget (``stop_reason`` "wall_clock") is
        the exception.

    Raises
    ------
    KeyError
        A key path that does not exist in the document (before anything runs).
    ValueError
        A malformed key path, a path whose column would collide with a result
        column, an unknown `errors` mode or a Scenario without a file.
    TypeError
        A variant that is not a dict; a `scenario` of another type.
    hitrack.ScenarioError
        errors="raise" and a variant is not a valid scenario (see `errors`);
        the scenario file itself cannot be read or parsed as YAML.

    Notes
    -----
    Local workers are started with the "spawn" method: they import hitrack
    afresh, as Dask's workers do, and a calling process that runs threads
    (a Dask client, a GUI) cannot deadlock them as fork can. A script that
    calls sweep() must therefore guard its top level with
    ``if __name__ == "__main__":``.
    """
    if errors not in ("raise", "record"):
        raise ValueError("errors must be 'raise' or 'record', got %r" % (errors,))
    path = _scenario_path(scenario)
    stem = os.path.splitext(os.path.basename(path))[0]
    base_directory = os.path.dirname(path)
    document = _read_document(path)

    # every variant is turned into YAML text here, so that a bad key path
    # fails before any run starts
    texts, names, override_rows, descriptions = [], [], [], []
    for index, overrides in enumerate(variations):
        variant = apply_overrides(document, overrides, index)
        texts.append(yaml.safe_dump(variant, sort_keys=False, default_flow_style=None,
                                    allow_unicode=True))
        names.append("%s[variant %d]" % (stem, index))
        override_rows.append(_override_columns(overrides, index))
        descriptions.append(_describe_overrides(overrides))
    count = len(texts)
    if count == 0:
        return pd.DataFrame(columns=["variant"])

    if client is None:
        outcomes = _run_local(texts, names, base_directory, max_workers, errors, progress,
                              descriptions)
    else:
        outcomes = _run_dask(client, texts, names, base_directory, errors, progress,
                             descriptions)

    rows = []
    # the column order of the Returns section: variant, every override column
    # (first appearance), the results (first appearance), error columns last
    override_columns, result_columns, error_columns = {}, {}, {}
    for index, (result, failure) in enumerate(outcomes):
        row = {"variant": index}
        row.update(override_rows[index])
        override_columns.update(dict.fromkeys(override_rows[index]))
        if failure is None:
            row.update(result)
            result_columns.update(dict.fromkeys(result))
        else:
            row["error"] = failure["text"]
            row["error_type"] = failure["type"]
            error_columns.update(dict.fromkeys(("error", "error_type")))
        rows.append(row)
    columns = ["variant", *override_columns, *result_columns, *error_columns]
    return pd.DataFrame(rows, columns=columns)


def run_variant(yaml_text: str, source_name: str,
                base_directory: str) -> Tuple[Optional[Dict[str, Any]], Optional[Dict[str, Any]]]:
    """Builds and runs one variant; the per-variant work of sweep().

    A module-level function of picklable arguments, so that it runs unchanged
    in a local worker process and on a Dask worker.

    Parameters
    ----------
    yaml_text : str
        The variant's scenario document.
    source_name : str
        Its name in messages (the file of a ScenarioError) and the default
        scenario name; sweep() names the variant in it, e.g.
        "fig4d[variant 17]".
    base_directory : str
        Resolves relative paths of the document (the original file's folder).

    Returns
    -------
    (dict, None) or (None, dict)
        The row of results (see sweep()), or, if the scenario is invalid or
        its run cannot start, a description of the exception: ``type``,
        ``text`` (str of the exception) and, for a ScenarioError, ``file``,
        ``key_path`` and ``message``. Exceptions are returned, not raised, so
        that the caller decides (errors="raise" or "record") and can name
        the variant of lowest index, whatever order the workers finish in.
    """
    try:
        scenario = _hitrack.parse_scenario(yaml_text, source_name, base_directory)
        result = scenario.run(log=False)
    except Exception as exc:  # pylint: disable=broad-except  (handed to the caller)
        return None, _describe_failure(exc)
    # outside the try: a summary of an unexpected layout is a bug, not a
    # property of the variant, and must not be recorded as one
    return _summary_row(result.summary), None


def apply_overrides(document: Dict[str, Any], overrides: Mapping[str, Any],
                    index: int = 0) -> Dict[str, Any]:
    """A deep copy of `document` with `overrides` applied (see sweep()).

    Parameters
    ----------
    document : dict
        A scenario document as loaded by yaml.safe_load; not modified.
    overrides : dict
        Key path -> value.
    index : int
        The variant's index, for messages.

    Raises
    ------
    KeyError
        A path that does not exist in the document.
    ValueError
        A malformed path.
    TypeError
        `overrides` is not a dict.
    """
    if not isinstance(overrides, dict):
        raise TypeError("variant %d: expected a dict of key path -> value, got %s"
                        % (index, type(overrides).__name__))
    variant = copy.deepcopy(document)
    for key_path, value in overrides.items():
        tokens = _parse_path(key_path, index)
        node = variant
        for depth, token in enumerate(tokens):
            last = depth == len(tokens) - 1
            where = _path_text(tokens[:depth]) or "the document"
            if isinstance(token, int):
                if not isinstance(node, list):
                    raise _path_error(index, key_path, "%s is %s, not a list"
                                      % (where, _describe_node(node)))
                if token >= len(node):
                    raise _path_error(index, key_path, "%s has %d entries%s"
                                      % (where, len(node), " (indices 0 to %d)" % (len(node) - 1)
                                         if node else ""))
            else:
                if not isinstance(node, dict):
                    raise _path_error(index, key_path, "%s is %s, not a map"
                                      % (where, _describe_node(node)))
                if token not in node and not last:
                    raise _path_error(index, key_path, "%s has no key '%s' (it has: %s)"
                                      % (where, token, ", ".join(map(str, node)) or "none"))
            if last:
                node[token] = _plain(value)
            else:
                node = node[token]
    return variant


# ---------------------------------------------------------------- running


def _run_local(texts, names, base_directory, max_workers, errors, progress, descriptions):
    """The outcomes of run_variant, in variant order, from a local process pool."""
    count = len(texts)
    if max_workers is not None and max_workers < 1:
        raise ValueError("max_workers must be at least 1, got %r" % (max_workers,))
    workers = min(max_workers or os.cpu_count() or 1, count)
    outcomes = [None] * count
    context = multiprocessing.get_context("spawn")
    executor = concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        futures = {executor.submit(run_variant, texts[i], names[i], base_directory): i
                   for i in range(count)}
        finished = 0
        prefix = 0  # outcomes[:prefix] are all known
        lowest_failure = None
        for future in concurrent.futures.as_completed(futures):
            index = futures[future]
            outcomes[index] = future.result()
            finished += 1
            if progress is not None:
                progress(finished / count)
            if errors == "raise" and outcomes[index][1] is not None:
                lowest_failure = index if lowest_failure is None else min(lowest_failure, index)
            while prefix < count and outcomes[prefix] is not None:
                prefix += 1
            # no variant below the lowest failure can still fail: stop there
            if lowest_failure is not None and prefix >= lowest_failure:
                raise _variant_exception(lowest_failure, descriptions[lowest_failure],
                                         outcomes[lowest_failure][1])
    finally:
        executor.shutdown(wait=True, cancel_futures=True)
    return outcomes


def _run_dask(client, texts, names, base_directory, errors, progress, descriptions):
    """The outcomes of run_variant, in variant order, from a Dask cluster."""
    count = len(texts)
    # pure=False: each call is a run of its own, never merged with an equal one
    futures = client.map(run_variant, texts, names, [base_directory] * count, pure=False)
    try:
        if progress is not None:
            from distributed import as_completed  # pylint: disable=import-outside-toplevel

            for finished, _ in enumerate(as_completed(futures), start=1):
                progress(finished / count)
        outcomes = client.gather(futures)
    finally:
        client.cancel(futures)
    if errors == "raise":
        for index, (_, failure) in enumerate(outcomes):
            if failure is not None:
                raise _variant_exception(index, descriptions[index], failure)
    return outcomes


# ---------------------------------------------------------------- errors


def _describe_failure(exc):
    """A picklable description of an exception of a worker (see run_variant)."""
    failure = {"type": type(exc).__name__, "text": str(exc)}
    if isinstance(exc, _hitrack.ScenarioError):
        for attribute in ("file", "key_path", "message"):
            failure[attribute] = getattr(exc, attribute, None)
    return failure


def _variant_exception(index, overrides, failure):
    """The exception sweep() raises for a failed variant under errors="raise".

    The worker's exception is rebuilt from its description rather than
    pickled: a ScenarioError's attributes need not survive pickling, and the
    text gains the variant's index.
    """
    text = "variant %d (%s): %s" % (index, overrides, failure["text"])
    if failure["type"] == "ScenarioError":
        return _scenario_error(text, failure.get("file"), failure.get("key_path"),
                               failure.get("message"))
    kind = getattr(builtins, failure["type"], None)
    if isinstance(kind, type) and issubclass(kind, Exception):
        return kind(text)
    return RuntimeError("%s: %s" % (failure["type"], text))


def _scenario_error(text, file, key_path, message):
    """A hitrack.ScenarioError with the text `text` and the attributes of the
    C++ ScenarioError (file, key path, message without them)."""
    exc = _hitrack.ScenarioError(text)
    for attribute, value in (("file", file), ("key_path", key_path), ("message", message)):
        try:
            setattr(exc, attribute, value)
        except AttributeError:
            pass  # read-only in this binding; the text has them all
    return exc


def _path_error(index, key_path, reason):
    return KeyError("variant %d: key path '%s' is not in the scenario document: %s"
                    % (index, key_path, reason))


# ---------------------------------------------------------------- rows


def _summary_row(summary):
    """One flat row of numbers and strings from a run's summary (summary.json)."""
    row = {
        "completed": bool(summary["completed"]),
        "stop_reason": summary["stop_reason"],
        "stopped_at": _number(summary.get("stopped_at")),
        "steps": int(summary["steps"]),
        "max_abs_tau": _number(summary["max_abs_tau"]),
    }
    gates = (summary.get("switches") or {}).get("gates") or {}
    for task in summary["tasks"]:
        name = task["name"]
        for statistic in _TASK_STATISTICS:
            value = task.get(statistic)
            if statistic in ("min_rank", "final_rank", "rank_changes"):
                row["%s.%s" % (name, statistic)] = int(value)
            else:
                row["%s.%s" % (name, statistic)] = _number(value)
        if name in gates:
            row["%s.gate_switches" % name] = int(gates[name]["count"])
    metrics = summary.get("metrics")
    if metrics is not None:
        for norm in _METRIC_NORMS:
            samples = metrics.get(norm) or {}
            for sample in _METRIC_SAMPLES:
                row["%s.%s" % (norm, sample)] = _number(samples.get(sample))
    return row


def _override_columns(overrides, index):
    """The override columns of one variant (see sweep(), Returns)."""
    columns = {}
    for key_path, value in overrides.items():
        for column, element in _spread(key_path, _plain(value)):
            if column in _RESULT_COLUMNS:
                raise ValueError("variant %d: the override '%s' would give the column '%s', "
                                 "which is a result column" % (index, key_path, column))
            columns[column] = element
    return columns


def _describe_overrides(overrides, limit=200):
    """'initial.q.offset=[0.01, 0.02]' for messages, shortened past `limit`."""
    text = ", ".join("%s=%r" % (key_path, _plain(value)) for key_path, value in overrides.items())
    text = text or "no overrides"
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _spread(key_path, value):
    """(column, number or string) pairs of one override value."""
    if isinstance(value, list) and value:
        for k, element in enumerate(value):
            yield from _spread("%s[%d]" % (key_path, k), element)
    elif isinstance(value, dict) and value:
        for key, element in value.items():
            yield from _spread("%s.%s" % (key_path, key), element)
    elif isinstance(value, (list, dict)):
        yield key_path, "[]" if isinstance(value, list) else "{}"
    else:
        yield key_path, value


def _number(value):
    """A float, NaN for None (the summary writes non-finite statistics as null)."""
    return math.nan if value is None else float(value)


# ---------------------------------------------------------------- documents and paths


def _scenario_path(scenario):
    """The absolute path of the scenario file `scenario` stands for."""
    if isinstance(scenario, (str, os.PathLike)):
        return os.path.abspath(os.fspath(scenario))
    source = getattr(scenario, "source", None)
    if not isinstance(source, str):
        raise TypeError("scenario: expected a file path or a hitrack.Scenario, got %s"
                        % type(scenario).__name__)
    if not os.path.isfile(source):
        raise ValueError("scenario: this Scenario was not loaded from a file (source %r); "
                         "sweep() varies a scenario file, pass its path" % source)
    return os.path.abspath(source)


def _read_document(path):
    """The scenario file as a YAML document (a dict); ScenarioError as load_scenario() would."""
    def fail(message):
        return _scenario_error("%s: %s" % (path, message), path, "", message)

    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise fail("cannot read the file: %s" % e.strerror) from e
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise fail("malformed YAML: %s" % e) from e
    if not isinstance(document, dict):
        raise fail("expected a map of scenario settings, got %s" % _describe_node(document))
    return document


def _parse_path(key_path, index):
    """'stack[0].gains' -> ['stack', 0, 'gains']."""
    if not isinstance(key_path, str) or not _PATH_SYNTAX.match(key_path):
        raise ValueError("variant %d: malformed key path %r (expected map keys separated by "
                         "dots and list indices in brackets, e.g. 'stack[0].gains.stiffness')"
                         % (index, key_path))
    return [key if key else int(number) for key, number in _PATH_TOKEN.findall(key_path)]


def _path_text(tokens):
    text = ""
    for token in tokens:
        text += "[%d]" % token if isinstance(token, int) else ("." if text else "") + token
    return text


def _describe_node(node):
    if node is None:
        return "empty"
    if isinstance(node, dict):
        return "a map"
    if isinstance(node, list):
        return "a list"
    return "the value %r" % (node,)


def _plain(value):
    """`value` with numpy arrays and scalars as lists and Python numbers, tuples
    as lists: what yaml.safe_dump can write and a row can hold."""
    if isinstance(value, dict):
        return {key: _plain(element) for key, element in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(element) for element in value]
    if hasattr(value, "tolist") and callable(value.tolist):  # numpy array or scalar
        return _plain(value.tolist())
    return value
