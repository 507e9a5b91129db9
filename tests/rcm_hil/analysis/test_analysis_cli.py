"""`rcm-hil analyze` and `rcm-hil compare` on synthetic recordings: the JSON, the report files,
ratios, and the regression gate's exit status and words."""

import base64
import io
import json
import math
import re

import matplotlib.image
import numpy as np
import pytest

from rcm_hil.cli.main import main
from tests.rcm_hil.analysis.synthetic_runs import PERIOD, run_metadata, states, write_mcap

N = 1000
T = np.arange(N) * PERIOD
A = 0.01  # rad


def write_run(path, error_scale=1.0, controller="fsmcc", end=True):
    """A 1 s run whose joint-5 error is error_scale·A·sin(2π·5 t); F̂ only under FSMCC."""
    q_ref = np.column_stack([np.zeros(N), np.full(N, 1.0), np.full(N, 0.1)])
    q = q_ref.copy()
    q[:, 0] += error_scale * A * np.sin(2 * np.pi * 5 * T)
    tau = np.column_stack([np.sin(2 * np.pi * T), np.cos(2 * np.pi * T), np.ones(N)])
    f_hat = np.ones((N, 3)) if controller == "fsmcc" else None
    topics = {
        "/controller/state": states(T, q, q_ref, tau, f_hat=f_hat),
        "/plant/truth": [
            {
                "seq": k,
                "t": float(T[k]),
                "q": q[k].tolist(),
                "dq": [0.0] * 3,
                "friction": [0.5] * 3,
                "motor_torque": tau[k].tolist(),
            }
            for k in range(N)
        ],
    }
    return write_mcap(
        path, topics, run_metadata(controller=controller, duration=1.0), None if end else {}
    )


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("cli")
    return {
        "golden": write_run(root / "golden.mcap"),
        "same": write_run(root / "same.mcap"),
        "worse": write_run(root / "worse.mcap", error_scale=1.5),
        "smc": write_run(root / "smc.mcap", controller="smc"),
    }


def run_cli(capsys, *args):
    try:
        code = main([str(a) for a in args])
    except SystemExit as exit_:  # argparse's refusals
        code = exit_.code
    out = capsys.readouterr()
    assert "Traceback" not in out.out + out.err
    return code, out.out, out.err


def test_analyze_json_gives_every_metric_in_its_unit(capsys, runs):
    code, out, err = run_cli(capsys, "analyze", runs["golden"], "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["metrics"]["rms_error.j5"] == {
        "value": pytest.approx(A / math.sqrt(2), rel=1e-9),
        "unit": "rad",
        "label": "RMS position error",
        "section": "tracking",
    }
    assert report["run"]["controller"] == "fsmcc" and report["complete"] is True


def test_analyze_prints_a_table_of_the_metrics(capsys, runs):
    code, out, _ = run_cli(capsys, "analyze", runs["golden"])
    assert code == 0
    assert re.search(r"RMS position error\s+0\.007071\s+0\s+0\s+rad, rad, m", out), out


def _decoded(png: bytes) -> np.ndarray:
    return matplotlib.image.imread(io.BytesIO(png), format="png")


def test_analyze_report_writes_figures_and_a_page_that_embeds_them(capsys, runs, tmp_path):
    code, _, err = run_cli(capsys, "analyze", runs["golden"], "--report", tmp_path / "r")
    assert code == 0, err
    page = (tmp_path / "r" / "report.html").read_text()
    pngs = sorted((tmp_path / "r").glob("*.png"))
    assert {p.name for p in pngs} >= {
        "tracking_5.png",
        "tracking_6.png",
        "tracking_7.png",
        "error.png",
        "torque.png",
        "adaptive.png",
        "timing.png",
    }
    embedded = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert sorted(base64.b64decode(e) for e in embedded) == sorted(p.read_bytes() for p in pngs)
    for png in pngs:
        pixels = _decoded(png.read_bytes())
        assert pixels.shape[1] >= 400 and (pixels != pixels[0, 0]).any()  # not one colour
    assert 'data-metric="rms_error.j5"' in page and "http" not in page.replace(
        "http-equiv", ""
    )  # nothing to fetch


def test_compare_gives_ratios_to_the_first_run_and_overlays(capsys, runs, tmp_path):
    code, out, err = run_cli(
        capsys, "compare", runs["golden"], runs["worse"], "--report", tmp_path / "c"
    )
    assert code == 0, err
    assert re.search(r"rms_error\.j5\s+0\.007071\s+0\.01061\s+1\.5\s+rad", out), out
    page = (tmp_path / "c" / "compare.html").read_text()
    assert page.count("data:image/png;base64,") == 5
    assert 'data-metric="rms_error.j5" data-run="1" data-ratio="1">1.5<' in page


def test_the_gate_fails_naming_each_metric_that_got_worse(capsys, runs):
    code, out, _ = run_cli(
        capsys,
        "compare",
        "--baseline",
        runs["golden"],
        "--max-ratio",
        "rms_error=1.1",
        "--max-ratio",
        "tip_max_error=1.2",
        runs["same"],
        runs["worse"],
    )
    assert code == 1
    worse = [line for line in out.splitlines() if line.startswith("WORSE")]
    assert worse == [
        f"WORSE: rms_error.j5: 1.5× the baseline (limit 1.1×) in {runs['worse']}",
        f"WORSE: tip_max_error: 1.5× the baseline (limit 1.2×) in {runs['worse']}",
    ]


def test_the_gate_passes_runs_within_their_limits(capsys, runs):
    code, out, _ = run_cli(
        capsys,
        "compare",
        "--baseline",
        runs["golden"],
        "--max-ratio",
        "rms_error=1.6",
        runs["worse"],
    )
    assert code == 0
    assert "gate: every limited metric within its limit" in out


def test_the_gate_fails_a_run_that_lacks_a_limited_metric(capsys, runs):
    code, out, _ = run_cli(
        capsys,
        "compare",
        "--baseline",
        runs["golden"],
        "--max-ratio",
        "friction_error_rms.j5=2",
        runs["smc"],
    )
    assert code == 1
    assert f"WORSE: friction_error_rms.j5: not in {runs['smc']} (the baseline has it)" in out


def test_the_gate_fails_an_incomplete_recording(capsys, runs, tmp_path):
    cut = write_run(tmp_path / "no-end.mcap", end=False)  # no end-of-run counts: not complete
    cut.write_bytes(cut.read_bytes()[:-200])  # and no summary
    code, out, _ = run_cli(
        capsys, "compare", "--baseline", runs["golden"], "--max-ratio", "rms_error=10", cut
    )
    assert code == 1
    assert f"WORSE: {cut}: recording incomplete, the gate cannot vouch for it" in out


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["--max-ratio", "nosuch=1.1"], "no metric 'nosuch'"),
        (["--max-ratio", "rms_error"], "METRIC=RATIO"),
        (["--max-ratio", "rms_error=-1"], "above 0"),
    ],
)
def test_a_bad_limit_is_one_line_and_exit_2(capsys, runs, args, said):
    code, _, err = run_cli(capsys, "compare", "--baseline", runs["golden"], *args, runs["same"])
    assert code == 2 and said in err and len(err.splitlines()) == 1


def test_compare_needs_two_runs(capsys, runs):
    code, _, err = run_cli(capsys, "compare", runs["golden"])
    assert code == 2 and "two runs or more" in err
