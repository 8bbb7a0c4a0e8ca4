"""aselin: aeroservoelastic stability of wings with electro-mechanical flight controls."""

from aselin.analysis.actuators import dynamic_stiffness
from aselin.analysis.flutter import Crossing, FlutterResult, flutter_sweep
from aselin.analysis.gust import gust_response
from aselin.analysis.loops import design_loops
from aselin.analysis.static import reversal_speed
from aselin.design import Design, DesignError, load_design
from aselin.errors import InputError
from aselin.models.actuator import actuator_lti
from aselin.models.ase import ase_lti
from aselin.models.wing import wing_lti

__all__ = [
    "Crossing",
    "Design",
    "DesignError",
    "FlutterResult",
    "InputError",
    "actuator_lti",
    "ase_lti",
    "design_loops",
    "dynamic_stiffness",
    "flutter_sweep",
    "gust_response",
    "load_design",
    "reversal_speed",
    "wing_lti",
]

__version__ = "0.1.0"
