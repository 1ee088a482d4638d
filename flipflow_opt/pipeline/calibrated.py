"""Calibrated inputs of ``Design.from_paper()`` (steady working condition of Tang 2020, sect. IV.B).

Produced by ``flipflow run studies/tang2020_panel.toml`` (the calibration step: unknowns panel slack,
panel thickness and the steady-condition eccentric moment, least squares on the paper's 26.32 mm,
48.4 g and 102.5 kPa at ξ = 0.1, z = 10); the study's ``calibration.csv`` states the residuals and the
held-out predictions. Changing the model changes these numbers: re-run the study and copy them here.

Fit of 2026-12-12 (60 elements, defaults of PanelSpec otherwise): 48.9 g (+1.1 %), 106.1 kPa mid-span
(+3.6 %), 19.6 mm displacement (−25.7 %); held out: 2.228 m/s (+1.6 %), 737 kPa at the edges (+180 %).
"""

#: Operating frequency of the steady working condition [Hz] (the paper: "about 13 Hz"; an assumption).
OPERATING_HZ = 13.0
#: Panel slack [m] (fitted).
SLACK_M = 0.0303204
#: Panel thickness [m] (fitted).
THICKNESS_M = 0.00252371
#: Steady-condition eccentric moment [kg·m] (fitted).
M0E_STEADY = 0.0773449
