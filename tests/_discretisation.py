"""Discretisations the tests pin. The library's default panel is the mesh-converged one (320 elements,
IMEX: ``docs/panel.md``, "Mesh study"); a test of solver logic runs on a cheaper mesh, and a test of a figure
measured on the first round's discretisation (60 elements, explicit: the calibration of
``flipflow_opt/pipeline/calibrated.py`` was fitted there) pins that one."""

import dataclasses

#: the first round's discretisation
FIRST_ROUND = {"n_elements": 60, "formulation": "explicit"}


def with_discretisation(design, n_elements: int, formulation: str | None = None, **solver):
    """``design`` with ``n_elements`` panel elements (and the formulation or other solver settings given)."""
    if formulation is not None:
        solver["formulation"] = formulation
    return dataclasses.replace(design, panel=dataclasses.replace(design.panel, n_elements=n_elements),
                               solver=dataclasses.replace(design.solver, **solver))


def first_round(design, **solver):
    """``design`` on the first round's discretisation (60 elements, explicit)."""
    return with_discretisation(design, **FIRST_ROUND, **solver)
