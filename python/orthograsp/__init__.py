"""orthograsp: grasp equilibria of hand orthoses and underactuated grippers.

A planar constrained multibody kernel in C++ (``orthograsp._core``) with a static model
(potential energy minimised under constraints) and a dynamic model (constrained equations
of motion integrated with SUNDIALS IDA). SI units throughout the kernel.

>>> import orthograsp as og
>>> concept = og.load_concept("exemplary", {"L_T_mm": 40})
>>> result = og.evaluate(concept, "static")       # a CaseResult: metrics, checks, grasp, flags
>>> result.row()["F_hold_N"]
"""
import os as _os

# Development hook: ORTHOGRASP_CORE_PATH names a build directory holding an
# uninstalled _core module (plain CMake builds); the Python sources stay where they are.
if _os.environ.get("ORTHOGRASP_CORE_PATH"):
    __path__.insert(0, _os.environ["ORTHOGRASP_CORE_PATH"])  # noqa: F821

from ._core import *  # noqa: F401,F403,E402
from ._core import AssemblyError, EvaluationError, Model, ModelError, ModelSpec  # noqa: E402
from .concepts import Concept, ConceptError, load_concept  # noqa: E402
from .engine import CaseResult, Flag, FlagKind, evaluate  # noqa: E402

from .sweep import sweep  # noqa: E402  (the function; the module: from orthograsp.sweep import ...)

from .sensitivities import sensitivities  # noqa: E402  (pandas is imported only when called)

__version__ = "0.1.0"
