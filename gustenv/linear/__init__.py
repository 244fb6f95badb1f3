"""Linearised aeroelastic flight models about trim: reduced discrete-time state-space systems.

>>> from gustenv.linear import linearise
>>> lin = linearise("flexible")            # cached on disk after the first build
>>> lin.eigen()[:3]                        # modes: frequency, damping, name
>>> y = lin.step({"elevator": 0.01}, gust=[0.0, 0.0, 0.5])     # uniform across the span
>>> lin.gust_line, lin.inputs              # where a field is sampled; the station inputs
>>> flutter_speed(patil_wing(8, 8), [31.5, 32.5], rho=0.0889).speed    # a clamped wing
"""

from gustenv.linear.build import GUST_STATIONS, linear_key, linearise
from gustenv.linear.control import GustModel, LQGController
from gustenv.linear.flutter import (FlutterResult, WingModel, clamped_simulation, flutter_speed,
                                    linearise_clamped)
from gustenv.linear.channels import CONTROL_INPUTS, GUST_INPUTS, INPUTS, KINEMATIC, OUTPUTS
from gustenv.linear.identification import (ImpulseGust, MarkovParameters, gust_line,
                                           impulse_responses)
from gustenv.linear.model import LinearModel, Mode
from gustenv.linear.realisation import (Realisation, balanced_truncation, era, modal_form,
                                        order_for_bound)
from gustenv.linear.spanwise import expand_inputs, hat_basis, projection, station_offsets

__all__ = ["linearise", "linear_key", "LinearModel", "Mode", "era", "Realisation",
           "order_for_bound", "impulse_responses", "ImpulseGust", "MarkovParameters",
           "INPUTS", "CONTROL_INPUTS", "GUST_INPUTS", "OUTPUTS", "KINEMATIC", "LQGController",
           "GustModel",
           "balanced_truncation", "modal_form", "GUST_STATIONS", "gust_line", "expand_inputs",
           "hat_basis", "projection", "station_offsets", "linearise_clamped", "flutter_speed",
           "WingModel", "FlutterResult", "clamped_simulation"]
