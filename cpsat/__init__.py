"""cpsat: a generic CP-SAT scheduler of choices, intervals, resources and precedences.

It knows nothing of furniture. Describe the problem with the dataclasses of
:mod:`cpsat.model`, call :func:`solve` (its settings one :class:`SolveParams`), check
the result with :func:`validate` and draw it with :func:`save_gantt`. No OR-Tools
object crosses this boundary.
"""

from cpsat.errors import CpsatError as CpsatError
from cpsat.errors import ModelError as ModelError
from cpsat.errors import ParameterError as ParameterError
from cpsat.gantt import plot_gantt as plot_gantt
from cpsat.gantt import save_gantt as save_gantt
from cpsat.lns import WindowSearch as WindowSearch
from cpsat.lns import deferred as deferred
from cpsat.lns import improve_windows as improve_windows
from cpsat.model import AfterOneOf as AfterOneOf
from cpsat.model import Agent as Agent
from cpsat.model import AgentOption as AgentOption
from cpsat.model import Choice as Choice
from cpsat.model import Forbidden as Forbidden
from cpsat.model import Guard as Guard
from cpsat.model import GuardWeights as GuardWeights
from cpsat.model import IdleBefore as IdleBefore
from cpsat.model import Makespan as Makespan
from cpsat.model import Objective as Objective
from cpsat.model import Operation as Operation
from cpsat.model import OrderLiteral as OrderLiteral
from cpsat.model import Precedence as Precedence
from cpsat.model import Resource as Resource
from cpsat.model import SchedulingModel as SchedulingModel
from cpsat.model import Span as Span
from cpsat.model import StartOrder as StartOrder
from cpsat.model import SumOfEnds as SumOfEnds
from cpsat.params import DEFAULT_EFFORT as DEFAULT_EFFORT
from cpsat.params import DEFAULT_PARAMS as DEFAULT_PARAMS
from cpsat.params import DEFAULT_SEED as DEFAULT_SEED
from cpsat.params import DEFAULT_WORKERS as DEFAULT_WORKERS
from cpsat.params import SolveParams as SolveParams
from cpsat.params import cut as cut
from cpsat.params import deadline_in as deadline_in
from cpsat.params import seconds_left as seconds_left
from cpsat.params import timeout_of as timeout_of
from cpsat.schedule import ObjectiveResult as ObjectiveResult
from cpsat.schedule import Schedule as Schedule
from cpsat.schedule import ScheduledOperation as ScheduledOperation
from cpsat.schedule import ScheduledSpan as ScheduledSpan
from cpsat.schedule import SolveStatus as SolveStatus
from cpsat.solve import reschedule_window as reschedule_window
from cpsat.solve import retime as retime
from cpsat.solve import solve as solve
from cpsat.symmetry import is_symmetry as is_symmetry
from cpsat.symmetry import maps_onto as maps_onto
from cpsat.time import TICKS_PER_SECOND as TICKS_PER_SECOND
from cpsat.time import to_seconds as to_seconds
from cpsat.time import to_ticks as to_ticks
from cpsat.validate import validate as validate
