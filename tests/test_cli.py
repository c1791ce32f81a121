import json
import subprocess
import sys

import pytest

from seqbook import cli, experiments


def test_list_names_every_experiment(capsys):
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out
    for name in experiments.EXPERIMENTS:
        assert name in out


def test_reproduce_json_is_one_object(capsys):
    assert cli.main(["reproduce", "logistic_lyapunov", "--scale", "quick", "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    payload = json.loads(out)
    assert set(payload) == {"experiment", "scale", "seed", "seconds", "metrics", "claims"}
    assert payload["experiment"] == "logistic_lyapunov" and payload["scale"] == "quick"
    assert abs(payload["metrics"]["lyapunov_at_r4"] - 0.693147) < 0.01
    keys = {"id", "claim", "paper", "ours", "holds", "source", "criterion"}
    assert all(set(c) == keys for c in payload["claims"])
    by_id = {c["id"]: c for c in payload["claims"]}
    assert set(by_id) == set(experiments.get("logistic_lyapunov").CLAIMS)
    assert all(isinstance(c["source"], str) and c["criterion"] for c in payload["claims"])
    assert isinstance(by_id["ln2_at_r4"]["ours"], float)  # a number, not a string


def test_reproduce_text(capsys):
    assert cli.main(["reproduce", "logistic_lyapunov", "--scale", "quick", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert "lyapunov_at_r4" in out and "claims hold" in out
    assert "source" in out and "criterion" in out and "ln2_at_r4" in out


def test_unknown_experiment_exits_2_with_the_list(capsys):
    assert cli.main(["reproduce", "no_such_thing"]) == 2
    err = capsys.readouterr().err
    assert "no_such_thing" in err and "logistic_lyapunov" in err


def test_bad_scale_is_a_usage_error(capsys):
    assert cli.main(["reproduce", "logistic_lyapunov", "--scale", "huge"]) == 2


def test_module_entry_point_runs_in_a_subprocess():
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "seqbook",
            "reproduce",
            "logistic_lyapunov",
            "--scale",
            "quick",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["seed"] == 0


def test_result_json_handles_numpy_and_nonfinite():
    import numpy as np

    r = experiments.Result(metrics={"a": np.float32(1.5), "b": np.array([1, 2]), "c": float("nan")})
    d = r.to_json_dict()
    assert d["metrics"] == {"a": 1.5, "b": [1, 2], "c": "nan"}
    json.dumps(d, allow_nan=False)


def test_experiment_lookup_errors():
    with pytest.raises(ValueError, match="unknown experiment"):
        experiments.get("nope")
    with pytest.raises(ValueError, match="unknown scale"):
        experiments.run("logistic_lyapunov", scale="huge")
