"""Protocols from files and from dicts: the same validation, the same messages naming the key."""
import re

import pytest

import grainlab

SHEAR = {
    "start": {"state": "consolidated.state"},
    "servo": {"gain_factor": 0.5, "max_strain_rate": 5.0},
    "stages": [
        {"name": "shear", "type": "drained", "axial_strain_rate": 5.0, "stop": {"q_kPa": 40.0}},
        {"name": "csd", "type": "csd", "csd_mode": "mean_stress_ramp", "mean_stress_rate_kPa_s": 20000.0,
         "stop": {"q_below_fraction": 0.8, "max_steps": 1000}},
    ],
    "output": {"every": 100},
}


def test_dict_and_file_give_the_same_protocol(tmp_path):
    path = tmp_path / "shear.toml"
    path.write_text(grainlab.to_toml(SHEAR))
    from_file = grainlab.load_protocol(str(path))
    from_dict = grainlab.protocol_from_dict(SHEAR)
    for p in (from_file, from_dict):
        assert [s.name for s in p.stages] == ["shear", "csd"]
        assert [s.type for s in p.stages] == ["drained", "csd"]
        assert p.start_state == "consolidated.state" and p.output_every == 100 and not p.has_specimen
    assert from_dict.stages[0].axial_strain_rate == 5.0


def _message_without_location(e):
    # "FILE:LINE: key 'k': reason" -> "key 'k': reason"
    return re.sub(r"^.*?: key ", "key ", str(e))


@pytest.mark.parametrize(
    "change, key, reason",
    [
        (lambda d: d["stages"][0]["stop"].update(q_kPa=-5.0), "stages[0].stop.q_kPa", "target stress must be > 0 kPa (got -5)"),
        (lambda d: d["servo"].update(gain_factr=0.5), "servo.gain_factr", "unknown key (did you mean 'gain_factor'?)"),
        (lambda d: d["stages"][1].update(type="triaxial"), "stages[1].type", "unknown value \"triaxial\"; expected one of"),
    ],
)
def test_bad_protocol_key_raises_config_error_naming_file_key_and_reason(tmp_path, change, key, reason):
    import copy

    bad = copy.deepcopy(SHEAR)
    change(bad)
    path = tmp_path / "bad.toml"
    path.write_text(grainlab.to_toml(bad))
    with pytest.raises(grainlab.ConfigError) as from_file:
        grainlab.load_protocol(str(path))
    message = str(from_file.value)
    print(f"\n  file: {message}")
    assert message.startswith(f"{path}:")
    assert re.match(rf"^{re.escape(str(path))}:\d+: key '{re.escape(key)}': ", message)
    assert reason in message
    assert isinstance(from_file.value, ValueError)
    with pytest.raises(grainlab.ConfigError) as from_dict:
        grainlab.protocol_from_dict(bad)
    print(f"  dict: {from_dict.value}")
    assert _message_without_location(from_dict.value) == _message_without_location(from_file.value)


def test_stage_from_dict_validates_like_a_stage_table():
    stage = grainlab.stage_from_dict({"type": "drained", "axial_strain_rate": 2.0, "stop": {"q_kPa": 10.0}})
    assert stage.type == "drained" and stage.name == "drained0"
    with pytest.raises(grainlab.ConfigError, match="key 'stages\\[0\\].stop': no stop condition given"):
        grainlab.stage_from_dict({"type": "drained", "axial_strain_rate": 2.0, "stop": {}})


def test_to_toml_writes_tables_arrays_and_values():
    text = grainlab.to_toml({"a": 1, "b": [0.15, 0.3], "t": {"s": "x\"y", "flag": True}, "arr": [{"k": 1.5}, {"k": 2}]})
    assert text == 'a = 1\nb = [0.15, 0.3]\n\n[t]\ns = "x\\"y"\nflag = true\n\n[[arr]]\nk = 1.5\n\n[[arr]]\nk = 2\n'
