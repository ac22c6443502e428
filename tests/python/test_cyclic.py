"""A cyclic stage from Python: the protocol from a dict, the per-cycle rows in the stage results as
in cycles.csv (docs/python.md, docs/protocol-reference.md "Cyclic stages")."""
import csv

import grainlab

CELL = {
    "specimen": {"boundary": "periodic", "particles": 300, "grading_diameter_mm": [0.15, 0.30],
                 "grading_passing_percent": [0.0, 100.0], "p0_kPa": 200.0, "compaction_friction": 0.1, "seed": 3},
    "servo": {"max_strain_rate": 100.0},
    "output": {"every": 250},
    "stages": [{"name": "cycles", "type": "cyclic", "control": "stress", "drainage": "undrained",
                "axial_strain_rate": 5.0, "q_amplitude_kPa": 60.0, "stop": {"cycles": 2}}],
}


def test_the_cycles_of_a_cyclic_stage_are_in_its_result_and_in_cycles_csv(tmp_path):
    test = grainlab.TriaxialTest(grainlab.protocol_from_dict(CELL), str(tmp_path / "run"), quiet=True)
    assert test.run() == 0
    result = test.stage_results[-1]
    assert result["type"] == "cyclic" and result["stop_reason"] == "2 cycles done"
    assert result["instability"] is None  # no onset is sought in a cyclic stage
    cycles = result["cycles"]
    assert [c["cycle"] for c in cycles] == [1, 2]
    with open(tmp_path / "run" / "cycles.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2
    for c, row in zip(cycles, rows):
        # cycles.csv prints 10 significant digits of the same numbers
        assert abs(float(row["pore_pressure_ratio"]) - c["pore_pressure_ratio"]) <= 1e-9 * max(1.0, abs(c["pore_pressure_ratio"]))
        assert c["q_max_kPa"] >= 60.0 and c["q_min_kPa"] <= -60.0
        assert abs(c["volumetric_strain_end"]) <= 1e-12  # undrained: the volume kept to round-off
    assert 0 < cycles[0]["pore_pressure_ratio"] < cycles[1]["pore_pressure_ratio"]  # pore pressure builds up
