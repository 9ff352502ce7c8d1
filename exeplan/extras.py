"""The optional parts of exeplan and the one check every command makes before it needs one.

The base install (``pip install exeplan``) plans and evaluates. The rest is in extras
(``pyproject.toml``), each named after what it lets you do::

    train      cvxpy, MLflow, matplotlib     exeplan train, reproduce, annotate selftrain/evaluate (tracking)
    sim        MuJoCo, imageio               exeplan simulate, plan --simulate, reproduce (its simulate stage)
    dashboard  Streamlit, altair             exeplan dashboard
    crowd      crowd-kit                     exeplan annotate crowdlabel
    ray        Ray Data                      --engine ray
    export     datasets, huggingface_hub,    exeplan export (the data card's Hugging Face header and features,
               mlcroissant                   the Croissant file)
    all        every extra above

To add an extra (``ray``, say): its packages under ``[project.optional-dependencies]`` and in ``all``, its
import names in :data:`EXTRAS`, and ``needs(parser, ...)`` on the commands that use it
(``tests/test_extras.py`` checks that the two lists agree).

A subcommand says what it needs with :func:`exeplan.commands.needs` (a tuple of extra names, or a function
of the parsed arguments returning one); :func:`exeplan.cli.main` calls :func:`require` before the command
runs, so a missing extra stops the command at once with exit code 2 and the ``pip install`` line to run,
not after an hour's work; an optional import that still fails later is named the same way
(:func:`extra_of`). ``exeplan.simulation`` and ``exeplan.training`` call :func:`require` when imported, so
a library caller gets the same message.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Iterable

#: The modules each extra provides (the import names), in ``pyproject.toml``'s order.
EXTRAS: dict[str, tuple[str, ...]] = {
    "train": ("cvxpy", "mlflow", "matplotlib"),
    "sim": ("mujoco", "imageio"),
    "dashboard": ("streamlit", "altair"),
    "crowd": ("crowdkit",),
    "ray": ("ray",),
    "export": ("datasets", "huggingface_hub", "mlcroissant"),
}

#: The extra that provides a top-level module (for an import that fails past the up-front check).
MODULE_EXTRA: dict[str, str] = {module: extra for extra, modules in EXTRAS.items() for module in modules}


class ExtraMissing(ImportError):
    """A part of exeplan that is not installed; the message names the extra and the ``pip`` line."""

    def __init__(self, extra: str, missing: Iterable[str], what: str | None = None,
                 more: Iterable[str] = ()) -> None:
        self.extra = extra
        #: Every extra missing, ``extra`` first (a command that needs several names them all at once).
        self.extras = (extra, *more)
        self.missing = tuple(missing)
        needs = f"{what} needs" if what else "this needs"
        names = " and ".join(f"'{e}'" for e in self.extras)
        super().__init__(f"{needs} the {names} extra{'s' if len(self.extras) > 1 else ''} "
                         f"({', '.join(self.missing)} not installed): pip install 'exeplan[{','.join(self.extras)}]'")


def missing_modules(extra: str) -> tuple[str, ...]:
    """The modules of ``extra`` that cannot be imported here (found by spec, nothing is imported)."""
    try:
        modules = EXTRAS[extra]
    except KeyError:
        raise ValueError(f"unknown extra {extra!r} (known: {', '.join(EXTRAS)})") from None
    return tuple(m for m in modules if importlib.util.find_spec(m) is None)


def require(*extras: str, what: str | None = None) -> None:
    """Raise :class:`ExtraMissing` naming every one of ``extras`` that is not (wholly) installed.

    >>> require()  # nothing asked, nothing missing
    >>> require("no-such-extra")
    Traceback (most recent call last):
    ...
    ValueError: unknown extra 'no-such-extra' (known: train, sim, dashboard, crowd, ray, export)
    """
    absent = [(extra, missing) for extra in extras if (missing := missing_modules(extra))]
    if absent:  # all of them in one message: installing one would only reveal the next
        raise ExtraMissing(absent[0][0], [m for _, ms in absent for m in ms], what, more=[e for e, _ in absent[1:]])


def extra_of(error: ModuleNotFoundError) -> ExtraMissing | None:
    """The :class:`ExtraMissing` an import error stands for, or None when the module is in no extra."""
    top = (error.name or "").split(".")[0]
    extra = MODULE_EXTRA.get(top)
    return ExtraMissing(extra, [top]) if extra else None
