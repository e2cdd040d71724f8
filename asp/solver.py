"""The clingo boundary: rule files, facts, user rules, solving. No Symbol leaves here.

Facts are built as text from plain Python values (``fact("instance", "D_1", "dowel")``)
and models come back as sorted tuples of plain values, so the rest of ``asp`` never
touches a clingo object.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import clingo  # noqa: TID251 (the engine's own package)
import clingo.ast as cast  # noqa: TID251 (the engine's own package)

from asp.errors import RuleFileError

Value = str | int
Atom = tuple[str, tuple[Value, ...]]

#: The predicates of the contract (doc.lp) that a user rule may use, by name/arity.
CONTRACT = {
    ("component", 2),
    ("bracket", 2),
    ("joins", 4),
    ("host", 2),
    ("hosted_at", 2),
    ("assembly", 4),
    ("manual", 0),
    ("allowed_part", 2),
    ("allowed_host", 2),
}

_LOCATION = re.compile(
    r"^(?P<file>.*?):(?P<line>\d+):(?P<col>\d+)(?:-\d+(?::\d+)?)?: (?P<msg>.*)$", re.S
)


def rule_text(name: str) -> str:
    """The text of a packaged rule file (``asp/rules/NAME``)."""
    return resources.files("asp").joinpath("rules", name).read_text(encoding="utf-8")


def _term(v: Value) -> str:
    if isinstance(v, bool):
        raise TypeError("booleans are not ASP terms")
    if isinstance(v, int):
        return str(v)
    escaped = v.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{escaped}"'


def fact(pred: str, *args: Value) -> str:
    """One ASP fact from plain values: strings become ASP strings."""
    if not args:
        return f"{pred}."
    return f"{pred}({','.join(_term(a) for a in args)})."


def _value(sym: clingo.Symbol) -> Value:
    if sym.type == clingo.SymbolType.Number:
        return sym.number
    if sym.type == clingo.SymbolType.String:
        return sym.string
    return str(sym)


@dataclass(frozen=True)
class UserRule:
    """One integrity constraint of a user rule file, for explanations."""

    index: int
    path: str
    line: int
    text: str


@dataclass(frozen=True)
class SolveOutcome:
    """What one call of :meth:`Program.solve` found."""

    models: tuple[tuple[Atom, ...], ...]
    exhausted: bool  # the search space was explored completely
    satisfiable: bool
    core: tuple[Atom, ...]  # failed assumptions when unsatisfiable
    optimal_only: bool
    unsatisfiable: bool = False  # proven: no model (not just none found before a cut)


@dataclass(frozen=True)
class Optimum:
    """What one call of :meth:`Program.optimize` found."""

    model: tuple[Atom, ...] | None  # the best model found; None when there is none
    cost: tuple[int, ...]
    satisfiable: bool | None  # None: not known when the budget or the deadline struck
    proven: bool  # the model is optimal, or no model exists
    core: tuple[Atom, ...]  # failed assumptions when unsatisfiable


class _Collector:
    """Gathers clingo's messages so errors can be reported with file and line."""

    def __init__(self) -> None:
        self.messages: list[tuple[clingo.MessageCode, str]] = []

    def __call__(self, code: clingo.MessageCode, message: str) -> None:
        self.messages.append((code, message))


class Program:
    """A clingo control with packaged rules, facts and (transformed) user rules."""

    def __init__(
        self, rule_files: Sequence[str], facts: Iterable[str], args: Sequence[str] = ()
    ) -> None:
        self._log = _Collector()
        self._ctl = clingo.Control(["--warn=none", *args], logger=self._log, message_limit=50)
        for name in rule_files:
            self._ctl.add("base", [], rule_text(name))
        self._ctl.add("base", [], "\n".join(facts))
        self.user_rules: list[UserRule] = []
        self._user_paths: list[str] = []
        self.has_preferences = False

    def add_user_rules(self, paths: Sequence[str | Path]) -> None:
        """Parse user rule files; give each integrity constraint an assumption.

        Raises
        ------
        RuleFileError
            When a file is missing, does not parse, or uses a predicate that neither
            the contract (doc.lp) nor any of its own rules defines.
        """
        for raw in paths:
            path = str(raw)
            try:
                text = Path(path).read_text(encoding="utf-8")
            except FileNotFoundError:
                raise RuleFileError(path, None, "no such rule file") from None
            except (OSError, UnicodeDecodeError) as exc:
                raise RuleFileError(path, None, f"cannot read: {exc}") from None
            statements: list[cast.AST] = []
            log = _Collector()
            try:
                cast.parse_files([path], statements.append, logger=log, message_limit=5)
            except RuntimeError:
                raise _rule_error(path, log.messages) from None
            self._check_defined(path, statements)
            lines = text.splitlines()
            with cast.ProgramBuilder(self._ctl) as builder:
                for stm in statements:
                    builder.add(self._transform(stm, path, lines))
            self._user_paths.append(path)

    def _check_defined(self, path: str, statements: list[cast.AST]) -> None:
        heads: set[tuple[str, int]] = set()
        used: list[tuple[str, int, int]] = []

        def visit(node: Any, in_head: bool) -> None:
            if isinstance(node, cast.AST):
                if (
                    node.ast_type == cast.ASTType.SymbolicAtom
                    and node.symbol.ast_type == cast.ASTType.Function
                ):
                    sig = (node.symbol.name, len(node.symbol.arguments))
                    (
                        heads.add(sig)
                        if in_head
                        else used.append((*sig, node.symbol.location.begin.line))
                    )
                    return
                for key in node.child_keys:
                    child = getattr(node, key)
                    visit(child, in_head and key != "body" and key != "condition")
            elif isinstance(node, list | tuple | cast.ASTSequence):
                for item in node:
                    visit(item, in_head)

        for stm in statements:
            if stm.ast_type == cast.ASTType.Rule:
                visit(stm.head, True)
                visit(stm.body, False)
            else:
                visit(stm, False)
        for name, arity, line in used:
            if name.startswith("_"):
                raise RuleFileError(
                    path, line, f"{name}/{arity}: names starting with _ are reserved"
                )
            if (name, arity) not in CONTRACT and (name, arity) not in heads:
                raise RuleFileError(
                    path,
                    line,
                    f"{name}/{arity} is not a predicate of the rule contract (see asp/rules/doc.lp) "
                    "and no rule of this file defines it",
                )

    def _transform(self, stm: cast.AST, path: str, lines: list[str]) -> cast.AST:
        if stm.ast_type == cast.ASTType.Minimize:
            self.has_preferences = True
            return stm
        if stm.ast_type != cast.ASTType.Rule:
            return stm
        head = stm.head
        is_constraint = (
            head.ast_type == cast.ASTType.Literal
            and head.atom.ast_type == cast.ASTType.BooleanConstant
            and not head.atom.value
        )
        if not is_constraint:
            return stm
        k = len(self.user_rules)
        line = stm.location.begin.line
        end = stm.location.end.line
        text = " ".join(x.strip() for x in lines[line - 1 : end]).strip()
        self.user_rules.append(UserRule(k, path, line, text))
        loc = stm.location
        self._ctl.add("base", [], f"#external _rule({k}).")
        guard = cast.Literal(
            loc,
            cast.Sign.NoSign,
            cast.SymbolicAtom(
                cast.Function(loc, "_rule", [cast.SymbolicTerm(loc, clingo.Number(k))], False)
            ),
        )
        return stm.update(body=[*stm.body, guard])

    def ground(self) -> None:
        """Ground the program; a user rule that cannot be grounded is a RuleFileError."""
        try:
            self._ctl.ground([("base", [])])
        except RuntimeError:
            raise _rule_error(
                self._user_paths[-1] if self._user_paths else "<rules>", self._log.messages
            ) from None

    def assumption_atoms(self, name: str) -> list[Atom]:
        """The externals called ``name`` that grounding produced."""
        out = []
        for sa in self._ctl.symbolic_atoms.by_signature(name, 1):
            if sa.is_external:
                out.append((name, tuple(_value(a) for a in sa.symbol.arguments)))
        return sorted(out)

    def solve(
        self,
        limit: int = 0,
        assumptions: Sequence[Atom] = (),
        on_model: Callable[[int], None] | None = None,
        timeout: float | None = None,
    ) -> SolveOutcome:
        """Enumerate up to ``limit`` models (0: all) under assumptions that must hold,
        for at most ``timeout`` wall-clock seconds (None: no limit; a search it cuts is
        neither exhausted nor unsatisfiable).

        With preferences (``#minimize`` in a user rule file) only optimal models are
        returned.
        """
        self._ctl.configuration.solve.models = str(limit)
        if self.has_preferences:
            self._ctl.configuration.solve.opt_mode = "optN"
        lits = [(_symbol(a), True) for a in assumptions]
        for sym, _ in lits:
            # An external is false until released; only a free atom can be assumed.
            self._ctl.assign_external(sym, None)
        models: list[tuple[Atom, ...]] = []

        def take(model: clingo.Model) -> None:
            if self.has_preferences and not model.optimality_proven:
                return
            atoms = tuple(
                sorted(
                    (s.name, tuple(_value(a) for a in s.arguments))
                    for s in model.symbols(shown=True)
                )
            )
            models.append(atoms)
            if on_model is not None:
                on_model(len(models))

        with self._ctl.solve(assumptions=lits, on_model=take, async_=True) as handle:
            _wait(handle, timeout)
            result = handle.get()
            # An asynchronous solve gives its core by the handle, not by on_core.
            failed = self._failed(assumptions, handle.core()) if result.unsatisfiable else ()
        return SolveOutcome(
            tuple(models),
            bool(result.exhausted),
            bool(result.satisfiable) or bool(models),
            failed,
            self.has_preferences,
            bool(result.unsatisfiable),
        )

    def optimize(
        self,
        assumptions: Sequence[Atom] = (),
        timeout: float | None = None,
        first: bool = False,
        conflicts: int | None = None,
    ) -> Optimum:
        """The best model under the program's ``#minimize`` and assumptions that must hold.

        Stops after ``timeout`` wall-clock seconds (never, with None) or ``conflicts``
        conflicts (a budget that makes the result reproducible) with the best model
        found so far, not proven optimal; with ``first``, at the first model (to learn
        whether there is one).
        """
        self._ctl.configuration.solve.solve_limit = (
            "umax,umax" if conflicts is None else f"{conflicts},umax"
        )
        self._ctl.configuration.solve.models = "1" if first else "0"
        self._ctl.configuration.solve.opt_mode = "opt"
        lits = [(_symbol(a), True) for a in assumptions]
        for sym, _ in lits:
            self._ctl.assign_external(sym, None)
        best: list[tuple[tuple[Atom, ...], tuple[int, ...]]] = []

        def take(model: clingo.Model) -> None:
            atoms = tuple(
                sorted(
                    (s.name, tuple(_value(a) for a in s.arguments))
                    for s in model.symbols(shown=True)
                )
            )
            best[:] = [(atoms, tuple(model.cost))]

        with self._ctl.solve(assumptions=lits, on_model=take, async_=True) as handle:
            _wait(handle, timeout)
            result = handle.get()
            # An asynchronous solve gives its core by the handle, not by on_core.
            failed = self._failed(assumptions, handle.core()) if result.unsatisfiable else ()
        model, cost = best[0] if best else (None, ())
        satisfiable = True if best else (False if result.unsatisfiable else None)
        return Optimum(model, cost, satisfiable, bool(result.exhausted), failed)

    def _failed(self, assumptions: Sequence[Atom], core: Sequence[int]) -> tuple[Atom, ...]:
        """The assumptions whose literals clingo's core names."""
        by_lit = {}
        for a in assumptions:
            sa = self._ctl.symbolic_atoms[_symbol(a)]
            if sa is not None:
                by_lit[sa.literal] = a
        return tuple(sorted({by_lit[x] for x in core if x in by_lit}))


def _symbol(atom: Atom) -> clingo.Symbol:
    name, args = atom
    return clingo.Function(
        name, [clingo.Number(a) if isinstance(a, int) else clingo.String(a) for a in args]
    )


def _rule_error(path: str, messages: list[tuple[clingo.MessageCode, str]]) -> RuleFileError:
    for _code, msg in messages:
        m = _LOCATION.match(msg.strip())
        if m:
            text = m.group("msg").splitlines()[0].replace("error: ", "").replace("info: ", "")
            file = path if m.group("file") in ("<string>", "<block>") else m.group("file")
            return RuleFileError(file, int(m.group("line")), text)
    text = messages[0][1].strip().splitlines()[0] if messages else "cannot be read by clingo"
    return RuleFileError(path, None, text)


def iter_atoms(model: tuple[Atom, ...], name: str) -> Iterator[tuple[Value, ...]]:
    """The argument tuples of the atoms called ``name`` in a model."""
    for n, args in model:
        if n == name:
            yield args


def time_left(timeout: float | None, clock: float) -> float | None:
    """What is left of ``timeout`` wall-clock seconds since ``clock`` (on
    :func:`time.monotonic`), never negative; None: no limit."""
    return None if timeout is None else max(0.0, timeout - (time.monotonic() - clock))


def _wait(handle: clingo.SolveHandle, timeout: float | None) -> None:
    """Wait for an asynchronous solve in short steps, so that Ctrl-C (KeyboardInterrupt,
    delivered only between bytecodes of the main thread) cancels it at once and
    propagates; cancel it after ``timeout`` wall-clock seconds (None: no limit)."""
    deadline = None if timeout is None else time.monotonic() + timeout
    try:
        while True:
            step = 0.05 if deadline is None else min(0.05, deadline - time.monotonic())
            if step <= 0:
                handle.cancel()
                return
            if handle.wait(step):
                return
    except KeyboardInterrupt:
        handle.cancel()
        raise
