from . import calib as calib
from . import design as design
from ._pamkit import (
    Error as Error,
    FileError as FileError,
    InputError as InputError,
    LandPlan as LandPlan,
    Plan as Plan,
    Result as Result,
    Robot as Robot,
    Scenario as Scenario,
    SolverError as SolverError,
    UnitError as UnitError,
    __version__ as __version__,
    plan as plan,
    plan_land as plan_land,
    simulate as simulate,
    simulate_batch as simulate_batch,
)
