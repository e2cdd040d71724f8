"""Recipes: a host for every bracket of a design, enumerated by clingo (``recipes.lp``).

A recipe fixes the elements (one per structural component: its body and the brackets
it hosts) and the assemblies (every connection that is not to its bracket's host). Every
connection is covered exactly once, inside an element or as an assembly, so no
assembly that closes a loop is lost (the seed lost 3 of the shelf's 12).

Recipe ids are derived from content: ``r`` and the first 10 hex digits of the SHA-1 of
the sorted ``bracket=host`` list, so one recipe has one id whatever the rules or the
limit. Bracket names are derived from the design (``T1`` is the T bracket holding the
first attach point in layout order), so ids are stable for a task file.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from asp.design import Design
from asp.solver import Atom, Program, SolveOutcome, fact, iter_atoms, time_left
from asp.status import RecipeStatus
from asp.strategies import (
    automorphisms,
    count_strategies,
    lex_leader_facts,
    rule_names,
    rule_preserving,
    strategy_id,
)
from asp.task import Task

DEFAULT_LIMIT = 2000


@dataclass(frozen=True)
class Element:
    """One structural component (the body) with the brackets it hosts."""

    id: str
    body: str
    kind: str
    brackets: tuple[str, ...]


@dataclass(frozen=True)
class Assembly:
    """A connection joining two elements: bracket's slot holds the other's attach point."""

    bracket: str
    slot: str
    attach_point: str
    elements: tuple[str, str]  # (the host's element, the element it joins)


@dataclass(frozen=True)
class Recipe:
    """A host for every bracket, with the elements and assemblies that follow."""

    id: str
    hosts: tuple[tuple[str, str], ...]  # (bracket, host), sorted by bracket
    elements: tuple[Element, ...]
    assemblies: tuple[Assembly, ...]
    strategy: str = ""  # the strategy id, the same for every recipe of one strategy

    def host_of(self, bracket: str) -> str:
        """The component hosting ``bracket``."""
        return dict(self.hosts)[bracket]

    def to_dict(self) -> dict:
        """The JSON form documented in docs/outputs.md."""
        return {
            "id": self.id,
            "strategy": self.strategy,
            "hosts": {b: h for b, h in self.hosts},
            "elements": [
                {"id": e.id, "body": e.body, "kind": e.kind, "brackets": list(e.brackets)}
                for e in self.elements
            ],
            "assemblies": [
                {
                    "bracket": a.bracket,
                    "slot": a.slot,
                    "attach_point": a.attach_point,
                    "elements": list(a.elements),
                }
                for a in self.assemblies
            ],
        }


def recipe_id(hosts: Sequence[tuple[str, str]]) -> str:
    """The content-derived id of a recipe (see the module docstring)."""
    text = ";".join(f"{b}={h}" for b, h in sorted(hosts))
    return "r" + hashlib.sha1(text.encode("utf-8")).hexdigest()[:10]


def build_recipe(design: Design, hosts: dict[str, str]) -> Recipe:
    """The recipe a host choice makes (independent of clingo: used by tests too)."""
    kinds = {n: k for n, k, _c in design.components}
    elements = tuple(
        Element(name, name, kinds[name], tuple(sorted(b for b, h in hosts.items() if h == name)))
        for name, _k, _c in design.components
    )
    assemblies = tuple(
        Assembly(c.bracket, c.slot, c.attach_point, (hosts[c.bracket], c.component))
        for c in design.connections
        if hosts[c.bracket] != c.component
    )
    pairs = tuple(sorted(hosts.items()))
    return Recipe(recipe_id(pairs), pairs, elements, assemblies)


def count_without_rules(design: Design) -> int:
    """The number of recipes with no rules: the product over brackets of the components joined."""
    return math.prod(len({c.component for c in design.joined(b)}) for b, _t in design.brackets)


@dataclass(frozen=True)
class RecipeResult:
    """The recipes found: status ok or none (with a reason naming the cause)."""

    status: RecipeStatus
    recipes: tuple[Recipe, ...]
    count: int | None  # exact, or None when only a lower bound is known
    count_at_least: int
    enumerated: int
    truncated: bool
    optimal_only: bool = False
    reason: str = ""
    core: tuple[str, ...] = ()
    distinct: int | None = None  # strategies: exact, or None when unknown
    automorphisms: int = 1  # the order of the design's automorphism group
    symmetry_used: int = 1  # the automorphisms that also keep the rules
    symmetry_note: str = ""


def recipe_facts(task: Task, design: Design) -> list[str]:
    """The input facts of ``recipes.lp`` (see doc.lp)."""
    facts = [fact("component", n, k) for n, k, _c in design.components]
    facts += [fact("bracket", n, t) for n, t in design.brackets]
    facts += [
        fact("joins", c.bracket, c.slot, c.component, c.attach_point) for c in design.connections
    ]
    if task.parts_mode == "manual":
        facts.append(fact("manual"))
        for i, part in enumerate(task.allowed_parts):
            pid = f"part{i + 1}"
            facts.append(fact("allowed_part", pid, part.component))
            facts += [fact("allowed_host", pid, a) for a in part.hosts]
    return facts


def _program(
    task: Task, design: Design, rules: Sequence[str | Path], extra: Sequence[str] = ()
) -> Program:
    files = ["recipes.lp", "distinct.lp"] if extra else ["recipes.lp"]
    prog = Program(files, [*recipe_facts(task, design), *extra])
    prog.add_user_rules(rules)
    prog.ground()
    return prog


def rule_assumptions(prog: Program) -> list[Atom]:
    """The assumptions that make a program with ``recipes.lp`` state the recipes: every
    user rule, a host for every bracket, and the manual parts, each to hold."""
    return (
        prog.assumption_atoms("_rule")
        + prog.assumption_atoms("_need")
        + prog.assumption_atoms("_part_ok")
    )


def enumerate_recipes(
    task: Task,
    design: Design,
    rules: Sequence[str | Path] = (),
    limit: int = DEFAULT_LIMIT,
    progress: Callable[[str], None] | None = None,
    distinct: bool = False,
    timeout: float | None = None,
) -> RecipeResult:
    """Enumerate recipes of a design under the task's part mode and the user's rules.

    Stops after ``limit`` recipes (0: no limit), or after ``timeout`` wall-clock
    seconds (the caller's cap; None: none), with the recipes found by then, or status
    ``unknown`` when none was found nor proven impossible. Without rules and in automatic part
    mode the counts are exact without enumerating (recipes: a product over brackets;
    strategies: Burnside's lemma); otherwise they are exact only when the enumeration
    finishes. With ``distinct``, one recipe per strategy is enumerated, the symmetry
    broken inside clingo by lex-leader constraints over the automorphisms that keep the
    rules.

    Raises
    ------
    RuleFileError
        When a rule file is missing, does not parse, or uses undefined predicates.
    """
    group = automorphisms(design)
    named = rule_names(rules) | {a for p in task.allowed_parts for a in p.hosts}
    kept = rule_preserving(design, group, named)
    note = ""
    if len(kept) < len(group):
        note = (
            f"the rules name particular components, brackets or attach points: symmetry breaking uses "
            f"the {len(kept)} of the design's {len(group)} automorphisms that keep them"
        )
    extra = lex_leader_facts(design, kept) if distinct and len(kept) > 1 else []
    prog = _program(task, design, rules, extra)
    assumptions = rule_assumptions(prog)

    def tick(n: int) -> None:
        if progress is not None and n % 10000 == 0:
            progress(f"recipes: {n} enumerated")

    out = prog.solve(limit=limit, assumptions=assumptions, on_model=tick, timeout=timeout)
    common = {"automorphisms": len(group), "symmetry_used": len(kept), "symmetry_note": note}
    if not out.satisfiable and not out.unsatisfiable:
        why = "the time limit came before the recipe search found one or proved there is none"
        return RecipeResult(
            RecipeStatus.UNKNOWN,
            (),
            None,
            0,
            0,
            False,
            out.optimal_only,
            why,
            (why,),
            None,
            **common,
        )
    if not out.satisfiable:
        words = explain(task, design, rules, out)
        return RecipeResult(
            RecipeStatus.NONE,
            (),
            0,
            0,
            0,
            False,
            out.optimal_only,
            "no recipe: " + "; ".join(words),
            tuple(words),
            0,
            **common,
        )
    recipes = []
    for model in out.models:
        hosts = {str(b): str(h) for b, h in iter_atoms(model, "host")}
        recipes.append(
            replace(build_recipe(design, hosts), strategy=strategy_id(design, group, hosts))
        )
    recipes.sort(key=lambda r: r.id)
    finished = out.exhausted
    n = len(recipes)
    unrestricted = not rules and task.parts_mode == "automatic"
    exact: int | None = count_without_rules(design) if unrestricted else (n if finished else None)
    if unrestricted:
        strategies: int | None = count_strategies(design, group)
    elif not finished:
        strategies = None
    elif distinct:
        strategies = n
    else:
        strategies = len({strategy_id(design, kept, dict(r.hosts)) for r in recipes})
    return RecipeResult(
        RecipeStatus.OK,
        tuple(recipes),
        exact,
        exact if exact is not None else n,
        n,
        not finished,
        out.optimal_only,
        distinct=strategies,
        **common,
    )


def explain(
    task: Task, design: Design, rules: Sequence[str | Path], first: SolveOutcome
) -> list[str]:
    """Why no recipe exists: a minimal set of rules, brackets and parts, in words.

    Starts from clingo's core of failed assumptions and drops each member whose
    removal keeps the problem unsatisfiable (deletion-based minimisation).
    """
    core = list(first.core)
    for atom in list(core):
        trial = [a for a in core if a != atom]
        prog = _program(task, design, rules)
        if not prog.solve(limit=1, assumptions=trial).satisfiable:
            core = trial
    prog = _program(task, design, rules)
    return [_describe(a, prog, design) for a in core]


def _describe(atom: Atom, prog: Program, design: Design) -> str:
    name, args = atom
    if name == "_rule":
        rule = prog.user_rules[int(args[0])]
        return f"rule {rule.path}:{rule.line} `{rule.text}`"
    if name == "_need":
        b = str(args[0])
        held = ", ".join(f"{c.component}.{c.attach_point}" for c in design.joined(b))
        return f"bracket {b} ({design.type_of(b)}, joining {held}) needs a host"
    comp = str(args[0])
    return f"component {comp} ({design.kind_of(comp)}) must match an allowed part (parts.allowed)"


_FIX = "#external _fix(X,H) : joins(X,_,H,_).\n:- _fix(X,H), not host(X,H).\n"


def _fixing_program(task: Task, design: Design, rules: Sequence[str | Path]) -> Program:
    prog = Program(["recipes.lp"], [*recipe_facts(task, design), _FIX])
    prog.add_user_rules(rules)
    prog.ground()
    return prog


def check_recipe(
    task: Task,
    design: Design,
    rules: Sequence[str | Path],
    hosts: dict[str, str],
    timeout: float | None = None,
) -> tuple[bool, tuple[tuple[str, str], ...]]:
    """Whether the rules allow a host choice; if not, a minimal set of its hosts that
    they reject together (clingo's core, shrunk by deletion), to cut it as a whole.
    Within ``timeout`` wall-clock seconds (None: no limit): a choice not shown allowed
    by then counts as rejected, whole."""
    clock = time.monotonic()
    prog = _fixing_program(task, design, rules)
    base = rule_assumptions(prog)
    fixes: list[Atom] = [("_fix", (b, h)) for b, h in sorted(hosts.items())]
    out = prog.solve(limit=1, assumptions=[*base, *fixes], timeout=time_left(timeout, clock))
    if out.satisfiable:
        return True, ()
    core = [a for a in out.core if a[0] == "_fix"] or fixes
    for atom in list(core):
        trial = [a for a in core if a != atom]
        left = time_left(timeout, clock)
        if prog.solve(limit=1, assumptions=[*base, *trial], timeout=left).unsatisfiable:
            core = trial
    return False, tuple((str(a[1][0]), str(a[1][1])) for a in core)


def host_domains(
    task: Task, design: Design, rules: Sequence[str | Path], timeout: float | None = None
) -> dict[str, tuple[str, ...]]:
    """For every bracket, the components that host it in at least one recipe under the
    rules: the unary rules (a bracket never on a panel) become domains. Within
    ``timeout`` wall-clock seconds (None: no limit): a host not proven impossible by
    then is kept."""
    clock = time.monotonic()
    prog = _fixing_program(task, design, rules)
    base = rule_assumptions(prog)
    out: dict[str, tuple[str, ...]] = {}
    for b, _t in design.brackets:
        keep = []
        for h in sorted({c.component for c in design.joined(b)}):
            found = prog.solve(
                limit=1, assumptions=[*base, ("_fix", (b, h))], timeout=time_left(timeout, clock)
            )
            if not found.unsatisfiable:
                keep.append(h)
        out[b] = tuple(keep)
    return out
