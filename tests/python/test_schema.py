"""`multilift schema`: a JSON Schema (draft 2020-12) that every shipped scenario and the
README's examples satisfy and that rejects what the loader rejects by key (a misspelt
key, a key of another controller type, an unknown method); and the references made from
the field list (docs/scenarios.md, the README's column table) are current.

    MULTILIFT_BIN=build/multilift /usr/bin/python3 -m pytest tests/python/test_schema.py
"""

import glob
import json
import os
import re
import subprocess

import pytest

yaml = pytest.importorskip("yaml", reason="needs python3-yaml")
jsonschema = pytest.importorskip("jsonschema", reason="needs python3-jsonschema")

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("MULTILIFT_BIN", os.path.join(REPO, "build", "multilift"))
pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason=f"{CLI} is not built")


class Yaml12Loader(yaml.SafeLoader):
    """PyYAML reads YAML 1.1, where 1e-3 (no dot) is a string; the loader reads YAML
    1.2, where it is a number. This loader resolves numbers as 1.2 does."""


Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^[-+]?\.(inf|Inf|INF)$|^\.(nan|NaN|NAN)$"),
    list("-+0123456789."))


def load(text):
    return yaml.load(text, Loader=Yaml12Loader)


def cli(*args):
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


@pytest.fixture(scope="module")
def schema():
    rc, out, err = cli("schema")
    assert rc == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def validator(schema):
    return jsonschema.Draft202012Validator(schema)


def errors(validator, instance):
    return sorted(validator.iter_errors(instance), key=lambda e: list(e.absolute_path))


def shipped():
    return sorted(glob.glob(os.path.join(REPO, "scenarios", "*.yaml")) +
                  glob.glob(os.path.join(REPO, "tests", "data", "*.yaml")))


def test_the_schema_is_a_draft_2020_12_schema(schema):
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert set(schema["required"]) == {"duration", "payload", "vehicles", "controller"}


@pytest.mark.parametrize("path", shipped(), ids=os.path.basename)
def test_every_shipped_scenario_satisfies_it(validator, path):
    with open(path, encoding="utf-8") as fh:
        scenario = load(fh)
    assert [e.message for e in errors(validator, scenario)] == []
    # ... and so does its resolved form, every default filled in.
    rc, out, err = cli("validate", path)
    assert rc == 0, err
    assert [e.message for e in errors(validator, json.loads(out))] == []


@pytest.fixture
def relative():
    with open(os.path.join(REPO, "scenarios", "paper-relative-n4.yaml"), encoding="utf-8") as fh:
        return load(fh)


def rejected(validator, scenario, word):
    """The schema rejects the scenario, and some message names `word`."""
    found = errors(validator, scenario)
    assert found, "accepted"
    text = " ".join(e.message + " " + ".".join(map(str, e.absolute_path)) for e in found)
    assert word in text, text


def test_a_misspelt_key_is_rejected(validator, relative):
    relative["integrator"]["stepp"] = relative["integrator"].pop("step")
    rejected(validator, relative, "stepp")


def test_a_misspelt_top_level_key_is_rejected(validator, relative):
    relative["duraton"] = relative.pop("duration")
    rejected(validator, relative, "duraton")


def test_a_key_of_another_controller_type_is_rejected(validator, relative):
    relative["controller"]["formation_rate"] = 0.5  # inertial only
    rejected(validator, relative, "formation_rate")


def test_unknown_values_and_missing_keys_are_rejected(validator, relative):
    bad = json.loads(json.dumps(relative))
    bad["integrator"]["method"] = "rkmk5"
    rejected(validator, bad, "rkmk5")
    bad = json.loads(json.dumps(relative))
    del bad["payload"]["mass"]
    rejected(validator, bad, "mass")
    bad = json.loads(json.dumps(relative))
    bad["controller"]["gains"]["k_q"] = 0
    rejected(validator, bad, "0")
    bad = json.loads(json.dumps(relative))
    bad["vehicles"][1]["link_direction"] = {"theta": 0, "psi": 80}
    rejected(validator, bad, "psi")


def test_a_reference_without_type_is_a_hover(validator, relative):
    relative["reference"] = {"point": [0, 0, -1]}
    assert errors(validator, relative) == []
    relative["reference"] = {"type": "paper", "point": [0, 0, -1]}
    rejected(validator, relative, "point")


def readme_yaml_blocks():
    with open(os.path.join(REPO, "README.md"), encoding="utf-8") as fh:
        return re.findall(r"```yaml\n(.*?)```", fh.read(), re.S)


def test_the_readmes_examples_satisfy_it(validator, relative):
    blocks = [load(b) for b in readme_yaml_blocks()]
    assert len(blocks) >= 2
    full = [b for b in blocks if "duration" in b]
    assert full, "the README shows a whole scenario"
    for b in full:
        assert [e.message for e in errors(validator, b)] == []
    for b in blocks:
        if set(b) == {"controller"}:  # a controller section: in a scenario of its vehicles
            n = len(b["controller"].get("formation", [])) or 1
            s = json.loads(json.dumps(relative))
            s["vehicles"] = s["vehicles"][:n]
            s["controller"] = b["controller"]
            assert [e.message for e in errors(validator, s)] == []


def generated_part(path, marker):
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    m = re.search(r"<!-- %s: generated by `([^`]*)` -->\n(.*?)<!-- end of %s -->" %
                  (marker, marker), text, re.S)
    assert m, f"{path} has no generated {marker}"
    return m.group(1), m.group(2)


@pytest.mark.parametrize("path,marker", [("docs/scenarios.md", "keys"), ("docs/sweeps.md", "keys"),
                                         ("README.md", "columns")])
def test_the_references_made_from_the_lists_are_current(path, marker):
    command, part = generated_part(os.path.join(REPO, path), marker)
    rc, out, err = cli(*command.split()[1:])
    assert rc == 0, err
    assert part == out, f"{path} is out of date: run `{command}` and paste its output"


def column_regex(pattern):
    """A regular expression for a row of `schema --columns`: `x<i>_x..z`, `R0_11..33`,
    `rotor<i>_1..4`, `t`."""
    tokens = {"<i>": r"[1-9]\d*", "_x..z": "_[xyz]", "_11..33": "_[123][123]"}
    out = ""
    for part in re.split(r"(<i>|_x\.\.z|_11\.\.33|_1\.\.\d)", pattern):
        if part in tokens:
            out += tokens[part]
        elif re.fullmatch(r"_1\.\.\d", part):
            out += f"_[1-{part[-1]}]"
        else:
            out += re.escape(part)
    return re.compile(out + "$")


def test_every_column_of_every_shipped_scenario_is_in_the_contract(tmp_path):
    """Each column a shipped scenario writes matches a row of `schema --columns` (the
    README's table): before, a rigid-body load's R0_11..33 and W0_x..z were in none."""
    rc, out, err = cli("schema", "--columns")
    assert rc == 0, err
    rows = [re.findall(r"`([^`]*)`", line)[0] for line in out.splitlines()[2:]]
    patterns = [column_regex(r) for r in rows]
    assert all(any(p.match(c) for p in patterns) for c in ("t", "x12_y", "R3_21", "rotor3_4"))
    assert not any(p.match(c) for p in patterns for c in ("x0_y", "rotor3_5", "R3_41"))
    missing = {}
    for path in sorted(glob.glob(os.path.join(REPO, "scenarios", "*.yaml"))):
        folder = tmp_path / os.path.basename(path)
        rc, _, err = cli("run", path, "--set", "duration=0.01", "-o", str(folder), "--no-report")
        assert rc in (0, 1, 4, 5), err
        with open(folder / "trajectory.csv", encoding="utf-8") as f:
            header = f.readline().strip().split(",")
        unknown = [c for c in header if not any(p.match(c) for p in patterns)]
        if unknown:
            missing[os.path.basename(path)] = unknown
    assert not missing, f"columns in no row of `schema --columns`: {missing}"


@pytest.fixture(scope="module")
def sweep_validator():
    rc, out, err = cli("schema", "--sweep")
    assert rc == 0, err
    schema = json.loads(out)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(REPO, "sweeps", "*.yaml"))),
                         ids=os.path.basename)
def test_every_shipped_sweep_satisfies_the_sweep_schema(sweep_validator, path):
    with open(path, encoding="utf-8") as fh:
        assert [e.message for e in errors(sweep_validator, load(fh))] == []


def test_the_sweep_schema_rejects_what_the_reader_rejects_by_key(sweep_validator):
    with open(os.path.join(REPO, "sweeps", "realistic-monte-carlo.yaml"), encoding="utf-8") as fh:
        good = load(fh)
    bad = json.loads(json.dumps(good))
    bad["grdi"] = {}
    rejected(sweep_validator, bad, "grdi")
    bad = json.loads(json.dumps(good))
    bad["random"]["axes"]["payload.mass"] = {"unifrom": [0.3, 0.5]}
    rejected(sweep_validator, bad, "unifrom")
    bad = json.loads(json.dumps(good))
    bad["settling"] = {"fraction": 0.1, "threshold": 0.2}
    rejected(sweep_validator, bad, "too many")
    bad = json.loads(json.dumps(good))
    del bad["base"]
    rejected(sweep_validator, bad, "base")
    bad = json.loads(json.dumps(good))
    bad["save"] = "all"
    rejected(sweep_validator, bad, "all")
