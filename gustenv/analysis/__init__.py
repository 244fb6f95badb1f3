"""Analysis of flights: the paper's load envelopes, increment PDFs, spectra, and figures;
its simulation matrix (:mod:`~gustenv.analysis.paper`) and claims
(:mod:`~gustenv.analysis.claims`) as data, and the recorded matrix as one object
(:mod:`~gustenv.analysis.results`)."""

from gustenv.analysis.claims import CLAIMS, Claim, Finding, evaluate
from gustenv.analysis.paper import MATRIX, PaperCase, paper_case, select_aircraft, select_cases
from gustenv.analysis.plots import plot_run
from gustenv.analysis.results import (Results, RunData, band_power, dimensional_increment_pdf,
                                      envelope_extents, load_run, mean_psd, pooled_envelope,
                                      psd_peak, spectral_slope)
from gustenv.analysis.statistics import (LoadEnvelope, growth_rate, increment_pdf, load_envelope,
                                         load_psd, summary)

__all__ = ["LoadEnvelope", "load_envelope", "increment_pdf", "load_psd", "summary", "plot_run",
           "growth_rate", "MATRIX", "PaperCase", "paper_case", "select_cases", "select_aircraft",
           "CLAIMS", "Claim", "Finding", "evaluate", "Results", "RunData", "load_run",
           "pooled_envelope", "envelope_extents", "dimensional_increment_pdf", "band_power",
           "psd_peak", "spectral_slope", "mean_psd"]
