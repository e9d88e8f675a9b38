"""Claim checks: the one engine behind every verdict geardyn gives on a published claim.

A *check* is a function of computed results (a plain mapping of numbers or a dataset) that
returns an :class:`Outcome`: a verdict, the numbers that decided it (``result``) and why it is
what it is (``why``), both built from the values it was given. Checks are registered in a
:class:`Registry` with the claim's place, its words and the criterion in words; the report
(:mod:`geardyn.report.paper`) and the commands (``geardyn sensitivity --json``) take their
verdicts from the same checks.

Verdicts (:data:`VERDICTS`, counted in a report's verdict counts):

* ``confirmed``: the criterion holds on the computed numbers;
* ``contradicted``: it fails;
* ``not reproducible as stated``: the claim is undefined or untestable as worded.

Two further outcomes are shown but never counted as verdicts (:data:`UNCOUNTED`):

* ``decided by construction``: the answer follows from how the case is built or from
  printed numbers alone, not from a computation (a healthy gear has no pit, so its pit
  sensitivities are 0 whatever the model);
* ``not judged on this grid``: the run lacks what the criterion reads (a speed, a damage
  state).

Every check declares the outcomes it can return (``outcomes``); returning another is an
error, and the tests give every check synthetic inputs that produce each declared outcome.
This module imports only :mod:`geardyn.errors`, so any layer can use it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterator

from geardyn.errors import ParameterError, SolverError

__all__ = [
    "BY_CONSTRUCTION",
    "CONFIRMED",
    "CONTRADICTED",
    "NOT_JUDGED",
    "NOT_REPRODUCIBLE",
    "OUTCOMES",
    "UNCOUNTED",
    "VERDICTS",
    "Check",
    "Outcome",
    "Registry",
    "by_construction",
    "count_verdicts",
    "decide",
    "not_judged",
    "not_reproducible",
]

CONFIRMED = "confirmed"
CONTRADICTED = "contradicted"
NOT_REPRODUCIBLE = "not reproducible as stated"
BY_CONSTRUCTION = "decided by construction"
NOT_JUDGED = "not judged on this grid"
VERDICTS = (CONFIRMED, CONTRADICTED, NOT_REPRODUCIBLE)
UNCOUNTED = (BY_CONSTRUCTION, NOT_JUDGED)
OUTCOMES = VERDICTS + UNCOUNTED


@dataclass(frozen=True)
class Outcome:
    """What a check found.

    Parameters
    ----------
    verdict
        One of :data:`OUTCOMES`.
    result
        The computed numbers that decided it, as text with units.
    why
        Why the verdict is what it is, from the same numbers (required for every outcome
        but ``confirmed``).

    Raises
    ------
    ParameterError
        An unknown verdict, or a missing ``why`` where one is required (a ``ValueError``).
    """

    verdict: str
    result: str
    why: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in OUTCOMES:
            raise ParameterError(f"verdict={self.verdict!r} must be one of {OUTCOMES}")
        if self.verdict != CONFIRMED and not self.why:
            raise ParameterError(f"a {self.verdict!r} outcome needs its why (result {self.result!r})")


def decide(holds: bool, result: str, why: str = "") -> Outcome:
    """``confirmed`` if ``holds`` else ``contradicted``.

    Parameters
    ----------
    holds
        The criterion evaluated on computed numbers.
    result
        The numbers (text).
    why
        Why (required when the criterion fails).
    """
    return Outcome(CONFIRMED if bool(holds) else CONTRADICTED, result, why)


def by_construction(result: str, why: str) -> Outcome:
    """An answer fixed by how the case is built or by printed numbers alone (not counted).

    Parameters
    ----------
    result
        The numbers (text).
    why
        What fixes it.
    """
    return Outcome(BY_CONSTRUCTION, result, why)


def not_judged(why: str, result: str = "") -> Outcome:
    """The run lacks what the criterion reads (not counted).

    Parameters
    ----------
    why
        What is missing (the speeds or states the criterion needs, and what the run has).
    result
        What the run has, if useful.
    """
    return Outcome(NOT_JUDGED, result, why)


def not_reproducible(result: str, why: str) -> Outcome:
    """The claim is undefined or untestable as worded.

    Parameters
    ----------
    result
        The numbers (text).
    why
        What makes it untestable.
    """
    return Outcome(NOT_REPRODUCIBLE, result, why)


@dataclass(frozen=True)
class Check:
    """A registered claim check.

    Parameters
    ----------
    key
        Identifier (summary.json, tests).
    ref
        Where the claim is made ("Fig. 7(a)").
    quote
        The claim's words, briefly quoted.
    criterion
        How the verdict is decided, in words, with its thresholds.
    fn
        ``fn(inputs) -> Outcome``.
    outcomes
        The outcomes ``fn`` can return.

    Raises
    ------
    SolverError
        When called, ``fn`` returned something other than one of the declared outcomes (a
        ``RuntimeError``).
    """

    key: str
    ref: str
    quote: str
    criterion: str
    fn: Callable[[Any], Outcome]
    outcomes: tuple[str, ...]

    def __call__(self, inputs) -> Outcome:
        """The outcome on ``inputs`` (see the class's Raises)."""
        out = self.fn(inputs)
        if not isinstance(out, Outcome) or out.verdict not in self.outcomes:
            raise SolverError(f"check {self.key!r} returned {out!r}, not one of its outcomes {self.outcomes}")
        return out


class Registry:
    """An ordered set of checks on one kind of input.

    Parameters
    ----------
    name
        What the checks read (for messages).

    Raises
    ------
    ParameterError
        From :meth:`check`: a key registered twice, or an unknown outcome (a ``ValueError``).
    """

    def __init__(self, name: str):
        self.name = name
        self._checks: dict[str, Check] = {}

    def check(self, key: str, *, ref: str, quote: str, criterion: str,
              outcomes: tuple[str, ...] = (CONFIRMED, CONTRADICTED)):
        """Decorator registering ``fn(inputs) -> Outcome`` as the check ``key``.

        Parameters
        ----------
        key, ref, quote, criterion, outcomes
            See :class:`Check`.

        Raises
        ------
        ParameterError
            A key registered twice, or an unknown outcome.
        """
        bad = [o for o in outcomes if o not in OUTCOMES]
        if bad or key in self._checks:
            raise ParameterError(f"check {key!r}: " + (f"unknown outcomes {bad}" if bad else "registered twice"))

        def register(fn):
            self._checks[key] = Check(key, ref, quote, criterion, fn, tuple(outcomes))
            return fn
        return register

    def __iter__(self) -> Iterator[Check]:
        return iter(self._checks.values())

    def __len__(self) -> int:
        return len(self._checks)

    def __getitem__(self, key: str) -> Check:
        return self._checks[key]

    def judge(self, inputs) -> list[tuple[Check, Outcome]]:
        """Every check on ``inputs``, in registration order."""
        return [(c, c(inputs)) for c in self]


def count_verdicts(verdicts) -> dict[str, int]:
    """Counts of the verdicts proper (:data:`VERDICTS`) and, apart, of the uncounted outcomes.

    Parameters
    ----------
    verdicts
        Iterable of outcome strings.

    Returns
    -------
    dict
        ``{verdict: n}`` for every verdict of :data:`VERDICTS` (the uncounted outcomes are
        not in it).
    """
    seen = list(verdicts)
    return {v: sum(x == v for x in seen) for v in VERDICTS}
