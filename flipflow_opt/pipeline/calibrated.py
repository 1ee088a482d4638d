"""Calibrated inputs of ``Design.from_paper()`` (steady working condition of Tang 2020, sect. IV.B).

Produced by ``flipflow run studies/tang2020_panel.toml`` (the calibration step: unknowns panel slack,
panel thickness and the steady-condition eccentric moment, least squares on the paper's 26.32 mm,
48.4 g and 102.5 kPa at ξ = 0.1, z = 10); the study's ``calibration.csv`` states the residuals and the
held-out predictions. Changing the model changes these numbers: re-run the study and copy them here.

Fit of 2026-12-12 (60 elements, the explicit formulation, defaults of PanelSpec otherwise). Its figures
with model version 2 on that discretisation: 48.91 g (+1.1 %), 103.7 kPa mid-span (+1.1 %), 19.5 mm
displacement (−25.7 %), a period-1 orbit; held out: 2.228 m/s (+1.6 %), 736.5 kPa at the edges (+180 %).
With model version 3 (the mesh-converged default: 320 elements, IMEX; not re-fitted, the coupled deck
recalibrates): 35.31 g (−27.0 %), 91.1 kPa mid-span (−11.1 %), 17.3 mm (−34.2 %), a period-1 orbit; held
out: 1.920 m/s (−12.5 %), 809.7 kPa at the edges (+208 %) — ``flipflow run studies/tang2020_panel.toml``.
"""

#: Operating frequency of the steady working condition [Hz] (the paper: "about 13 Hz"; an assumption).
OPERATING_HZ = 13.0
#: Panel slack [m] (fitted).
SLACK_M = 0.0303204
#: Panel thickness [m] (fitted).
THICKNESS_M = 0.00252371
#: Steady-condition eccentric moment [kg·m] (fitted).
M0E_STEADY = 0.0773449
