"""docs/schemas/*.schema.json describe the summary.json files the CLI writes: each schema is
valid JSON Schema (2020-12), real output of the command validates against it, and output
with a key removed or of the wrong type does not (so the schema is not vacuous)."""
import copy
import json
import subprocess
from pathlib import Path

import jsonschema
import pytest

SCHEMAS = Path(__file__).resolve().parents[2] / "docs" / "schemas"


def validator(name):
    store = {}
    for p in SCHEMAS.glob("*.schema.json"):
        s = json.loads(p.read_text(encoding="utf-8"))
        jsonschema.Draft202012Validator.check_schema(s)
        store[s["$id"]] = s
    schema = store[name]
    resolver = jsonschema.RefResolver.from_schema(schema, store=store)
    return jsonschema.Draft202012Validator(schema, resolver=resolver)


def run(cli, tmp_path, *args):
    out = tmp_path / "out"
    subprocess.run([cli, *args, "--out", str(out)], check=True, capture_output=True)
    return json.loads((out / "summary.json").read_text(encoding="utf-8"))


def test_reversal_summary_matches_its_schema(cli, tmp_path):
    v = validator("reversal-summary.schema.json")
    doc = run(cli, tmp_path, "reversal", "--feed", "3060,9180")
    v.validate(doc)
    assert len(doc) == 4 and "axis_loads" in doc[0]
    broken = copy.deepcopy(doc)
    del broken[0]["step_mm"]
    assert not v.is_valid(broken)
    broken = copy.deepcopy(doc)
    broken[1]["scheme"] = "xyz"
    assert not v.is_valid(broken)
    broken = copy.deepcopy(doc)
    broken[0]["axis_loads"]["C"]["peak_velocity_deg_per_s"] = "fast"
    assert not v.is_valid(broken)


def test_reversal_without_plateau_matches_its_schema(cli, tmp_path):
    # 20 mm at F9180: each half is shorter than the filter, so no plateau and no step, and a
    # note says why.
    v = validator("reversal-summary.schema.json")
    doc = run(cli, tmp_path, "reversal", "--length", "20", "--feed", "9180", "--scheme", "mcs")
    v.validate(doc)
    assert doc[0]["step_mm"] is None and doc[0]["plateau_note"]
    broken = copy.deepcopy(doc)
    del broken[0]["plateau_note"]
    assert not v.is_valid(broken)


def test_singularity_summary_matches_its_schema(cli, tmp_path):
    v = validator("singularity-summary.schema.json")
    doc = run(cli, tmp_path, "singularity", "--length", "10", "--transition-blocks", "32")
    v.validate(doc)
    assert [r["scheme"] for r in doc["runs"]] == ["mcs", "wcs"]
    broken = copy.deepcopy(doc)
    del broken["runs"][0]["max_contour_error_at"]
    assert not v.is_valid(broken)
    broken = copy.deepcopy(doc)
    broken["test"]["transition_blocks"] = 0.5
    assert not v.is_valid(broken)


@pytest.mark.parametrize("name", ["reversal-summary.schema.json",
                                  "singularity-summary.schema.json",
                                  "simulate-summary.schema.json"])
def test_schema_is_valid_json_schema(name):
    validator(name)


def test_simulate_summary_matches_its_schema(cli, tmp_path):
    v = validator("simulate-summary.schema.json")
    # A plain program: the generic record.
    plain = tmp_path / "plain.nc"
    plain.write_text("G0 X0 Y0 Z0\nG1 X10 F600\nG1 Y10\n", encoding="utf-8")
    doc = run(cli, tmp_path, "simulate", str(plain), "--series", "none")
    v.validate(doc)
    assert [r["scheme"] for r in doc] == ["mcs", "wcs"] and not doc[0]["reversal_test"]
    broken = copy.deepcopy(doc)
    del broken[0]["max_abs_contour_error_line"]
    assert not v.is_valid(broken)
    # A reversal test written by `generate`: the reversal record besides, npz series.
    prog = tmp_path / "rev.nc"
    subprocess.run([cli, "generate", "reversal", "--dialect", "fanuc", "-o", str(prog)],
                   check=True, capture_output=True)
    doc = run(cli, tmp_path, "simulate", str(prog), "--series", "npz")
    v.validate(doc)
    assert doc[0]["reversal_test"] and doc[0]["series_npz"].endswith(".npz")
    broken = copy.deepcopy(doc)
    del broken[0]["step_mm"]
    assert not v.is_valid(broken)


def test_reversal_without_series_matches_its_schema(cli, tmp_path):
    v = validator("reversal-summary.schema.json")
    doc = run(cli, tmp_path, "reversal", "--feed", "9180", "--series", "none")
    v.validate(doc)
    assert all("series_csv" not in r for r in doc)
