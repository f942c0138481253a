"""aerolink: kinematics of aircraft control linkages by the multibody-system method."""
from .compiled import CompiledModel, compile_model
from .errors import AssemblyError, ModelError, SolveError, ToggleError
from .model import Model, ModelBuilder, model_from_dict
from .yamlio import dumps, load, loads_text

from .kinematics import Kinematics, KinematicsResult, Sample, simulate, sweep
from .structure import Structure, check

__version__ = "0.1.0"

__all__ = ["AssemblyError", "CompiledModel", "Kinematics", "KinematicsResult", "Model", "ModelBuilder", "ModelError",
           "Sample", "SolveError", "Structure", "ToggleError", "check", "compile_model", "dumps", "load",
           "loads_text", "model_from_dict", "simulate", "sweep"]
