"""Generic, physics-free surrogate models, design of experiments and sensitivity indices.

This package never imports :mod:`flipflow_opt`. Its content (the paper's regression forms, GP/RBF
surrogates, DOE sampling, Sobol indices) is delivered by its own issue; for now it only carries the
package version so that the install contract (both top-level packages importable) holds.
"""

__version__ = "0.1.0"
