"""aselin: aeroservoelastic stability of wings with electro-mechanical flight controls."""

from aselin.analysis.flutter import Crossing, FlutterResult, flutter_sweep
from aselin.analysis.static import reversal_speed
from aselin.design import Design, DesignError, load_design
from aselin.models.wing import wing_lti

__all__ = [
    "Crossing",
    "Design",
    "DesignError",
    "FlutterResult",
    "flutter_sweep",
    "load_design",
    "reversal_speed",
    "wing_lti",
]

__version__ = "0.1.0"
