"""Wind: turbulence sources of rising fidelity behind one interface.

Every source is a :class:`WindField` with ``velocity(points, t) -> (n, 3)`` (points in frame G
[m], velocity in G [m/s]); gridded fields save to and open from the gustenv.wind HDF5 format.
"""

from gustenv.wind.base import SumWind, UniformWind, WindField
from gustenv.wind.cases import CASES, KAPPA, TurbulenceCase, get_case, log_profile
from gustenv.wind.field import GridField, open_field
from gustenv.wind.fileformat import read_header, write_field
from gustenv.wind.gust import OneMinusCosineGust, one_minus_cosine_gust
from gustenv.wind.kaimal import default_grid, kaimal
from gustenv.wind.mann import mann
from gustenv.wind.mann_model import (MannParameters, iec_mann_parameters, mann_coherence,
                                      mann_spectra, mann_tensor, mann_variances)
from gustenv.wind.readers import read_hawc2_box, read_turbsim_bts
from gustenv.wind.spectra import (exp_coherence, iec_length_scales, kaimal_psd, mil_hdbk_1797,
                                  von_karman_psd)
from gustenv.wind.vonkarman import von_karman
from gustenv.wind.xdmf import write_xdmf

__all__ = [
    "WindField", "UniformWind", "SumWind", "GridField", "open_field", "write_field",
    "read_header", "write_xdmf", "CASES", "KAPPA", "TurbulenceCase", "get_case", "log_profile",
    "von_karman", "kaimal", "default_grid", "one_minus_cosine_gust", "OneMinusCosineGust",
    "von_karman_psd", "kaimal_psd", "mil_hdbk_1797", "iec_length_scales", "exp_coherence",
    "mann", "MannParameters", "iec_mann_parameters", "mann_tensor", "mann_spectra",
    "mann_coherence", "mann_variances", "read_turbsim_bts", "read_hawc2_box",
]
