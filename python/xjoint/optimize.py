"""Optimisation of a design study on Dask: scipy's differential evolution searching the ranges
of a :class:`xjoint.study.Study`'s parameters, each generation's population evaluated on the
workers of a Dask cluster (a :class:`distributed.LocalCluster` with one worker process per
core by default, or an existing cluster by its scheduler address).

The decision variables are the study's parameters with a range [``low``, ``high``] (a
``per_joint`` parameter is one variable given to every joint, as :meth:`Study.designs` does);
a parameter with a single value and no range is held at that value. The objective is one of
the study's metrics, to minimise or to maximise, under constraints on metrics
(``("metric", ">=" or "<=", bound)``).

Every design the optimiser evaluates is a row of the study's Parquet dataset, in the format of
:func:`xjoint.study.run` and keyed the same way (:func:`xjoint.study.design_key`), so an
optimisation restarted on the same output with the same seed re-reads its stored rows instead
of evaluating them again, and the rows of :func:`xjoint.study.run` and of :func:`optimize` on
one output are interchangeable.

Scores (what differential evolution minimises):

- a design that fails (its row has an error, or a metric the objective or a constraint needs
  is missing or not finite) scores ``+inf``: it loses every comparison but never stops the
  optimisation;
- a design that violates a constraint also scores ``+inf`` (a death penalty). scipy's
  ``NonlinearConstraint`` is not used: ``differential_evolution`` evaluates constraints one
  population member at a time, before and outside the map-like ``workers`` callable, so they
  could not run on the cluster in parallel. The death penalty needs no weight and keeps the
  returned best feasible; its cost is that infeasible designs do not guide the search towards
  the feasible region, so a small feasible region wants a larger ``popsize``;
- otherwise the objective metric (negated for ``"max"``).

Usage (a 2J2C robot whose left springs make its rest pose straightest; a few seconds)::

    from xjoint import study
    from xjoint.optimize import optimize

    s = study.Study(robot="2j2c", parameters=[study.Parameter("k_left", low=200.0, high=800.0)],
                    metrics=["rest_pose_max_deg", "workspace_share"], settings={"grid": 7, "f_max": 60.0})
    result = optimize(s, ("rest_pose_max_deg", "min"), constraints=[("workspace_share", ">=", 0.5)],
                      output="out/", workers=2, maxiter=10, popsize=8)
    result.parameters, result.value, result.evaluated, result.dashboard
"""

from __future__ import annotations

import inspect
import json
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import study as _study
from .study import Parameter, Study, StudyError

#: The score of a design that failed or violates a constraint.
FAILED = math.inf


@dataclass(frozen=True)
class OptimizeResult:
    """What :func:`optimize` found.

    ``parameters``: the changes of the best design (as a row's ``parameters``, a ``per_joint``
    value as one value per joint), ``x`` its decision variables (one per ranged parameter, in
    the study's order), ``value`` its objective metric and ``best`` its row; all ``None`` when
    no design evaluated was both successful and feasible. The best is the best feasible row of
    ``history``, the rows of every distinct design the optimiser asked for, in the order asked
    (stored rows included). ``evaluated``: designs evaluated on the cluster in this call;
    ``reused``: designs read from the output instead; ``nit``, ``nfev``, ``success``,
    ``message``: scipy's (``nfev`` counts the scores asked for, stored or not).
    ``dashboard``: the Dask dashboard address."""

    parameters: dict[str, Any] | None
    x: list[float] | None
    value: float | None
    best: dict[str, Any] | None
    history: list[dict[str, Any]]
    evaluated: int
    reused: int
    nit: int
    nfev: int
    success: bool
    message: str
    dashboard: str | None


Constraint = tuple[str, str, float]


def _check(study: Study, objective: tuple[str, str], constraints: Sequence[Constraint]) -> list[Constraint]:
    if not (isinstance(objective, (tuple, list)) and len(objective) == 2):
        raise StudyError(f"objective: expected (metric, 'min' or 'max'), got {objective!r}")
    metric, sense = objective
    if metric not in study.metrics:
        raise StudyError(f"objective: {metric!r} is not a metric of the study; its metrics: {', '.join(study.metrics)}")
    if sense not in ("min", "max"):
        raise StudyError(f"objective: expected 'min' or 'max', got {sense!r}")
    checked: list[Constraint] = []
    for k, c in enumerate(constraints):
        if not (isinstance(c, (tuple, list)) and len(c) == 3):
            raise StudyError(f"constraints[{k}]: expected (metric, '>=' or '<=', bound), got {c!r}")
        name, op, bound = c
        if name not in study.metrics:
            raise StudyError(f"constraints[{k}]: {name!r} is not a metric of the study; its metrics: {', '.join(study.metrics)}")
        if op not in (">=", "<="):
            raise StudyError(f"constraints[{k}]: expected '>=' or '<=', got {op!r}")
        checked.append((name, op, float(bound)))
    return checked


def _variables(parameters: Sequence[Parameter]) -> list[Parameter]:
    """The ranged parameters, the decision variables; the others must have a single value."""
    variables = []
    for k, p in enumerate(parameters):
        if p.low is not None and p.high is not None:
            if not p.low < p.high:
                raise StudyError(f"parameters[{k}] ({p.name}): low must be below high, got [{p.low}, {p.high}]")
            variables.append(p)
        elif p.values is None or len(p.values) != 1:
            raise StudyError(f"parameters[{k}] ({p.name}): the optimiser needs a range (low and high) or a single value")
    if not variables:
        raise StudyError("parameters: the optimiser needs at least one parameter with a range (low and high)")
    return variables


def changes_of(study: Study, x: Iterable[float], n_joints: int | None = None) -> dict[str, Any]:
    """The changes of the design at decision variables ``x`` (one per ranged parameter, in the
    study's order), as :meth:`Study.designs` writes them: a ``per_joint`` value is repeated for
    every joint, a single-valued parameter is held at its value."""
    values = [float(v) for v in x]
    if len(values) != len(_variables(study.parameters)):
        raise StudyError(f"x: expected {len(_variables(study.parameters))} values, one per ranged parameter, got {len(values)}")
    n = study.base().n_joints if n_joints is None else n_joints
    given = iter(values)
    out: dict[str, Any] = {}
    for p in study.parameters:
        ranged = p.low is not None and p.high is not None
        v = next(given) if ranged else float(p.values[0])  # type: ignore[index]
        out[p.name] = [v] * n if p.per_joint else v
    return out


def score(row: dict[str, Any], objective: tuple[str, str], constraints: Sequence[Constraint] = ()) -> float:
    """What differential evolution minimises for a row: ``+inf`` for a failed design (an
    error, or a metric needed missing or not finite) or one violating a constraint, else the
    objective metric, negated for ``"max"``."""
    metric, sense = objective
    needed = [metric, *(c[0] for c in constraints)]
    if row.get("error") is not None:
        return FAILED
    values = {m: row.get(m) for m in needed}
    if any(v is None or not math.isfinite(v) for v in values.values()):
        return FAILED
    for name, op, bound in constraints:
        v = values[name]
        assert v is not None
        if (op == ">=" and not v >= bound) or (op == "<=" and not v <= bound):
            return FAILED
    value = values[metric]
    assert value is not None
    return float(value) if sense == "min" else -float(value)


class _Population:
    """The map-like ``workers`` of :func:`scipy.optimize.differential_evolution`: the designs of
    a population not stored yet are evaluated on the cluster (resubmitted if a worker is lost
    with them) and streamed into the output; the scores are then read from the rows."""

    def __init__(self, client: Any, study: Study, output: str, objective: tuple[str, str],
                 constraints: Sequence[Constraint], batch: int, progress: bool) -> None:
        self.client, self.output, self.batch, self.progress = client, output, batch, progress
        self.objective, self.constraints = objective, constraints
        self.study = study
        self.base = study.base()
        self.n_joints = study.base().n_joints
        self.metrics, self.settings = list(study.metrics), dict(study.settings)
        self.rows: dict[str, dict[str, Any]] = {r["design"]: r for r in _study.read_results(output)}
        self.keys: dict[tuple[float, ...], tuple[str, dict[str, Any]]] = {}
        self.x_of: dict[str, list[float]] = {}
        self.history: list[dict[str, Any]] = []
        self.seen: set[str] = set()
        self.evaluated = self.generation = 0

    def key(self, x: Any) -> tuple[str, dict[str, Any]]:
        t = tuple(float(v) for v in np.atleast_1d(x))
        if t not in self.keys:
            changes = changes_of(self.study, t, self.n_joints)
            self.keys[t] = (_study.design_key(self.base, changes, self.metrics, self.settings), changes)
            self.x_of.setdefault(self.keys[t][0], list(t))
        return self.keys[t]

    def energy(self, x: Any) -> float:
        """The ``func`` of differential evolution: the score of the stored row of ``x``
        (evaluated now if it is not stored, which the map makes rare)."""
        key, changes = self.key(x)
        if key not in self.rows:
            self._evaluate({key: changes})
            self._record([key])
        return score(self.rows[key], self.objective, self.constraints)

    def __call__(self, func: Any, iterable: Iterable[Any]) -> list[float]:
        xs = list(iterable)
        keys = [self.key(x) for x in xs]
        todo: dict[str, dict[str, Any]] = {}
        for key, changes in keys:
            if key not in self.rows:
                todo.setdefault(key, changes)
        self._evaluate(todo)
        self._record([key for key, _ in keys])
        self.generation += 1
        if self.progress:
            best = min((score(r, self.objective, self.constraints) for r in self.history), default=FAILED)
            shown = "none feasible" if best == FAILED else f"{(best if self.objective[1] == 'min' else -best):.6g}"
            print(f"\rgeneration {self.generation}: {self.evaluated} designs evaluated, "
                  f"{len(self.history) - self.evaluated} stored, "
                  f"best {self.objective[0]} {shown}", end="", flush=True)
        return [func(x) for x in xs]

    def _record(self, keys: Iterable[str]) -> None:
        for key in keys:
            if key not in self.seen:
                self.seen.add(key)
                self.history.append(self.rows[key])

    def _evaluate(self, todo: dict[str, dict[str, Any]]) -> None:
        """The designs of ``todo`` on the cluster, as :func:`xjoint.study.run` evaluates them:
        a design lost with a worker runs again (three times at most); rows are written in
        parts of ``batch`` rows as they come, and what came is written if interrupted."""
        def keep(key: str, row: dict[str, Any]) -> None:
            self.rows[key] = row
            self.evaluated += 1

        _study.evaluate_on_cluster(self.client, self.base, todo, self.metrics, self.settings, self.output, on_row=keep,
                                   batch=self.batch)


def _rng_keyword() -> str:
    from scipy.optimize import differential_evolution

    return "rng" if "rng" in inspect.signature(differential_evolution).parameters else "seed"


def optimize(study: Study, objective: tuple[str, str], *, constraints: Sequence[Constraint] = (), output: str,
             scheduler: str | None = None, workers: int | None = None, maxiter: int = 20, popsize: int = 10,
             tol: float = 0.01, seed: int = 0, batch: int = 8, progress: bool = False) -> OptimizeResult:
    """The best design of ``study`` for ``objective`` (``("metric", "min" or "max")``) under
    ``constraints`` (``("metric", ">=" or "<=", bound)``, every metric one of the study's), by
    :func:`scipy.optimize.differential_evolution` (``updating="deferred"``, no polishing)
    evaluating each generation on Dask.

    ``scheduler``: the address of an existing cluster ("tcp://host:8786"); else a
    :class:`distributed.LocalCluster` with ``workers`` worker processes (default one per core)
    of one thread each. Every design evaluated is streamed into the Parquet dataset ``output``
    (a folder, rows as :func:`xjoint.study.run` writes them, ``batch`` rows a part); designs
    stored there are read, not evaluated, so the same call restarted recomputes nothing.

    ``maxiter``, ``popsize`` (the population is ``popsize`` times the number of decision
    variables), ``tol``: scipy's; at most ``(maxiter + 1) * popsize * n`` designs are
    evaluated. ``seed`` makes the search, hence a restart, reproducible. Failed designs and
    designs violating a constraint score ``+inf`` (see the module's notes). The study's
    sampling (``sampling``, ``samples``, ``seed``) is not used. ``progress``: print the
    dashboard address and a line per generation (the initial population is generation 1)."""
    from scipy.optimize import differential_evolution

    for name, value, low in (("maxiter", maxiter, 1), ("popsize", popsize, 1), ("seed", seed, 0), ("batch", batch, 1)):
        _study._integer(name, value, low)
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not tol > 0.0:
        raise StudyError(f"tol: expected a number > 0, got {tol!r}")
    checked = _check(study, objective, constraints)
    variables = _variables(study.parameters)
    bounds = [(float(p.low), float(p.high)) for p in variables]  # type: ignore[arg-type]
    os.makedirs(output, exist_ok=True)
    with _study.dask_client(scheduler, workers) as client:
        dashboard = client.dashboard_link
        population = _Population(client, study, output, (objective[0], objective[1]), checked, batch, progress)
        if progress:
            print(f"optimize {study.name}: {objective[1]} {objective[0]} over {', '.join(p.name for p in variables)}, "
                  f"{popsize * len(variables)} designs a generation, {len(population.rows)} stored; dashboard {dashboard}")
        res = differential_evolution(population.energy, bounds, maxiter=maxiter, popsize=popsize, tol=tol,
                                     workers=population, updating="deferred", polish=False,
                                     **{_rng_keyword(): seed})
        if progress:
            print()
    history = population.history
    scores = [score(r, population.objective, checked) for r in history]
    best = None
    if scores and min(scores) < FAILED:
        best = history[int(np.argmin(scores))]
    return OptimizeResult(
        parameters=None if best is None else json.loads(best["parameters"]),
        x=None if best is None else population.x_of.get(best["design"]),
        value=None if best is None else float(best[objective[0]]),
        best=best, history=history, evaluated=population.evaluated, reused=len(history) - population.evaluated,
        nit=int(res.nit), nfev=int(res.nfev), success=bool(res.success), message=str(res.message), dashboard=dashboard)


__all__ = ["OptimizeResult", "FAILED", "optimize", "score", "changes_of"]
