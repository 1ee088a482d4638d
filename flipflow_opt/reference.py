"""Published figures of Tang 2020 used for comparisons (DESIGN.md, "Reference figures")."""

#: Table 3: resonance frequencies [Hz] and acceleration amplitudes [g] along x.
TABLE3 = {
    "simulation": {"freq_hz": (6.499, 13.199), "fixed_g": (0.368, 0.952), "floating_g": (0.515, 2.561)},
    "experiment": {"freq_hz": (6.320, 13.430), "fixed_g": (0.351, 0.993), "floating_g": (0.490, 2.551)},
}

#: Steady working condition at about 13 Hz: phase difference between the frames [deg].
STEADY_PHASE_DEG = {"simulation": 114.55, "experiment": 113.23}

#: Pearson correlation of simulated and measured steady accelerations (eq 29).
STEADY_PEARSON = {"fixed": 0.99807, "floating": 0.99886}
