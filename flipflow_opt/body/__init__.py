"""Screen-body dynamics (Tang 2020, sect. II.A and III).

Two frames on rubber springs: parameters (:class:`ScreenBody`, :class:`Exciter`), spring models
(Kelvin–Voigt, Generalized Maxwell, fractional via Oustaloup), the steady harmonic response of eq (21),
start-up/shut-down sweeps integrated by CasADi, and their spectra.
"""

from flipflow_opt.body.fractional import FractionalFit, FractionalSpring, OustaloupApproximation, fit_fractional_spring
from flipflow_opt.body.modes import undamped_modes_hz
from flipflow_opt.body.params import PAPER_TABLE2, Exciter, FractionalShearParams, ScreenBody
from flipflow_opt.body.profiles import CoastDown, LinearRamp, MotorRise
from flipflow_opt.body.spectrum import Spectrum, amplitude_spectrum, find_resonances, peak_amplitude_near
from flipflow_opt.body.springs import GeneralizedMaxwellSpring, KelvinVoigtSpring
from flipflow_opt.body.steady import (
    SteadyResponse,
    steady_casadi_function,
    steady_casadi_jacobian,
    steady_peaks_hz,
    steady_response,
)
from flipflow_opt.body.sweep import simulate_sweep
from flipflow_opt.body.sweep_analysis import analyse_sweep, sweep_spectrum

__all__ = [
    "PAPER_TABLE2", "CoastDown", "Exciter", "FractionalFit", "FractionalShearParams", "FractionalSpring",
    "GeneralizedMaxwellSpring", "KelvinVoigtSpring", "LinearRamp", "MotorRise", "OustaloupApproximation",
    "ScreenBody", "Spectrum", "SteadyResponse", "amplitude_spectrum", "analyse_sweep", "find_resonances",
    "fit_fractional_spring", "peak_amplitude_near", "simulate_sweep", "steady_casadi_function",
    "steady_casadi_jacobian", "steady_peaks_hz", "steady_response", "sweep_spectrum", "undamped_modes_hz",
]
