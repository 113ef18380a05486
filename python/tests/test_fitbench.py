"""The Python module `fitbench` against the command line: the same documents, byte for byte.

Run from the repository (tools/test.sh does, after `cmake --install`):
    PYTHONPATH=<prefix>/lib/python3.11/dist-packages FITBENCH=build/fitbench python3 -m pytest python/tests
FITBENCH names the fitbench program to compare with (default: build/fitbench).
"""
import json
import os
import pathlib
import subprocess

import numpy
import pytest

import fitbench

REPO = pathlib.Path(__file__).resolve().parents[2]
FITBENCH = os.environ.get("FITBENCH", str(REPO / "build" / "fitbench"))


@pytest.fixture(autouse=True)
def in_repository(monkeypatch):
    # Paths in the documents' provenance are as given: run both sides from the repository.
    monkeypatch.chdir(REPO)


def cli(*args):
    return subprocess.run([FITBENCH, *args], check=False, capture_output=True, text=True)


def as_cli_writes(document):
    # nlohmann-json's dump(2) and Python's json.dumps(indent=2) agree on layout, key order (sorted by
    # the writer, kept by json.loads) and numbers (shortest round-trip representation both ways).
    return json.dumps(document, indent=2, ensure_ascii=False) + "\n"


def test_fit_returns_the_json_the_command_line_writes(tmp_path):
    out = tmp_path / "cli.json"
    assert cli("fit", "datasets/drag_000_table1.csv", "-q", "-o", str(out)).returncode == 0
    document = fitbench.fit("datasets/drag_000_table1.json")
    assert as_cli_writes(document) == out.read_text()
    assert document["schema"] == "fit" and document["schema_version"] == fitbench.schema_version
    assert document["status"] == "converged"
    # Synthetic from 000's Table I with C_D = 0.12 (the card's provenance): inside the 95% interval.
    truth = document["provenance"]["data_provenance"]["true_parameters"]["C_D"]["value"]
    low, high = document["parameters"]["C_D"]["ci95"]
    assert low < truth < high


def test_refine_closes_the_loop_on_a_shipped_dataset(tmp_path):
    out = tmp_path / "cli.refine.json"
    assert cli("refine", "datasets/tail_101.csv", "-q", "-o", str(out)).returncode == 0
    document = fitbench.refine("datasets/tail_101.json")
    assert as_cli_writes(document) == out.read_text()
    # tail_101 carries a bias the base model lacks (datasets/truth/tail_101.truth.json).
    assert document["verdict"] == "explained"
    assert document["effects_added"] == ["bias"]
    assert document["after"]["rmse"] < document["before"]["rmse"]


def test_arrays_and_a_card_dict_give_the_fit_of_the_file():
    card = json.loads((REPO / "datasets" / "drag_000_table1.json").read_text())
    lines = [l for l in (REPO / "datasets" / "drag_000_table1.csv").read_text().splitlines() if not l.startswith("#")]
    header = lines[0].split(",")
    values = numpy.array([[float(cell) for cell in line.split(",")] for line in lines[1:]])
    columns = {name.strip(): values[:, k] for k, name in enumerate(header)}  # in the file's units (the card's)
    from_file = fitbench.fit("datasets/drag_000_table1.json")
    from_arrays = fitbench.fit(card, data=columns)
    assert from_arrays["parameters"] == from_file["parameters"]
    assert from_arrays["metrics"] == from_file["metrics"]
    assert from_arrays["provenance"]["dataset"] == "<arrays>"
    assert from_arrays["provenance"]["card"] == "<card>"


def test_bad_input_raises_value_error_with_the_command_line_message():
    card = json.loads((REPO / "datasets" / "drag_000_table1.json").read_text())
    card["model"] = "no_such_model"
    with pytest.raises(ValueError, match=r"card <card>: model: unknown model 'no_such_model' \(known models: "):
        fitbench.fit(card, data={"U": [0.5, 1.0], "F": [0.1, 0.2]})
    with pytest.raises(ValueError, match=r"has 1 values, the first column 2: give every column the same length"):
        fitbench.fit("datasets/drag_000_table1.json", data={"U": [0.5, 1.0], "F": [0.1]})


def test_models_is_the_catalogue_the_command_line_prints():
    result = cli("models", "--json")
    assert result.returncode == 0
    assert fitbench.models() == json.loads(result.stdout)
    assert "decay" in [m["name"] for m in fitbench.models()]


def test_predict_gives_the_command_lines_prediction_and_band(tmp_path):
    out = tmp_path / "fit.json"
    assert cli("fit", "datasets/drag_000_table1.csv", "-q", "-o", str(out)).returncode == 0
    from_path = fitbench.predict(str(out), numpy.array([0.01, 0.05]))
    from_dict = fitbench.predict(json.loads(out.read_text()), [0.01, 0.05])
    assert from_path == from_dict
    assert from_path["band"] is True
    result = cli("predict", str(out), "--at", "0.01,0.05", "--sigma")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "U [m/s],F [N],F_sigma [N]"
    output = from_path["outputs"][0]
    for k, line in enumerate(lines[1:]):
        u, f, sigma = (float(cell) for cell in line.split(","))
        assert u == [0.01, 0.05][k]
        assert f == pytest.approx(output["values"][k], rel=1e-11)
        assert sigma == pytest.approx(output["stderr"][k], rel=1e-11)


def test_objective_is_the_cost_the_fit_minimises():
    # ½ χ² of the fit document at its optimum; larger away from it; the free parameters and bounds of
    # the card's table; a wrong length is a ValueError.
    document = fitbench.fit("datasets/decay_101.json")
    objective = fitbench.Objective("datasets/decay_101.json")
    free = [p for p in document["parameters"] if not document["parameters"][p]["fixed"]]
    assert sorted(objective.names) == sorted(free)
    x = [document["parameters"][n]["value"] for n in objective.names]
    assert objective(x) == pytest.approx(0.5 * document["metrics"]["chi2"], rel=1e-9)
    x[0] *= 1.01
    assert objective(x) > 0.5 * document["metrics"]["chi2"]
    assert objective.evaluations == 2
    assert len(objective.bounds) == len(objective.names)
    with pytest.raises(ValueError, match="one per free parameter"):
        objective([1.0])
