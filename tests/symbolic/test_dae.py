"""The DaeBuilder export carries the same equations with named, unit-carrying variables."""

from __future__ import annotations

import numpy as np
from crosswind.symbolic.dae import to_dae_builder
from crosswind.symbolic.layout import N_STATES


def test_dae_builder_reproduces_the_rhs(sim, op300):
    p = sim.parameters(op300)
    dae = to_dae_builder(sim.model.structure, p)
    assert len(dae.x()) == N_STATES and len(dae.u()) == 5 and len(dae.y()) == 8
    assert dae.unit("car_body.mass_kg") == "kg"
    assert dae.unit("primary.vertical_stiffness_per_bogie_n_m") == "N/m"
    assert "aero.C_Mx[15]" in dae.p()
    assert dae.start("car_body.mass_kg") == [54840.0]
    f = dae.create("f", ["x", "u", "p"], ["ode", "y"])
    rng = np.random.default_rng(0)
    x = 1e-3 * rng.standard_normal(N_STATES)
    loads = np.asarray(sim.model.functions["aero"](25.0, p)[0]).ravel()
    ode, y = f(x, loads, p)
    xdot, wheel = sim.model.functions["rhs"](x, loads, p)
    assert np.allclose(np.asarray(ode), np.asarray(xdot), rtol=1e-12, atol=1e-9)
    assert np.allclose(np.asarray(y), np.asarray(wheel), rtol=1e-12)
