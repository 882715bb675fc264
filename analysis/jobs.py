"""The light entry point of the workflow's batch jobs: ``python -m analysis.jobs <module>:<function> <spec>``.

A Snakemake ``script:`` job imports Snakemake itself (about 1 s on the 2-core reference machine) before any
science, to unpickle its ``snakemake`` object. The batch rules (``workflow/rules/simulate.smk``,
``processing.smk``) instead run a ``shell:`` command that starts this module with the job's description as one
JSON argument: paths in (``input``), paths out (``output``), the settings the step uses (``params``), the log file
(``log``). Only the standard library is imported here; the step function imports what it needs.

The step is called as ``function(job)``, where ``job`` has the attributes ``input``, ``output``, ``params``
(:class:`Section`: attribute and item access, like Snakemake's objects), ``log`` (path) and ``name`` (the rule).
Logging goes to the log file; progress lines (``INFO``) are also echoed to stderr, which Snakemake shows, so a
batch job says which run it is on.

**Batch summaries.** A batch job (its spec names ``output.summary`` and the ``output.files`` / ``output.folders`` it
summarises, :func:`is_batch`) ends by writing the summary (:func:`write_summary`): the SHA-256
of every file it lists (``output.files``) and of every file under its folders (``output.folders``). The rules that
read a whole campaign (data quality, recovery, validation, transfer functions, the target list) depend on the few
batch summaries instead of thousands of per-run files — Snakemake's output lookup per input file dominated the
parse of the default campaign — and, since a summary's bytes change exactly when a file of its batch does, they
re-run exactly when they did before (Snakemake compares the checksums of small inputs).
"""

from __future__ import annotations

import hashlib
import importlib
import json
import logging
import sys
import time
from pathlib import Path

__all__ = [
    "NamedList",
    "Job",
    "job_spec",
    "spec_argument",
    "read_spec",
    "rule_name",
    "run",
    "progress",
    "is_batch",
    "write_summary",
    "run_parts",
    "keep_freed_memory",
]


class NamedList(list):
    """The values of a job's ``input``/``output``/``params``/``wildcards``/``log``, also reachable by name — as
    Snakemake's own named lists: ``x[0]``, ``x.name``, ``x["name"]``, ``x.get(name, default)``, iteration over the
    values, ``len``.

    Parameters
    ----------
    items : dict, optional
        Name -> value (a path, a list of paths, a setting), in order.
    """

    def __init__(self, items: dict | None = None):
        items = dict(items or {})
        super().__init__(items.values())
        self._names = items

    def __getattr__(self, name):
        try:
            return self.__dict__["_names"][name]
        except KeyError:
            raise AttributeError(f"job has no entry {name!r} (known: {sorted(self.__dict__['_names'])})") from None

    def __getitem__(self, key):
        if isinstance(key, str):
            try:
                return self._names[key]
            except KeyError:
                raise KeyError(f"job has no entry {key!r} (known: {sorted(self._names)})") from None
        return super().__getitem__(key)

    def get(self, name, default=None):
        """The entry called ``name``, as ``dict.get``.

        Parameters
        ----------
        name : str
            The entry's name.
        default : object, optional
            Returned when there is no such entry.

        Returns
        -------
        object
            The entry (a path, a list of paths or a setting), or ``default``.
        """
        return self._names.get(name, default)

    def keys(self):
        """The entries' names, in order.

        Returns
        -------
        dict_keys
        """
        return self._names.keys()

    def items(self):
        """``(name, value)`` of every entry, in order.

        Returns
        -------
        dict_items
        """
        return self._names.items()


class Job:
    """What a workflow step reads of its job: ``name``, ``input``, ``output``, ``params``, ``wildcards``, ``log``.

    The one job object of every step, whether the step runs in a ``shell:`` rule through this module (built from
    the command line's JSON, :meth:`from_spec`), from Python, or in a test (built from keywords). Each of
    ``input``, ``output``, ``params``, ``wildcards`` is a :class:`NamedList`; ``log`` is a :class:`NamedList`
    holding the log file as ``log[0]`` (empty without one), as in Snakemake.

    Parameters
    ----------
    input, output, params, wildcards : dict, optional
        Named entries (positional access follows the dict's order).
    log : str, optional
        The log file.
    name : str
        The rule name, in the log lines.
    """

    def __init__(self, input=None, output=None, params=None, wildcards=None, log=None, name: str = "job"):
        self.name = str(name)
        self.input = NamedList(input)
        self.output = NamedList(output)
        self.params = NamedList(params)
        self.wildcards = NamedList(wildcards)
        self.log = NamedList({"log": log} if log else {})

    @classmethod
    def from_spec(cls, spec: dict) -> Job:
        """The job of a :func:`job_spec` description.

        Parameters
        ----------
        spec : dict
            Parsed JSON with the keys ``name``, ``input``, ``output``, ``params``, ``log`` and optionally
            ``wildcards``.

        Returns
        -------
        Job
        """
        return cls(
            spec.get("input"),
            spec.get("output"),
            spec.get("params"),
            spec.get("wildcards"),
            spec.get("log"),
            name=spec.get("name", "job"),
        )


def rule_name(*parts: str) -> str:
    """The workflow's rule name of a batch job, e.g. ``rule_name("processing_batch", "d19_stall+7.0pct_none__00")``.

    Letters, digits and ``_`` only: ``+`` -> ``p`` and ``-`` -> ``m`` (so that ``stall+7.0pct`` and ``stall-7.0pct``
    stay apart), every other character -> ``_``.

    Parameters
    ----------
    *parts : str
        The rule's prefix and the batch name, joined by ``_``.

    Returns
    -------
    str
        A valid Snakemake rule name.
    """
    import re

    return re.sub(r"[^A-Za-z0-9_]", "_", "_".join(parts).replace("+", "p").replace("-", "m"))


def job_spec(
    name: str,
    input: dict,
    output: dict,
    params: dict | None = None,
    log: str | None = None,
    wildcards: dict | None = None,
    inject: dict | None = None,
    sort_keys: bool = True,
) -> str:
    """The JSON argument of one job (the Snakemake rule builds it from its named inputs and outputs).

    Parameters
    ----------
    name : str
        The rule name (:func:`rule_name`), in the log lines.
    input, output : dict
        Named paths (a path or a list of paths each); ``output`` may name ``summary``, ``files`` and ``folders``
        (:func:`write_summary`).
    params : dict, optional
        The settings the step uses (JSON-serialisable; other values are written as their ``str``).
    log : str, optional
        The job's log file.
    wildcards : dict, optional
        The job's wildcard values (a rule with wildcards); left out of the JSON when there are none.
    inject : dict, optional
        Extra keyword arguments of the step, each named by ``"analysis.<module>:<name>"`` and imported by the
        runner: objects the step's own package may not import (the simulator's rig variants for a sysid step,
        ``tests/test_import_rules.py``).
    sort_keys : bool
        Sort every mapping's keys (the batch jobs' descriptions); False keeps the order of the settings as the
        config gives them — what a step that iterates over a mapping (the model's distortions) must see.

    Returns
    -------
    str
        JSON with sorted keys ``input``, ``log``, ``name``, ``output``, ``params`` (and ``wildcards``).
    """
    return json.dumps(
        {"name": name, "input": input, "output": output, "params": params or {}, "log": log}
        | ({"wildcards": dict(wildcards)} if wildcards else {})
        | ({"inject": dict(inject)} if inject else {}),
        sort_keys=sort_keys,
        default=str,
    )


#: job descriptions longer than this many characters go to a file (:func:`spec_argument`)
MAX_INLINE_SPEC = 2048


def spec_argument(spec: str, folder, max_inline: int = MAX_INLINE_SPEC) -> str:
    """The runner's spec argument: ``spec`` itself when short, else ``@<file>`` of a content-addressed copy.

    Snakemake keeps a job's shell command and params in its metadata record of *every* output file, so a batch
    job's description (every run's paths, sheet row and settings, ~70 kB) written inline cost ~170 kB of JSON per
    output file — 300 MB for the default campaign, written after each job and read by every dry run. A long
    description is written once to ``<folder>/<sha256[:16]>.json`` instead (atomically, only if absent), and the
    command names that file: a change of the description changes the name, so Snakemake's params/command rerun
    triggers see it as before. :func:`read_spec` checks the file against its name.

    Parameters
    ----------
    spec : str
        The job description, JSON (:func:`job_spec`).
    folder : path
        Where long descriptions are kept (the workflow's ``.snakemake/stallscope/specs``).
    max_inline : int
        Descriptions up to this many characters stay inline.

    Returns
    -------
    str
        ``spec``, or ``"@<folder>/<digest>.json"``.
    """
    if len(spec) <= max_inline:
        return spec
    digest = hashlib.sha256(spec.encode()).hexdigest()[:16]
    path = Path(folder) / f"{digest}.json"
    if not path.exists():
        from analysis.report.io import atomic_path  # the house's atomic writer (parse time: numpy is loaded)

        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as tmp:
            tmp.write_text(spec, encoding="utf-8")
    return f"@{path}"


def read_spec(argument: str) -> dict:
    """The job description of the runner's argument: inline JSON, or ``@<file>`` (:func:`spec_argument`).

    Parameters
    ----------
    argument : str
        JSON, or ``@`` and a file name; a content-addressed file (``<sha256[:16]>.json``) must hold what its
        name says.

    Returns
    -------
    dict
        The parsed description.

    Raises
    ------
    ValueError
        A content-addressed file whose content does not match its name (edited or truncated), or invalid JSON.
    """
    if not argument.startswith("@"):
        return json.loads(argument)
    path = Path(argument[1:])
    text = path.read_text(encoding="utf-8")
    stem = path.stem
    if len(stem) == 16 and all(c in "0123456789abcdef" for c in stem):
        digest = hashlib.sha256(text.encode()).hexdigest()[:16]
        if digest != stem:
            raise ValueError(
                f"{path}: job description does not match its name (content sha256 {digest}...); it was changed "
                "after Snakemake wrote it — delete it and run snakemake again"
            )
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not a JSON job description ({exc})") from None


_START = time.perf_counter()
log = logging.getLogger("stallscope.job")


def progress(i: int, n: int, what: str) -> None:
    """Log ``[i/n] what (t s)`` — one line per run of a batch, in the log file and on the terminal.

    Parameters
    ----------
    i, n : int
        The item's number (from 1) and the number of items of the batch.
    what : str
        The item (a run id).
    """
    log.info("[%d/%d] %s (%.1f s)", i, n, what, time.perf_counter() - _START)


def _setup_logging(log_path: str | None) -> None:
    """Send the job's stderr (warnings, prints) and logging records (INFO and up) to ``log_path``, as a Snakemake
    ``script:`` job's log gets them; the progress lines of ``stallscope.job`` are also echoed to the terminal."""
    terminal = sys.stderr
    root = logging.getLogger()
    root.setLevel(logging.INFO)
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        sys.stderr = open(log_path, "w")  # noqa: SIM115 - stays open for the rest of the job
        fh = logging.StreamHandler(sys.stderr)
        fh.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
        root.addHandler(fh)
    echo = logging.StreamHandler(terminal)
    echo.setFormatter(logging.Formatter("%(message)s"))
    echo.addFilter(lambda record: record.name == "stallscope.job")  # only the progress lines on the terminal
    root.addHandler(echo)


def is_batch(job: Job) -> bool:
    """Whether ``job`` is a batch job that ends with its summary: its outputs name ``summary`` *and* what it
    summarises (``files`` and/or ``folders``). A one-step rule may call an ordinary product ``summary`` (Fig. 3.7's
    JSON): that is not overwritten.

    Parameters
    ----------
    job : Job
        The job.

    Returns
    -------
    bool
    """
    return bool(job.output.get("summary")) and ("files" in job.output.keys() or "folders" in job.output.keys())


def write_summary(job: Job) -> dict:
    """Write the batch summary ``job.output.summary`` (JSON, atomically): ``{"job": name, "files": {path: sha256}}``.

    The files are ``job.output.files`` (each must exist) and every file under each of ``job.output.folders``,
    sorted by path. Returns the summary.

    Parameters
    ----------
    job : Job
        The batch job; reads ``name``, ``output.summary`` (the JSON file), ``output.files`` and
        ``output.folders`` (optional lists of paths).

    Returns
    -------
    dict
        ``{"job": job.name, "files": {path: hex SHA-256}}`` as written.

    Raises
    ------
    FileNotFoundError
        A file of ``output.files`` that the batch did not write.
    """
    from analysis.report.io import write_json

    paths = [Path(p) for p in job.output.get("files", [])]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        raise FileNotFoundError(f"{job.name}: the batch did not write {len(missing)} of its files, e.g. {missing[0]}")
    for folder in job.output.get("folders", []):
        paths += [p for p in Path(folder).rglob("*") if p.is_file()]
    digests = {}
    for p in sorted(set(paths)):
        h = hashlib.sha256()
        with open(p, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        digests[str(p)] = h.hexdigest()
    summary = {"job": job.name, "files": digests}
    write_json(summary, job.output.summary)
    return summary


def run_parts(job, steps: dict) -> None:
    """Run the parts of a fat job (rules ``model_products``, ``control_products``, ``control_table_5_2``) in turn, each
    through its own step with its own :class:`Job`.

    One job of several products pays the imports and matplotlib's first-drawing set-up once (issue 11). Part
    ``<part>``'s job has the fat job's inputs, the outputs named ``<part>__<name>`` (as ``<name>``) and the params
    ``params.parts[<part>]`` beside the shared ones (every entry of ``params`` but ``parts``): what the part's own
    rule gave its step before, so the products are the same. Parts run in the order of ``params.parts``.

    Parameters
    ----------
    job : Job
        The fat job: ``params.parts`` ({part: {setting: value}}) and the other params shared by the parts;
        outputs named ``<part>__<name>``.
    steps : dict
        Part name -> step function (called as ``step(part_job)``).

    Raises
    ------
    ValueError
        A part of ``params.parts`` without a step in ``steps``.
    """
    shared = {k: v for k, v in job.params.items() if k != "parts"}
    for part, settings in job.params.parts.items():
        if part not in steps:
            raise ValueError(f"{job.name}: unknown part {part!r} (known: {sorted(steps)})")
        prefix = f"{part}__"
        outputs = {k.removeprefix(prefix): v for k, v in job.output.items() if k.startswith(prefix)}
        t0 = time.process_time()
        steps[part](
            Job(input=dict(job.input.items()), output=outputs, params={**shared, **settings}, name=f"{job.name}:{part}")
        )
        log.info(f"{part}: {len(outputs)} outputs, {time.process_time() - t0:.2f} s CPU")


def _import(target: str):
    """The object ``module:name`` (an ``analysis.`` module only)."""
    module, _, name = target.partition(":")
    if not module.startswith("analysis.") or not name:
        raise ValueError(f"job target must be 'analysis.<module>:<function>', got {target!r}")
    return getattr(importlib.import_module(module), name)


def run(target: str, spec: dict) -> None:
    """Import ``module:function``, call it with the :class:`Job` of ``spec``, then write the batch summary of a batch
    job (:func:`is_batch`, :func:`write_summary`).

    Parameters
    ----------
    target : str
        ``analysis.<module>:<function>``, the step called as ``function(job)``.
    spec : dict
        The job description (the parsed JSON of :func:`job_spec`).

    Raises
    ------
    ValueError
        ``target`` not of the form ``analysis.<module>:<function>``.
    """
    job = Job.from_spec(spec)
    _setup_logging(job.log[0] if job.log else None)
    log.info("%s: start", job.name)
    kwargs = {k: _import(v) for k, v in spec.get("inject", {}).items()}
    _import(target)(job, **kwargs)
    if is_batch(job):
        n = len(write_summary(job)["files"])
        log.info("%s: summary of %d files -> %s", job.name, n, job.output.summary)
    log.info("%s: done in %.1f s", job.name, time.perf_counter() - _START)


def keep_freed_memory() -> None:
    """Let glibc's allocator keep the memory a job frees for its next arrays (a job process ends with its job).

    A step allocates and frees arrays of megabytes again and again (a simulated run's chain, a run's spectra); by
    default the allocator hands freed memory at the top of the heap back to the kernel and takes it again for the
    next array, which the kernel must fault in and zero again (a tenth of a simulated forced batch's CPU, as system
    time; ~0.3 s of a processing batch's 9 s). A trim threshold of 1 GiB and a top pad of 256 MiB (``mallopt``) keep
    it; no number changes (``tests/rig/test_S5_keep_memory.py``). Nothing where the C library is not glibc.
    """
    import ctypes

    if not sys.platform.startswith("linux"):
        return
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return
    m_trim_threshold, m_top_pad = -1, -2  # glibc's malloc.h
    mallopt(m_trim_threshold, 1 << 30)
    mallopt(m_top_pad, 1 << 28)


def main(argv=None) -> int:
    """The command line ``python -m analysis.jobs analysis.<module>:<function> <spec> [--log FILE]``.

    Parameters
    ----------
    argv : list of str, optional
        The target, the job spec (JSON, or ``@<file>`` holding it) and optionally ``--log FILE`` (the rule's log,
        in place of the spec's ``log``); default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 when the step ran; 2 (usage printed on stderr) for wrong arguments. An exception of the step is logged
        (``<name> failed`` with the traceback) and raised again.
    """
    argv = sys.argv[1:] if argv is None else argv
    log_file = None
    if len(argv) == 4 and argv[2] == "--log":
        argv, log_file = argv[:2], argv[3]
    if len(argv) != 2:
        print(
            "usage: python -m analysis.jobs analysis.<module>:<function> '<job spec JSON>' [--log FILE]",
            file=sys.stderr,
        )
        return 2
    spec = read_spec(argv[1])
    if log_file:
        spec["log"] = log_file
    spec["name"] = spec.get("name") or argv[0].partition(":")[2]
    keep_freed_memory()
    try:
        run(argv[0], spec)
    except Exception:
        logging.getLogger("stallscope.job").exception("%s failed", spec["name"])
        raise
    return 0


def _main_via_server() -> int:
    """The job in the warm job server (:mod:`analysis.jobserver`) when there is one, else in this process."""
    from analysis import jobserver

    if jobserver.enabled():
        status = jobserver.run_in_server(sys.argv[1:])
        if status is not None:
            return status
    return main()


if __name__ == "__main__":
    sys.exit(_main_via_server())
