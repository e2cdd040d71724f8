"""The ``coassembly`` command line: ``main(argv=None) -> int``.

Exit status (DESIGN.md): 0 solved; 1 well-formed but no solution (the cause is named);
2 bad input (the file and field or line are named). Results go to stdout, progress
and warnings to stderr.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import Any

from asp.errors import AspError
from cpsat.errors import CpsatError
from tmp.errors import TmpError
from tmp.io import dumps_json
from tmp.progress import Progress

EXIT_OK, EXIT_UNSOLVED, EXIT_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse that raises instead of exiting, so main() can return the status."""

    def error(self, message: str) -> Any:  # type: ignore[override]
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _parser() -> _Parser:
    common = _Parser(add_help=False)
    common.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    p = _Parser(
        prog="coassembly",
        description="Declarative task-and-motion planning for human-robot assembly.",
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    c = sub.add_parser("check", parents=[common], help="validate task files and summarise them")
    c.add_argument("tasks", nargs="+", metavar="TASK")
    c.set_defaults(run=_cmd_check)

    r = sub.add_parser(
        "recipes", parents=[common], help="derive the design and enumerate the recipes"
    )
    r.add_argument("task", metavar="TASK")
    r.add_argument("--json", action="store_true", help="one JSON document on stdout")
    r.add_argument(
        "--limit",
        type=_nonnegative,
        default=None,
        help="stop after N recipes (0: all; default 2000)",
    )
    r.add_argument(
        "--rules", action="append", default=[], metavar="FILE.lp", help="user rules (repeatable)"
    )
    r.add_argument(
        "--design",
        type=_positive,
        default=None,
        metavar="N",
        help="pick design N when several exist",
    )
    r.add_argument(
        "--distinct",
        action="store_true",
        help="one recipe per strategy (symmetry broken in clingo)",
    )
    r.set_defaults(run=_cmd_recipes)
    return p


def _nonnegative(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, found {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, found {n}")
    return n


def _positive(text: str) -> int:
    n = _nonnegative(text)
    if n == 0:
        raise argparse.ArgumentTypeError("expected a whole number >= 1, found 0")
    return n


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status instead of exiting."""
    try:
        args = _parser().parse_args(argv)
    except _UsageError as exc:
        print(exc, file=sys.stderr)
        return EXIT_INPUT
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    progress = Progress(quiet=args.quiet)
    run: Callable[[argparse.Namespace, Progress], int] = args.run
    try:
        return run(args, progress)
    except (AspError, CpsatError, TmpError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


# ---------------------------------------------------------------------------- check


def _cmd_check(args: argparse.Namespace, progress: Progress) -> int:
    from asp.task import load_task

    for path in args.tasks:
        task = load_task(path)
        for w in task.warnings:
            progress.warn(w)
        print(_summary(task))
    return EXIT_OK


def _summary(task: Any) -> str:
    needs = task.needs()
    structural = ", ".join(f"{needs.get(c.name, 0)} {c.name}" for c in task.components)
    brackets = ", ".join(
        f"{needs.get(b.name, 0)} {b.name}" for b in task.brackets if needs.get(b.name)
    )
    screws = ", ".join(f"{needs.get(s.name, 0)} {s.name}" for s in task.screws if needs.get(s.name))
    points = sum(len(c.attach) * c.recurrence for c in task.configurations)
    lines = [
        f"{task.path}: task {task.name}: ok",
        f"  components   {structural}",
        f"  brackets     {brackets}",
        f"  attach points {points} taking a bracket (connections), in {len(task.configurations)} configurations",
        f"  screws       {screws}",
        f"  layout       {'given, ' + str(len(task.layout)) + ' placements' if task.layout else 'none'}; "
        f"parts {task.parts_mode}; {len(task.operations)} operation templates",
    ]
    return "\n".join(lines)


# -------------------------------------------------------------------------- recipes


def _pick_design(task: Any, choice: int | None, progress: Progress) -> tuple[Any, Any, str]:
    """The design to work on, or (None, result, reason) when there is none to pick."""
    from asp.design import derive_designs

    progress.say(f"{task.name}: deriving the design")
    result = derive_designs(task, progress=progress.say)
    if result.status == "none":
        return None, result, result.reason
    if choice is not None:
        if choice > len(result.designs):
            return None, result, f"--design {choice}: there are only {len(result.designs)} designs"
        return result.designs[choice - 1], result, ""
    if result.status == "ambiguous":
        return None, result, result.reason
    return result.designs[0], result, ""


def _cmd_recipes(args: argparse.Namespace, progress: Progress) -> int:
    from asp.recipes import DEFAULT_LIMIT, enumerate_recipes
    from asp.task import load_task

    task = load_task(args.task)
    for w in task.warnings:
        progress.warn(w)
    design, designs, why = _pick_design(task, args.design, progress)
    if design is None:
        if args.json:
            print(dumps_json(_designs_json(task, designs, why)), end="")
        else:
            print(f"{task.name}: {why}")
            for i, d in enumerate(designs.designs[:3], 1):
                print(f"design {i}:")
                for line in d.describe():
                    print(f"  {line}")
            for line in designs.differences()[:5]:
                print(f"  {line}")
        return EXIT_UNSOLVED
    limit = DEFAULT_LIMIT if args.limit is None else args.limit
    progress.say(f"{task.name}: enumerating recipes (limit {limit or 'none'})")
    result = enumerate_recipes(
        task, design, args.rules, limit=limit, progress=progress.say, distinct=args.distinct
    )
    if result.symmetry_note:
        progress.warn(result.symmetry_note)
    progress.say(f"{task.name}: {result.enumerated} recipes enumerated")
    if args.json:
        doc = _designs_json(task, designs, result.reason)
        doc.update(
            {
                "design": args.design or 1,
                "count": result.count,
                "count_at_least": result.count_at_least,
                "enumerated": result.enumerated,
                "truncated": result.truncated,
                "optimal_only": result.optimal_only,
                "distinct": result.distinct,
                "automorphisms": result.automorphisms,
                "symmetry_used": result.symmetry_used,
                "symmetry_note": result.symmetry_note,
                "only_distinct": args.distinct,
                "status": result.status,
                "recipes": [r.to_dict() for r in result.recipes],
            }
        )
        print(dumps_json(doc), end="")
    else:
        _print_recipes(task, design, result)
    return EXIT_OK if result.status == "ok" else EXIT_UNSOLVED


def _designs_json(task: Any, designs: Any, reason: str) -> dict[str, Any]:
    return {
        "task": task.name,
        "designs": len(designs.designs),
        "designs_complete": designs.complete,
        "reason": reason,
        "design_list": [
            {
                "components": [
                    {"name": n, "kind": k, "configuration": c} for n, k, c in d.components
                ],
                "brackets": [
                    {
                        "name": b,
                        "type": t,
                        "joins": [
                            {
                                "component": c.component,
                                "attach_point": c.attach_point,
                                "slot": c.slot,
                            }
                            for c in d.joined(b)
                        ],
                    }
                    for b, t in d.brackets
                ],
            }
            for d in designs.designs[:10]
        ],
    }


def _print_recipes(task: Any, design: Any, result: Any) -> None:
    if result.status != "ok":
        print(f"{task.name}: {result.reason}")
        return
    count = f"{result.count}" if result.count is not None else f"at least {result.count_at_least}"
    strategies = f"{result.distinct}" if result.distinct is not None else "an unknown number of"
    n_conn = len(design.connections)
    print(
        f"{task.name}: 1 design ({len(design.components)} components, {len(design.brackets)} brackets, "
        f"{n_conn} connections, {result.automorphisms} automorphisms); {count} recipes in {strategies} strategies"
        + (" (optimal under the rules' preferences)" if result.optimal_only else "")
    )
    if result.truncated:
        print(
            f"  listing the first {result.enumerated} (--limit); the count is {'exact' if result.count is not None else 'a lower bound'}"
        )
    for r in result.recipes:
        elems = " | ".join(
            e.body + (" + " + ", ".join(e.brackets) if e.brackets else "") for e in r.elements
        )
        print(
            f"{r.id} (strategy {r.strategy}): {len(r.elements)} elements, {len(r.assemblies)} assemblies"
        )
        print(f"  elements    {elems}")
        asm = ", ".join(f"{a.bracket}: {a.elements[0]}-{a.elements[1]}" for a in r.assemblies)
        print(f"  assemblies  {asm}")


if __name__ == "__main__":
    sys.exit(main())
