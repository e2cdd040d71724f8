"""Classic job shops as scheduling models: the generic API on a problem that is not furniture.

A job is a sequence of (machine, duration) steps done in order; each machine is an
agent that does one step at a time. Durations are read as seconds. Two instances of
the literature are included with their proven optima (``tamy0612/JSPLIB``).

Examples
--------
>>> model = jobshop([[(0, 3), (1, 2)], [(1, 4), (0, 1)]])
>>> [op.id for op in model.operations]
['j0.0', 'j0.1', 'j1.0', 'j1.1']
"""

from __future__ import annotations

from collections.abc import Sequence

from cpsat.model import Agent, AgentOption, Operation, Precedence, SchedulingModel

FT06_TEXT = """
2 1 0 3 1 6 3 7 5 3 4 6
1 8 2 5 4 10 5 10 0 10 3 4
2 5 3 4 5 8 0 9 1 1 4 7
1 5 0 5 2 5 3 3 4 8 5 9
2 9 1 3 4 5 5 4 0 3 3 1
1 3 3 3 5 9 0 10 4 4 2 1
"""
"""str: Fisher and Thompson's 6 x 6 instance, one job per line of machine/duration pairs."""

FT06_OPTIMUM = 55
"""int: The proven optimal makespan of ft06."""

LA01_TEXT = """
1 21 0 53 4 95 3 55 2 34
0 21 3 52 4 16 2 26 1 71
3 39 4 98 1 42 2 31 0 12
1 77 0 55 4 79 2 66 3 77
0 83 3 34 2 64 1 19 4 37
1 54 2 43 4 79 0 92 3 62
3 69 4 77 1 87 2 87 0 93
2 38 0 60 1 41 3 24 4 83
3 17 1 49 4 25 0 44 2 98
4 77 3 79 2 43 1 75 0 96
"""
"""str: Lawrence's 10 x 5 instance la01, in the same format."""

LA01_OPTIMUM = 666
"""int: The proven optimal makespan of la01."""


def parse_jobs(text: str) -> list[list[tuple[int, int]]]:
    """Read jobs written one per line as ``machine duration machine duration ...``."""
    jobs = []
    for line in text.strip().splitlines():
        numbers = [int(token) for token in line.split()]
        jobs.append(list(zip(numbers[::2], numbers[1::2], strict=True)))
    return jobs


def jobshop(jobs: Sequence[Sequence[tuple[int, float]]]) -> SchedulingModel:
    """The scheduling model of a job shop.

    Machine ``k`` is agent ``m{k}`` (kind ``machine``); step ``s`` of job ``j`` is
    operation ``j{j}.{s}`` of kind ``j{j}``, so a Gantt chart colours it by job.
    """
    machines = sorted({machine for job in jobs for machine, _ in job})
    agents = tuple(Agent(f"m{k}", "machine") for k in machines)
    operations = []
    precedences = []
    for j, job in enumerate(jobs):
        for s, (machine, seconds) in enumerate(job):
            op_id = f"j{j}.{s}"
            operations.append(
                Operation(op_id, f"j{j}", (AgentOption(f"m{machine}", seconds),), label=op_id)
            )
            if s > 0:
                precedences.append(Precedence(f"j{j}.{s - 1}", op_id))
    return SchedulingModel(agents, tuple(operations), precedences=tuple(precedences))


def ft06() -> SchedulingModel:
    """The ft06 job shop (optimal makespan :data:`FT06_OPTIMUM`)."""
    return jobshop(parse_jobs(FT06_TEXT))


def la01() -> SchedulingModel:
    """The la01 job shop (optimal makespan :data:`LA01_OPTIMUM`)."""
    return jobshop(parse_jobs(LA01_TEXT))
