"""The equations as elements: declared parameters, the registry, and adding an element as one module."""

from __future__ import annotations

import types

import casadi as ca
import numpy as np
import pytest
from crosswind.symbolic import elements
from crosswind.symbolic.aero import PARAMETERS as AERO_PARAMETERS
from crosswind.symbolic.elements import base, kinematics
from crosswind.symbolic.equations import OUTSIDE_THE_EQUATIONS, build_functions, declared_parameters, equations
from crosswind.symbolic.layout import N_STATES, parameter_layout
from crosswind.symbolic.structure import ModelStructure

TRACK = {"op.speed_ms", "op.curvature_1_m", "op.cant_angle_rad", "env.gravity_ms2"}


def test_every_parameter_is_declared_by_the_part_that_reads_it():
    layout = set(parameter_layout(ModelStructure()).names)
    declared = declared_parameters() | set(AERO_PARAMETERS) | TRACK | set(OUTSIDE_THE_EQUATIONS)
    assert declared <= layout  # nothing declared that the model does not have
    assert layout <= declared  # and no orphan parameter


def test_reading_an_undeclared_parameter_is_an_error(monkeypatch):
    sneaky = types.SimpleNamespace(NAME="sneaky", SITE="car-body", PARAMETERS=(),
                                   apply=lambda P, ctx, i: P["car_body.mass_kg"], quasi_static=lambda v: [])
    monkeypatch.setattr(elements, "ELEMENTS", elements.ELEMENTS + (sneaky,))
    monkeypatch.setattr("crosswind.symbolic.equations.ELEMENTS", elements.ELEMENTS)
    with pytest.raises(KeyError, match="sneaky reads 'car_body.mass_kg' without declaring it"):
        _rhs(ModelStructure())


def _rhs(structure):
    pl = parameter_layout(structure)
    x, loads, p = ca.SX.sym("x", N_STATES), ca.SX.sym("l", 5), ca.SX.sym("p", pl.size)
    xdot, wheel = equations(structure, x, loads, p)
    return ca.Function("f", [x, loads, p], [xdot, wheel])


def test_a_new_force_element_is_one_module_and_one_registry_line(monkeypatch, sim, op300):
    """A lateral spring between the car body and the track at CG height (a made-up element)."""
    def apply(P, ctx, index):
        car = ctx.car
        ground = kinematics.Body([0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0])
        kinematics.linear_element(car, ground, car.cg, [0, 1e6, 0], [0, 0, 0], [0, 0, 0])

    spring = types.SimpleNamespace(NAME="test_spring", SITE="car-body", PARAMETERS=(), apply=apply,
                                   quasi_static=lambda v: [])
    p = sim.parameters(op300)
    x = np.zeros(N_STATES)
    x[0] = 0.01  # car body 10 mm leeward
    before = np.asarray(_rhs(sim.model.structure)(x, np.zeros(5), p)[0]).ravel()
    monkeypatch.setattr("crosswind.symbolic.equations.ELEMENTS", elements.ELEMENTS + (spring,))
    after = np.asarray(_rhs(sim.model.structure)(x, np.zeros(5), p)[0]).ravel()
    i_ydd = 23  # car_body.y acceleration
    assert after[i_ydd] - before[i_ydd] == pytest.approx(-1e6 * 0.01 / sim.vehicle.car_body.mass_kg, rel=1e-9)


def test_registry_sites_and_counterparts():
    assert [e.NAME for e in elements.ELEMENTS] == ["primary", "secondary", "bump_stop", "anti_roll", "aero_load",
                                                   "frame", "contact"]
    assert all(e.SITE in base.SITES for e in elements.ELEMENTS)
    assert all(callable(e.quasi_static) for e in elements.ELEMENTS)


def test_the_model_functions_build_from_the_elements():
    fns = build_functions(ModelStructure())
    assert fns["rhs"].n_instructions() > 1000 and fns["rhs"].size1_out(1) == 8
