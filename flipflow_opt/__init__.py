"""flipflow-opt: models and design optimisation of flip-flow vibrating screens.

Source model: J. Tang, L. Niu, X. Xiong, S. Jie, "Viscoelasticity of rubber springs affects vibration
characteristics of a flip-flow screen with the high G value", IEEE Access 8 (2020),
doi:10.1109/ACCESS.2020.2971317 (cited in docstrings as "Tang 2020, eq N").
"""

__version__ = "0.1.0"
