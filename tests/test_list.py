"""`mjatt list`: each model has a one-line description and the vehicle it is for; each law says which
vehicle it flies; the parameter columns line up across every law, long names included."""

import json
import re
import subprocess

from mjatt import controllers


def _list(cmd, *args):
    p = subprocess.run(cmd + ["list", *args], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_models_have_a_description_and_a_vehicle(mjatt_cmd):
    models = json.loads(_list(mjatt_cmd, "--json"))["models"]
    assert set(models) >= {"satellite", "crazyflie", "winged_cone"}
    for name in ("satellite", "crazyflie", "winged_cone"):
        m = models[name]
        assert m["vehicle"] == name and m["file"].endswith(f"{name}.xml")
        assert 20 < len(m["description"]) < 120 and "\n" not in m["description"], m
    text = _list(mjatt_cmd)
    block = text.split("models (", 1)[1].split("\nscenes", 1)[0].splitlines()[1:]
    assert [line.split()[0] for line in block] == sorted(models)
    assert any(line.split()[1] == "[satellite]" and "reaction wheels" in line for line in block), block


def test_each_law_names_its_vehicle_and_the_columns_line_up(mjatt_cmd):
    text = _list(mjatt_cmd)
    section = text.split("controllers (", 1)[1].split("\nmodels (", 1)[0].splitlines()[1:]
    laws = [line for line in section if not line.startswith("      ")]
    assert len(laws) == len(controllers.REGISTRY)
    for line in laws:
        name, vehicle = re.match(r"  (\S+)\s+\[(\w+)\] ", line).groups()
        assert vehicle == controllers.vehicle_of(name)
    params = [line for line in section if re.match(r"      \S+\s+default ", line)]
    assert len(params) == sum(len(cls.PARAMS) for cls, _ in controllers.REGISTRY.values())
    assert len({line.index(" default ") for line in params}) == 1  # one column for "default"
    # the documentation column starts at the same place in every row whose default fits its column
    starts = {re.match(r"(      \S+\s+default \S.*?\s{2,})\S", line).end() - 1 for line in params
              if re.match(r"      \S+\s+default \S+(, \S+)*\s{2,}", line)}
    assert len(starts) == 1, starts
