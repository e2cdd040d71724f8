"""The ``coassembly`` command line: ``main(argv=None) -> int``.

Exit status (docs/design.md): 0 solved; 1 well-formed but no solution (the cause is named);
2 bad input (the file and field or line are named). Results go to stdout, progress
and warnings to stderr.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

from asp.errors import AspError
from asp.status import DesignStatus, RecipeStatus
from cpsat.errors import CpsatError
from cpsat.params import SolveParams, cut, deadline_in
from tmp import ids
from tmp.effort import DEFAULT, EFFORTS, Effort, effort_from_text
from tmp.errors import EffortError, TmpError
from tmp.io import dumps_json
from tmp.progress import Progress

EXIT_OK, EXIT_UNSOLVED, EXIT_INPUT = 0, 1, 2
WORKERS_HELP = (
    "CP-SAT workers (default 1): the portfolio's searches run N at a time; without "
    "--nondeterministic a run is reproducible for one N, but N changes the result "
    "(docs/scheduler.md)"
)

NONDET_HELP = (
    "CP-SAT's parallel portfolio with a wall-clock limit: proves more, faster, with "
    "--workers 2 or more, but runs are not reproducible"
)

EFFORT_HELP = (
    "how hard to search: quick, default or thorough, or a number of deterministic "
    "seconds per solve; the same input, seed and effort give the same result on any "
    "machine load (docs/outputs.md)"
)

TIME_LIMIT_HELP = (
    "a wall-clock cap, in seconds, on everything after the inputs are read: the "
    "command ends then with the best it has and says it was cut (default: no cap)"
)


class _Parser(argparse.ArgumentParser):
    """argparse that raises instead of exiting, so main() can return the status."""

    def error(self, message: str) -> Any:  # type: ignore[override]
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _parser() -> _Parser:
    """The command line: one subcommand per step of the pipeline."""
    common = _Parser(add_help=False)
    common.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    p = _Parser(
        prog="coassembly",
        description="Declarative task-and-motion planning for human-robot assembly.",
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    adders = (_add_check, _add_recipes, _add_graph, _add_plans, _add_schedule, _add_solve)
    for add in (*adders, _add_motion):
        add(sub, common)
    return p


def _add_check(sub, common: _Parser) -> None:
    """``coassembly check TASK...``."""
    c = sub.add_parser("check", parents=[common], help="validate task files and summarise them")
    c.add_argument("tasks", nargs="+", metavar="TASK")
    c.add_argument("--scene", metavar="FILE", help="for the anchors (default: the default cell)")
    c.set_defaults(run=_cmd_check)


def _add_recipes(sub, common: _Parser) -> None:
    """``coassembly recipes TASK``."""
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


def _add_graph(sub, common: _Parser) -> None:
    """``coassembly graph TASK``."""
    g = sub.add_parser("graph", parents=[common], help="the planning graph of a recipe")
    g.add_argument("task", metavar="TASK")
    g.add_argument(
        "--recipe",
        metavar="ID",
        help="a recipe id, or hosts BRACKET=HOST,... (default: the first found)",
    )
    g.add_argument(
        "--anchor", metavar="ELEMENT", help="the element built in place (default: most brackets)"
    )
    g.add_argument("--format", choices=("dot", "graphml", "json", "png"), default=None)
    g.add_argument("--expand", action="store_true", help="show every operation, coloured by agent")
    g.add_argument("--out", metavar="FILE", help="write here (the format follows the suffix)")
    g.add_argument("--scene", metavar="FILE")
    g.add_argument("--design", type=_positive, default=None, metavar="N")
    g.set_defaults(run=_cmd_graph)


def _add_plans(sub, common: _Parser) -> None:
    """``coassembly plans TASK``."""
    pl = sub.add_parser(
        "plans", parents=[common], help="task plans: orders of a recipe's operations"
    )
    pl.add_argument("task", metavar="TASK")
    pl.add_argument("--recipe", metavar="ID")
    pl.add_argument("--anchor", metavar="ELEMENT")
    pl.add_argument(
        "--limit", type=_positive, default=3, help="how many plans to print (default 3)"
    )
    pl.add_argument("--scene", metavar="FILE")
    pl.add_argument("--design", type=_positive, default=None, metavar="N")
    pl.set_defaults(run=_cmd_plans)


def _add_schedule(sub, common: _Parser) -> None:
    """``coassembly schedule TASK``."""
    s = sub.add_parser("schedule", parents=[common], help="schedule one recipe with CP-SAT")
    s.add_argument("task", metavar="TASK")
    s.add_argument("--recipe", metavar="ID")
    s.add_argument("--scene", metavar="FILE")
    _add_robot_times(s)
    _add_effort(s)
    s.add_argument("--workers", type=_positive, default=1, metavar="N", help=WORKERS_HELP)
    s.add_argument("--seed", type=_nonnegative, default=0, metavar="N")
    s.add_argument("--nondeterministic", action="store_true", help=NONDET_HELP)
    s.add_argument("--json", action="store_true")
    s.add_argument("--gantt", metavar="FILE", help="write the Gantt chart (.png or .svg)")
    s.add_argument("--design", type=_positive, default=None, metavar="N")
    s.set_defaults(run=_cmd_schedule)


def _add_solve(sub, common: _Parser) -> None:
    """``coassembly solve TASK``."""
    v = sub.add_parser("solve", parents=[common], help="the best plans: task to ranked schedules")
    v.add_argument("task", metavar="TASK")
    v.add_argument(
        "--top", type=_positive, default=3, metavar="K", help="how many plans (default 3)"
    )
    v.add_argument("--out", metavar="DIR", help="write plans.json, Gantt charts and graphs here")
    v.add_argument("--json", action="store_true", help="print plans.json on stdout")
    v.add_argument("--scene", metavar="FILE")
    _add_robot_times(v)
    v.add_argument("--rules", action="append", default=[], metavar="FILE.lp")
    v.add_argument(
        "--objective", choices=("makespan",), default="makespan", help="what ranks plans"
    )
    _add_effort(v)
    v.add_argument("--workers", type=_positive, default=1, metavar="N", help=WORKERS_HELP)
    v.add_argument("--seed", type=_nonnegative, default=0, metavar="N")
    v.add_argument("--nondeterministic", action="store_true", help=NONDET_HELP)
    v.add_argument(
        "--method",
        choices=("enumerate", "choose"),
        default=None,
        help="default: by the number of recipes",
    )
    v.add_argument(
        "--sample",
        type=_nonnegative,
        default=0,
        metavar="N",
        help="also schedule N random recipes (choose)",
    )
    v.add_argument(
        "--max-recipes",
        type=_positive,
        default=None,
        metavar="N",
        help="schedule at most N recipes (enumerate; default: the effort's, 30 for default); "
        "the ranking says what is unproven",
    )
    v.add_argument("--design", type=_positive, default=None, metavar="N")
    v.set_defaults(run=_cmd_solve)


def _add_motion(sub, common: _Parser) -> None:
    """``coassembly motion TASK``."""
    m = sub.add_parser(
        "motion",
        parents=[common],
        help="plan, certify and time every robot operation of a recipe in simulation",
    )
    m.add_argument("task", metavar="TASK")
    which = m.add_mutually_exclusive_group()
    which.add_argument(
        "--recipe",
        metavar="ID",
        help="a recipe id, or hosts BRACKET=HOST,... (default: the first with a placement order)",
    )
    which.add_argument("--all-recipes", action="store_true", help="every recipe of the task")
    m.add_argument("--scene", metavar="FILE")
    m.add_argument("--json", action="store_true", help="one JSON document on stdout")
    m.add_argument(
        "--samples",
        type=_positive_hz,
        default=None,
        metavar="HZ",
        help="with --json, each trajectory sampled at HZ (default: none, to keep it small)",
    )
    m.add_argument(
        "--out",
        metavar="DIR",
        help="key frames: a picture of each transfer's and move's grasp and release, "
        "with its path (frames.json lists them; one folder per recipe with --all-recipes)",
    )
    m.add_argument(
        "--no-cache",
        action="store_true",
        help="plan every operation again, ignoring and not filling the motion cache "
        "($COASSEMBLY_CACHE, else $XDG_CACHE_HOME/coassembly/motion)",
    )
    m.add_argument(
        "--jobs",
        type=_positive,
        default=None,
        metavar="N",
        help="plan in N worker processes (default: one per core; the results are the same)",
    )
    m.add_argument("--design", type=_positive, default=None, metavar="N")
    m.set_defaults(run=_cmd_motion)


def _add_robot_times(parser: _Parser) -> None:
    """``--robot-times``: the robot's durations from measured motion or the templates."""
    parser.add_argument(
        "--robot-times",
        choices=("nominal", "motion"),
        default="nominal",
        help="robot durations: the templates' nominal constants (default, for now) or "
        "measured in simulation (coassembly motion, per spot; cached)",
    )
    parser.add_argument(
        "--symmetric-times",
        action="store_true",
        help="with measured times: round each robot duration up to the largest over its "
        "symmetry orbit (interchangeable legs), so symmetric schedules are pruned again",
    )


def _with_robot_times(args: argparse.Namespace, task: Any, design: Any, scene: Any) -> Any:
    """The scene with the robot times ``--robot-times`` asks for; measured motion needs
    the task's layout and the scene's workcell."""
    from dataclasses import replace

    from tmp.anchoring import fixture_report

    times = getattr(args, "robot_times", "nominal")
    if times == "motion" and fixture_report(task, design, scene) is None:
        raise _BadFlag(
            "--robot-times motion: the task needs a layout and the scene a workcell "
            "(docs/task-format.md, docs/scene-format.md)"
        )
    symmetric = getattr(args, "symmetric_times", False)
    if symmetric and times != "motion":
        raise _BadFlag("--symmetric-times: only with --robot-times motion")
    return replace(scene, robot_times=times, symmetric_times=symmetric)


def _add_effort(parser: _Parser) -> None:
    """``--effort`` and ``--time-limit``: what decides the result, and the cap that cuts."""
    parser.add_argument(
        "--effort", type=_effort, default=EFFORTS[DEFAULT], metavar="E", help=EFFORT_HELP
    )
    parser.add_argument(
        "--time-limit", type=_positive_float, default=None, metavar="S", help=TIME_LIMIT_HELP
    )


def _effort(text: str) -> Effort:
    try:
        return effort_from_text(text)
    except EffortError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--effort: ")) from None


def _positive_float(text: str, unit: str = "seconds") -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of {unit}, found {text!r}") from None
    if not x > 0 or x != x or x == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number of {unit}, found {text}")
    return x


def _positive_hz(text: str) -> float:
    return _positive_float(text, "samples per second")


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
    run: Callable[[argparse.Namespace, Progress], int] = args.run
    try:
        with Progress(quiet=args.quiet) as progress:
            return run(args, progress)
    except (AspError, CpsatError, TmpError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader (head, less) went away: stop quietly, as Unix tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


# ---------------------------------------------------------------------------- check


def _cmd_check(args: argparse.Namespace, progress: Progress) -> int:
    from asp.task import load_task
    from tmp.motion.cell import load_workcell
    from tmp.pipeline import load_scene_or_default

    # The scene is read, and checked, once, before any task is summarised.
    workcell = load_workcell(load_scene_or_default(args.scene))
    for path in args.tasks:
        task = load_task(path)
        for w in task.warnings:
            progress.warn(w)
        print(_summary(task))
        print(f"  anchors      {_anchors_line(task, workcell)}")
    return EXIT_OK


def _anchors_line(task: Any, workcell: Any) -> str:
    """The elements the object area's fixture can hold as the anchor, in words."""
    from asp.design import derive_designs
    from tmp.errors import MotionError
    from tmp.motion.anchors import anchor_report

    designs = derive_designs(task)
    if len(designs.designs) != 1:
        return "not known: the task has no single design"
    try:
        report = anchor_report(task, designs.designs[0], workcell)
    except MotionError as exc:
        return f"not known: {exc}"
    fixture = f"(the object area's fixture holds: {report.fixture})"
    if report.anchors:
        return f"{', '.join(report.anchors)} {fixture}"
    return f"none {fixture}: the object cannot be built in this cell"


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
    if result.status is DesignStatus.NONE:
        return None, result, result.reason
    if choice is not None:
        if choice > len(result.designs):
            return None, result, f"--design {choice}: there are only {len(result.designs)} designs"
        return result.designs[choice - 1], result, ""
    if result.status is DesignStatus.AMBIGUOUS:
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
    return EXIT_OK if result.status is RecipeStatus.OK else EXIT_UNSOLVED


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
    if result.status is not RecipeStatus.OK:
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


# ---------------------------------------------------------- graph, plans, schedule


def _load_recipe(args: argparse.Namespace, progress: Progress) -> tuple[Any, Any, Any, Any] | None:
    """The task, its design, the recipe ``--recipe`` names and the scene; None (after
    saying why) when the task has no single design or no recipe, or when the scene's
    fixture holds none of its elements (:func:`_unanchored`)."""
    from tmp.anchoring import fixture_report
    from tmp.pipeline import NoDesign, find_recipe, load_design, load_scene_or_default

    scene = load_scene_or_default(args.scene)
    try:
        task, design = load_design(args.task, args.design, progress=progress.say)
        for w in task.warnings:
            progress.warn(w)
        recipe = find_recipe(task, design, args.recipe)
    except NoDesign as exc:
        print(f"{args.task}: {exc}")
        return None
    scene = _with_robot_times(args, task, design, scene)
    anchor = getattr(args, "anchor", None)
    if anchor is not None and anchor not in {e.id for e in recipe.elements}:
        raise _BadFlag(f"--anchor: {anchor!r} is not an element of recipe {recipe.id}")
    report = fixture_report(task, design, scene)
    if report is not None and not report.anchors:
        _unanchored(args, task, recipe, scene, report)
        return None
    if anchor is not None and report is not None and anchor not in report.anchors:
        why = next(r.reason for r in report.rejected if r.component == anchor)
        raise _BadFlag(
            f"--anchor: {anchor} cannot be the anchor in this cell: {why} (the object "
            f"area's fixture, {report.fixture}, holds {', '.join(report.anchors)})"
        )
    return task, design, recipe, scene


def _unanchored(args: argparse.Namespace, task: Any, recipe: Any, scene: Any, report: Any) -> None:
    """Say that the scene's fixture holds none of the task's elements: one line, or with
    ``--json`` (``schedule``) the schedule's document, infeasible, with that reason."""
    why = _cannot_build(report)
    if not getattr(args, "json", False):
        print(f"{task.name}: {why}")
        return
    from cpsat import Agent, SchedulingModel
    from tmp.best_schedule import no_schedule

    params = _solve_params(args)
    agents = tuple(Agent(a.name, a.kind) for a in scene.agents)
    empty = no_schedule(SchedulingModel(agents=agents, operations=()), params)
    doc = {
        "task": task.name,
        "recipe": recipe.id,
        "sequential": 0.0,
        "reason": why,
        **empty.to_dict(timing=False),
        "motion_rounds": 0,
        "replayed": [],
        "effort": args.effort.name,
        "cut": False,
    }
    print(dumps_json(doc), end="")


class _BadFlag(TmpError):
    pass


def _cmd_graph(args: argparse.Namespace, progress: Progress) -> int:
    from tmp import graph as pg
    from tmp.io import atomic_write
    from tmp.operations import build_operations

    loaded = _load_recipe(args, progress)
    if loaded is None:
        return EXIT_UNSOLVED
    task, design, recipe, scene = loaded
    g = pg.planning_graph(build_operations(task, design, scene, recipe), args.anchor)
    fmt = args.format
    if fmt is None:
        suffix = args.out.rsplit(".", 1)[-1].lower() if args.out and "." in args.out else "png"
        fmt = suffix if suffix in ("dot", "graphml", "json", "png") else None
        if fmt is None:
            raise _BadFlag(
                f"--out {args.out}: give --format (dot, graphml, json, png) or a matching suffix"
            )
    if fmt == "png":
        data: bytes | str = pg.draw_png(g, expand=args.expand)
    elif fmt == "dot":
        data = pg.to_dot(g, expand=args.expand)
    elif fmt == "graphml":
        data = pg.to_graphml(g)
    else:
        data = dumps_json(pg.to_json(g))
    if args.out:
        atomic_write(args.out, data)
        counts = ", ".join(f"{k} {v}" for k, v in pg.counts(g).items())
        print(f"{args.out}: recipe {recipe.id}, anchor {g.graph['anchor']}: {counts}")
    elif isinstance(data, bytes):
        raise _BadFlag("--format png needs --out FILE")
    else:
        print(data, end="")
    return EXIT_OK


def _cmd_plans(args: argparse.Namespace, progress: Progress) -> int:
    from itertools import islice

    from tmp import graph as pg
    from tmp.operations import build_operations

    loaded = _load_recipe(args, progress)
    if loaded is None:
        return EXIT_UNSOLVED
    task, design, recipe, scene = loaded
    g = pg.planning_graph(build_operations(task, design, scene, recipe), args.anchor)
    count = pg.count_plans(g)
    number = f"{int(count.value)}" if count.exact else f"about {count.value:.3g}"
    print(f"recipe {recipe.id}, anchor {g.graph['anchor']}: {number} task plans ({count.method})")
    for i, plan in enumerate(islice(pg.task_plans(g), args.limit), 1):
        print(f"plan {i}: " + " > ".join(plan))
    return EXIT_OK


def _cmd_schedule(args: argparse.Namespace, progress: Progress) -> int:
    from tmp.io import atomic_write
    from tmp.pipeline import gantt_bytes, schedule_recipe

    loaded = _load_recipe(args, progress)
    if loaded is None:
        return EXIT_UNSOLVED
    task, design, recipe, scene = loaded
    progress.say(f"{task.name}: scheduling recipe {recipe.id} (effort {args.effort.name})")
    params = _solve_params(args)
    result = schedule_recipe(task, design, recipe, scene, params)
    was_cut = cut(params.deadline)
    if was_cut:
        progress.warn(f"--time-limit {args.time_limit:g} s cut the search: the best found by then")
    sched = result.schedule
    progress.say(
        f"{task.name}: {sched.status}, makespan {sched.makespan}, bound {sched.lower_bound}"
    )
    if result.violations:
        for v in result.violations:
            print(f"validator: {v}", file=sys.stderr)
        raise _BadFlag("the schedule failed validation (a bug: please report it)")
    if args.gantt and sched.status.has_solution:
        fmt = "svg" if args.gantt.lower().endswith(".svg") else "png"
        from tmp.outputs import with_spots

        atomic_write(
            args.gantt,
            gantt_bytes(
                with_spots(result.operations, sched), (fmt,), f"{task.name} recipe {recipe.id}"
            )[fmt],
        )
    if args.json:
        doc = {
            "task": task.name,
            "recipe": recipe.id,
            "sequential": result.sequential,
            "reason": result.reason,
            **sched.to_dict(timing=False),
            "motion_rounds": result.operations.rounds,
            "replayed": [dataclasses.asdict(r) for r in result.operations.replayed],
            "effort": args.effort.name,
            "cut": was_cut,
        }
        print(dumps_json(doc), end="")
    else:
        _print_schedule(task, recipe, result)
        if was_cut:
            print(f"  cut by --time-limit {args.time_limit:g} s: the best found by then")
    return EXIT_OK if sched.status.has_solution else EXIT_UNSOLVED


def _print_schedule(task: Any, recipe: Any, result: Any) -> None:
    s = result.schedule
    if not s.status.has_solution:
        why = (
            result.reason
            or "; ".join(str(c) for c in s.conflict)
            or "no schedule found within the effort or the time limit"
        )
        print(f"{task.name} recipe {recipe.id}: {s.status}: {why}")
        return
    print(
        f"{task.name} recipe {recipe.id}: {s.status}, makespan {s.makespan:.1f} s, bound {s.lower_bound:.1f} s, "
        f"gap {100 * (s.gap or 0):.1f} %; sequential lead time {result.sequential:.1f} s"
    )
    print(f"  anchor {s.choice(ids.ANCHOR)}; {len(s.operations)} operations")
    _print_agents(s)
    om = result.operations
    if om.rounds:
        grew = [r for r in om.replayed if r.replayed is not None]
        worst = max((r.replayed - r.scheduled for r in grew), default=0.0)
        print(
            f"  motion: {om.rounds} round(s) of the motion-schedule loop; {len(grew)} "
            f"operations replayed with the plan's elements in place, each within its "
            f"scheduled seconds (closest: {-worst:.2f} s to spare)"
        )


def _print_agents(s: Any) -> None:
    """Each agent's busy and idle time in a schedule."""
    for a in s.agents:
        busy = sum(op.end - op.start for op in s.operations if a.name in op.agents)
        print(f"  {a.name:10s} ({a.kind}) busy {busy:7.1f} s, idle {s.makespan - busy:7.1f} s")


def _solve_params(args: argparse.Namespace) -> SolveParams:
    """The solve settings of ``--effort`` (per solve), ``--workers``, ``--seed``,
    ``--nondeterministic`` and ``--time-limit``, whose deadline starts now: call this
    once the inputs are read."""
    return SolveParams(
        effort=args.effort.solve_seconds,
        workers=args.workers,
        seed=args.seed,
        deterministic=not args.nondeterministic,
        deadline=deadline_in(args.time_limit),
    )


def _cmd_solve(args: argparse.Namespace, progress: Progress) -> int:
    from tmp import graph as pg
    from tmp.io import write_set
    from tmp.outputs import PLANS_JSON, plans_document, with_spots
    from tmp.pipeline import NoDesign, gantt_bytes, load_design, load_scene_or_default
    from tmp.ranking import rank

    scene = load_scene_or_default(args.scene)
    for r in args.rules:
        from pathlib import Path

        if not Path(r).is_file():
            raise _BadFlag(f"{r}: no such rule file")
    try:
        task, design = load_design(args.task, args.design, progress=progress.say)
    except NoDesign as exc:
        print(f"{args.task}: {exc}")
        return EXIT_UNSOLVED
    for w in task.warnings:
        progress.warn(w)
    scene = _with_robot_times(args, task, design, scene)
    effort: Effort = args.effort
    max_recipes = effort.max_recipes if args.max_recipes is None else args.max_recipes
    ranking = rank(
        task,
        design,
        scene,
        _solve_params(args),
        rules=args.rules,
        top=args.top,
        progress=progress.say,
        method=args.method,
        sample=args.sample,
        limit=max_recipes,
        plan_effort=effort.plan_seconds,
    )
    if ranking.cut:
        progress.warn(
            f"--time-limit {args.time_limit:g} s cut the search: the best found by then, "
            f"not what effort {effort.name} gives"
        )
    settings = {
        **effort.to_dict(),
        "workers": args.workers,
        "seed": args.seed,
        "deterministic": not args.nondeterministic,
        "scene": scene.name,
        "robot_times": scene.robot_times,
        "symmetric_times": scene.symmetric_times,
        "objective": args.objective,
        "max_recipes": max_recipes,
    }
    files: dict[str, bytes] = {}
    if args.out:
        for plan in ranking.plans:
            title = f"{task.name} plan {plan.rank}: recipe {plan.recipe.id}, makespan {plan.makespan:.1f} s"
            charts = gantt_bytes(
                with_spots(plan.scheduled_in, plan.schedule), ("png", "svg"), title
            )
            for fmt, data in charts.items():
                files[f"plan_{plan.rank}.{fmt}"] = data
            anchor = dict(plan.schedule.choices)[ids.ANCHOR]
            graph = pg.planning_graph(plan.recipe_operations, anchor)
            files[f"graph_{plan.rank}.png"] = pg.draw_png(graph)
    doc = plans_document(ranking, settings, sorted([*files, PLANS_JSON]) if args.out else [])
    if args.out:
        files[PLANS_JSON] = dumps_json(doc).encode("utf-8")
        write_set(args.out, files, PLANS_JSON)
        progress.say(f"{task.name}: wrote {len(files)} files to {args.out}, {PLANS_JSON} last")
    if args.json:
        print(dumps_json(doc), end="")
    else:
        _print_ranking(ranking)
    return EXIT_OK if ranking.plans else EXIT_UNSOLVED


def _cmd_motion(args: argparse.Namespace, progress: Progress) -> int:
    from pathlib import Path

    from tmp.motion.anchors import anchor_report
    from tmp.motion.cache import MotionCache
    from tmp.motion.cell import load_workcell
    from tmp.motion.errors import StorageLayoutError
    from tmp.motion.frames import render_frames
    from tmp.motion.survey import survey, survey_document, survey_table, why_not_carried_out
    from tmp.pipeline import NoDesign, load_design, load_scene_or_default

    scene = load_scene_or_default(args.scene)
    try:
        task, design = load_design(args.task, args.design, progress=progress.say)
        for w in task.warnings:
            progress.warn(w)
        report = anchor_report(task, design, load_workcell(scene))
        if not report.anchors:
            return _no_anchor(args, task, report)
        recipes = _motion_recipes(args, task, design, scene)
        if not recipes:
            raise NoDesign("no recipe under the rules (coassembly recipes says why)")
    except NoDesign as exc:
        print(f"{args.task}: {exc}")
        return EXIT_UNSOLVED
    cache = None if args.no_cache else MotionCache()
    docs, blocked = [], []
    for k, recipe in enumerate(recipes, 1):
        progress.say(f"{task.name}: recipe {recipe.id} ({k} of {len(recipes)}): planning")
        try:
            s = survey(
                task,
                design,
                scene,
                recipe,
                progress.say,
                cache=cache,
                anchors=report.anchors,
                jobs=args.jobs or os.cpu_count() or 1,
            )
        except StorageLayoutError as exc:  # well formed, but this cell cannot hold the parts
            return _not_built(args, task, report, f"cannot be built in this cell: {exc}")
        if args.out:
            folder = Path(args.out) / recipe.id if len(recipes) > 1 else Path(args.out)
            names = render_frames(task, design, scene, recipe, s, folder, progress.say)
            progress.say(f"{task.name}: wrote {len(names)} files to {folder}, frames.json last")
        doc = survey_document(s, args.samples if args.json else None)
        doc["anchors"] = report.to_json()
        doc["carried_out"] = not (why := why_not_carried_out(s, report.anchors))
        doc["reason"] = why
        docs.append(doc)
        if why:
            blocked.append(f"recipe {recipe.id}: {why}")
    if args.json:
        print(dumps_json(docs[0] if len(docs) == 1 else {"recipes": docs}), end="")
    else:
        for doc in docs:
            print(survey_table(doc))
            print(
                f"  {'carried out' if doc['carried_out'] else 'not carried out: ' + doc['reason']}"
            )
    if cache is not None:
        progress.say(
            f"{task.name}: motion cache {cache.root}: {cache.hits} served, {cache.stores} planned "
            f"and stored, {cache.rejected} stale or corrupt entries rebuilt"
        )
    for line in blocked:
        progress.warn(line)
    return EXIT_UNSOLVED if len(blocked) == len(docs) else EXIT_OK


def _no_anchor(args: argparse.Namespace, task: Any, report: Any) -> int:
    """Say that no element can be the anchor in this cell: exit 1, nothing planned."""
    return _not_built(args, task, report, _cannot_build(report))


def _cannot_build(report: Any) -> str:
    """Why the task cannot be built in this cell: its fixture holds none of its elements."""
    from tmp.anchoring import no_anchor_reason

    return f"cannot be built in this cell: {no_anchor_reason(report)}"


def _not_built(args: argparse.Namespace, task: Any, report: Any, why: str) -> int:
    """Say why the task cannot be built in this cell (``--json``: a document with the
    anchors): exit 1."""
    if args.json:
        doc = {"task": task.name, "anchors": report.to_json(), "carried_out": False, "reason": why}
        print(dumps_json(doc), end="")
    else:
        print(f"{task.name}: {why}")
    return EXIT_UNSOLVED


def _motion_recipes(args: argparse.Namespace, task: Any, design: Any, scene: Any) -> list[Any]:
    """The recipes ``coassembly motion`` plans: ``--recipe``, every one, or the default."""
    from asp.recipes import enumerate_recipes
    from tmp.pipeline import default_recipe, find_recipe

    if args.all_recipes:
        return list(enumerate_recipes(task, design, limit=0).recipes)
    if args.recipe:
        return [find_recipe(task, design, args.recipe)]
    return [default_recipe(task, design, scene)]


def _print_ranking(ranking: Any) -> None:
    note = " (cut by --time-limit)" if ranking.cut else ""
    if not ranking.plans:
        print(f"{ranking.task}: no plan{note}: {ranking.reason}")
        return
    count = "?" if ranking.recipes is None else f"{ranking.recipes}"
    print(
        f"{ranking.task}: {count} recipes, {ranking.strategies if ranking.strategies is not None else '?'} strategies; "
        f"method {ranking.method}, {ranking.scheduled} schedules solved{note}"
    )
    if ranking.cut:
        print(
            "  cut: --time-limit came before the search ended; these are the best plans "
            "found by then (the same effort without the cap may give better ones)"
        )
    if ranking.method == "enumerate":
        if ranking.proven:
            print(
                f"  proven: the best {len(ranking.plans)} strategies, each optimal; "
                f"{ranking.pruned} recipes not scheduled, their bounds show they cannot rank; "
                f"{ranking.mirrors} mirror images of recipes scheduled"
            )
        else:
            print(
                f"  not proven: {len(ranking.unproven)} recipes could still rank "
                f"({', '.join(ranking.unproven[:5])}{', ...' if len(ranking.unproven) > 5 else ''}: "
                f"bound below what they had to beat, or not scheduled within --max-recipes); "
                f"{ranking.pruned} recipes pruned by their bounds, {ranking.mirrors} mirror images"
            )
            print(
                "  a higher --effort, a larger --max-recipes or more --workers (four on "
                "two cores: docs/scheduler.md) may prove it"
            )
    if ranking.spread is not None:
        best, worst = ranking.spread
        print(
            f"  makespan {best:.1f} s to {worst:.1f} s {ranking.spread_note}: the choice of recipe is worth {worst - best:.1f} s"
        )
    for p in ranking.plans:
        s = p.schedule
        hosted = "; ".join(
            f"{e.body}+{','.join(e.brackets)}" for e in p.recipe.elements if e.brackets
        )
        print(
            f"plan {p.rank}: recipe {p.recipe.id} (strategy {p.strategy}), anchor {dict(s.choices)[ids.ANCHOR]}"
        )
        print(f"  {hosted}")
        from tmp.ranked import sequential_time

        print(
            f"  makespan {s.makespan:.1f} s, bound {s.lower_bound:.1f} s, gap {100 * (s.gap or 0):.1f} % ({s.status}); "
            f"sequential lead time {sequential_time(s):.1f} s"
        )
        _print_agents(s)


if __name__ == "__main__":
    sys.exit(main())
