"""The typed evaluation records write exactly the log lines the optimisers always wrote and read them back."""

from __future__ import annotations

import json
import math

import numpy as np
from crosswind.optimise.bayesopt import BOSettings, run
from crosswind.optimise.log import EvaluationLog
from crosswind.optimise.results import (
    BOEntry,
    GPHyper,
    Iteration,
    ResponseRecord,
    Stage2Entry,
    Stage2Iteration,
    Trajectory,
)


def _bowl(p) -> float:
    return float((p[0] - 0.3) ** 2 + (p[1] - 0.6) ** 2)


def test_a_bo_log_reads_back_to_the_same_records_and_lines(tmp_path):
    path = tmp_path / "log.jsonl"
    result = run(lambda pts: [(_bowl(p) if p[0] < 0.8 else float("nan"), {"y": [_bowl(p), None], "tag": "t"})
                              for p in pts], 2, BOSettings(budget=9, batch=2, seed=3, initial_points=5),
                 EvaluationLog(path, "k"), lambda x: True)
    lines = path.read_text().splitlines()[1:]
    records = sorted((BOEntry.from_json(json.loads(line)) for line in lines), key=lambda e: e.index)
    assert records == result.entries
    # the line a record writes is the line that was logged, key order included
    by_index = {json.loads(line)["index"]: line for line in lines}
    assert all(json.dumps(e.to_json()) == by_index[e.index] for e in result.entries)
    assert any(e.gp is not None for e in result.entries) and all(e.extra == {"tag": "t"} for e in result.entries)
    failed = [e for e in result.entries if e.status == "failed"]
    assert all(e.J is None and not e.ok for e in failed)


def test_stage1_fields_keep_their_order_and_nulls():
    line = {"index": 3, "batch": 1, "source": "ei", "x_unit": [0.25, 0.5], "J": 1.5e-4, "status": "ok",
            "y": [0.91, None], "statuses": ["ok", "failed: ValueError"], "x": {"C_Mx": 1.1, "M_c": 4.2e4},
            "frequency_hz": 1.02, "wall_s": 0.31, "gp": {"params": [1.0, 0.2, 0.3, 1e-6], "n": 7}}
    e = BOEntry.from_json(line)
    assert e.y == (0.91, None) and e.gp == GPHyper((1.0, 0.2, 0.3, 1e-6), 7) and e.x["C_Mx"] == 1.1
    assert json.dumps(e.to_json()) == json.dumps(line)


def test_stage2_gradient_and_screening_records_round_trip():
    initial = {"index": 0, "source": "initial", "x_unit": [0.5], "factors": [1.0], "y": [0.89, None],
               "statuses": ["ok", "failed"], "status": "failed", "J": None, "violation": None, "wall_s": 0.2}
    nlp = {"index": 5, "source": "nlp", "x_unit": [0.4], "factors": [0.99], "y": [0.901, 0.9],
           "statuses": ["ok", "ok"], "status": "ok", "J": 1e-6, "violation": 0.0, "wall_s": 0.2, "iteration": 1,
           "predicted": [0.9, 0.9], "spread": [0.01, 0.02], "nlp_status": "Solve_Succeeded", "nlp_objective": 2e-7,
           "tighten": [0.0, 0.0], "radius": 0.5, "gp_hyper": [[1.0, 2.0], [3.0, 4.0]], "tighten_next": [0.0, 0.001]}
    response = {"index": 2, "kind": "jacobian-exact", "x_unit": [0.5, 0.5], "y": [0.9, 0.95],
                "statuses": ["ok", "ok"], "J": 0.0025, "jacobian": [[0.1, 0.2], [0.3, 0.4]], "wall_s": 0.12,
                "simulations": 2}
    trajectory = {"index": 1, "x_unit": [[0.0, 0.0], [1 / 3, 0.0], [1 / 3, 1.0]], "y": [0.8, 0.85, 0.7],
                  "statuses": ["ok", "ok", "no-equilibrium"]}
    for cls, line in ((Stage2Entry, initial), (Stage2Entry, nlp), (ResponseRecord, response),
                      (Trajectory, trajectory)):
        assert json.dumps(cls.from_json(line).to_json()) == json.dumps(line), cls
    e = Stage2Entry.from_json(nlp)
    assert Stage2Iteration.of(e).to_json() == {"iteration": 1, "J": 1e-6, "violation": 0.0,
                                               "nlp": "Solve_Succeeded", "predicted_J": 2e-7}
    assert np.asarray(ResponseRecord.from_json(response).jacobian).shape == (2, 2)
    it = Iteration.from_json({"J": 0.1, "worst_violation": 0.0})
    assert it.J == 0.1 and math.isnan(it.frequency_hz)
