"""Running a stage's workflow step from a Snakemake ``script:`` (and from Python or a test).

A workflow script is two lines: import the step, ``run(snakemake, step)``. :func:`run` sends stderr and the
``logging`` records (INFO and up) to the rule's log file, then calls ``step(snakemake)``. The step reads the
rule's ``input``, ``output``, ``params`` and ``wildcards`` by name (or position, as Snakemake allows);
:class:`StepJob` builds the same object without Snakemake.
"""

from __future__ import annotations

import logging
import sys

__all__ = ["run", "StepJob", "NamedList"]


def run(smk, step, **kwargs) -> None:
    """Call ``step(smk, **kwargs)`` with stderr and logging going to ``smk.log[0]``.

    Parameters
    ----------
    smk : snakemake.script.Snakemake
        The ``snakemake`` object of the script.
    step : callable
        A ``steps.py`` function of a stage (``analysis.model.steps``, ``analysis.sysid.steps``).
    **kwargs
        Extra arguments of the step (objects the step's package may not import itself, e.g. the simulator's
        rig variants for a sysid step).
    """
    sys.stderr = open(smk.log[0], "w")  # noqa: SIM115 - stays open for the rest of the job
    logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s", force=True)
    step(smk, **kwargs)


class NamedList(list):
    """A list whose items also have names (as Snakemake's ``input``/``output``): ``x[0]`` and ``x.name``."""

    def __init__(self, items: dict | None = None):
        items = dict(items or {})
        super().__init__(items.values())
        self._names = items

    def __getattr__(self, name):
        try:
            return self.__dict__["_names"][name]
        except KeyError:
            raise AttributeError(f"job has no entry {name!r} (known: {sorted(self.__dict__['_names'])})") from None

    def get(self, name, default=None):
        """The entry called ``name``, as ``dict.get`` (Snakemake's named lists have the same method).

        Parameters
        ----------
        name : str
            The entry's name.
        default : object, optional
            Returned when there is no such entry.

        Returns
        -------
        object
            The entry (a path, a list of paths or a parameter value), or ``default``.
        """
        return self._names.get(name, default)


class StepJob:
    """What a step needs of a Snakemake job: ``input``, ``output``, ``params``, ``wildcards``, ``log``.

    Parameters
    ----------
    input, output, params, wildcards : dict, optional
        Named entries (positional access follows the dict's order).
    log : str, optional
        Log file path.
    """

    def __init__(self, input=None, output=None, params=None, wildcards=None, log=None):
        self.input = NamedList(input)
        self.output = NamedList(output)
        self.params = NamedList(params)
        self.wildcards = NamedList(wildcards)
        self.log = NamedList({"log": log} if log else {})
