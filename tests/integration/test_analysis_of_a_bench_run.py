"""The analysis of a real bench run (lockstep FSMCC, 2 s, one run for every test here):
the loader against the raw messages, `analyze --json` against metrics computed in this file
from the raw messages with the mcap reader alone, the run's git provenance, the report page in
headless Chromium, and the Foxglove layout's topics and fields."""

import json
import math
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from rcm_hil.recording.loader import load_run
from tests.integration.bench_runs import rcm_hil

pytestmark = pytest.mark.timeout(240)

ROOT = Path(__file__).resolve().parents[2]
LAYOUT = ROOT / "configs" / "foxglove" / "rcm-hil.json"
SKIP = 0.5  # s
D5 = 0.9715  # m, Table I
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """The run's MCAP, its raw messages per topic (mcap reader + json), its metadata, and
    `analyze --json --report` of it."""
    root = tmp_path_factory.mktemp("analysis-run")
    out = root / "fsmcc.mcap"
    run = rcm_hil(
        "run",
        "--bus",
        "virtual",
        "--clock",
        "lockstep",
        "--duration",
        "2",
        "--controller",
        "fsmcc",
        "--out",
        str(out),
    )
    assert run.returncode == 0, run.stdout + run.stderr
    raw: dict[str, list[dict]] = {}
    with open(out, "rb") as stream:
        reader = make_reader(stream)
        for _, channel, message in reader.iter_messages(log_time_order=False):
            raw.setdefault(channel.topic, []).append(json.loads(message.data))
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    analyzed = rcm_hil(
        "analyze", str(out), "--json", "--skip", str(SKIP), "--report", str(root / "report")
    )
    assert analyzed.returncode == 0, analyzed.stderr
    return out, raw, metadata, json.loads(analyzed.stdout), root / "report"


def raw_array(messages: list[dict], field: str) -> np.ndarray:
    return np.array([np.nan if m[field] is None else m[field] for m in messages], dtype=float)


def test_the_loader_gives_every_recorded_message_as_arrays(bench):
    out, raw, metadata, _, _ = bench
    run = load_run(out)
    assert {topic: len(table) for topic, table in run.topics.items()} == {
        topic: len(messages) for topic, messages in raw.items()
    }
    state = run["/controller/state"]
    for field in ("t", "q", "q_ref", "dq", "dq_ref", "tau", "f_hat", "theta", "latency"):
        np.testing.assert_array_equal(state[field], raw_array(raw["/controller/state"], field))
    np.testing.assert_array_equal(
        run["/plant/truth"]["friction"], raw_array(raw["/plant/truth"], "friction")
    )
    np.testing.assert_array_equal(run["/can/frames"]["id"], [m["id"] for m in raw["/can/frames"]])
    assert run.metadata["run"] == metadata["run"] and run.complete


def _dh(theta: float, d: float, alpha: float) -> np.ndarray:
    """Standard DH A = Rz(θ)·Tz(d)·Rx(α) (a = 0 on every RCM link), docs/rcm_model.md."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [[ct, -st * ca, st * sa, 0], [st, ct * ca, -ct * sa, 0], [0, sa, ca, d], [0, 0, 0, 1]]
    )


def _tip(q: np.ndarray) -> np.ndarray:
    return (_dh(q[0], D5, -math.pi / 2) @ _dh(q[1], 0, math.pi / 2) @ _dh(0, q[2], 0))[:3, 3]


def test_analyze_agrees_with_metrics_computed_from_the_raw_messages(bench):
    _, raw, metadata, report, _ = bench
    m = {key: entry["value"] for key, entry in report["metrics"].items()}
    states = raw["/controller/state"]
    t = raw_array(states, "t")
    keep = t >= SKIP
    q, q_ref = raw_array(states, "q")[keep], raw_array(states, "q_ref")[keep]
    dq, dq_ref = raw_array(states, "dq")[keep], raw_array(states, "dq_ref")[keep]
    tau = raw_array(states, "tau")[keep]
    for j, key in enumerate(("j5", "j6", "j7")):
        e = q[:, j] - q_ref[:, j]
        assert m[f"rms_error.{key}"] == pytest.approx(math.sqrt(np.mean(e**2)), rel=1e-9)
        assert m[f"max_error.{key}"] == pytest.approx(np.abs(e).max(), rel=1e-12)
        assert m[f"rms_velocity_error.{key}"] == pytest.approx(
            math.sqrt(np.mean((dq[:, j] - dq_ref[:, j]) ** 2)), rel=1e-9
        )
        variation = np.abs(np.diff(tau[:, j])).sum() / (t[keep][-1] - t[keep][0])
        assert m[f"chattering.{key}"] == pytest.approx(variation, rel=1e-9)
        assert m[f"rms_torque.{key}"] == pytest.approx(math.sqrt(np.mean(tau[:, j] ** 2)), rel=1e-9)
        assert m[f"peak_torque.{key}"] == pytest.approx(np.abs(tau[:, j]).max(), rel=1e-12)
    tip_mm = [1e3 * np.linalg.norm(_tip(a) - _tip(b)) for a, b in zip(q, q_ref, strict=True)]
    assert m["tip_rms_error"] == pytest.approx(math.sqrt(np.mean(np.square(tip_mm))), rel=1e-6)
    assert m["tip_max_error"] == pytest.approx(max(tip_mm), rel=1e-6)
    # F̂ against the truth of the same cycle (same bench time)
    truth = {round(s["t"] * 1000): s["friction"] for s in raw["/plant/truth"]}
    pairs = [
        (s["f_hat"], truth[round(s["t"] * 1000)])
        for s in states
        if s["t"] >= SKIP and round(s["t"] * 1000) in truth
    ]
    for j, key in enumerate(("j5", "j6")):
        error = np.array([f_hat[j] - true[j] for f_hat, true in pairs])
        assert m[f"friction_error_rms.{key}"] == pytest.approx(
            math.sqrt(np.mean(error**2)), rel=1e-9
        )
    # timing counts the whole run
    assert m["cycles"] == len(states)
    assert m["late_cycles"] == sum(s["late"] for s in states)
    assert m["missing_tpdo_samples"] == sum(s["latency"] is None for s in states)
    assert m["period_p99"] == pytest.approx(np.percentile([s["period"] for s in states[1:]], 99))
    assert m["latency_max"] == max(s["latency"] for s in states if s["latency"] is not None)
    # CAN: every frame's worst-case wire bits (11-bit: 47 + 8·dlc + (34 + 8·dlc − 1) // 4)
    frames = raw["/can/frames"]
    assert m["can_frames"] == len(frames)
    assert m["can_sync_frames"] == sum(f["id"] == 0x80 and not f["error"] for f in frames)
    bits = sum(47 + 8 * f["dlc"] + (34 + 8 * f["dlc"] - 1) // 4 for f in frames)
    span = max(f["t"] for f in frames) - min(f["t"] for f in frames) + 0.001
    bitrate = json.loads(metadata["run"]["config"])["bus"]["bitrate"]
    assert m["can_bus_load"] == pytest.approx(bits / (bitrate * span), rel=1e-12)


def test_the_run_metadata_names_the_git_commit_and_whether_the_tree_was_dirty(bench):
    _, _, metadata, report, _ = bench
    run = metadata["run"]

    def git(*args):
        return subprocess.run(
            ["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=30
        )

    head = git("rev-parse", "HEAD")
    if head.returncode != 0:  # not a git checkout
        assert run["git_commit"] == "unknown"
        return
    assert run["git_commit"] == head.stdout.strip()
    dirty = bool(git("status", "--porcelain", "--untracked-files=no").stdout.strip())
    assert run["git_dirty"] == json.dumps(dirty)
    assert report["run"]["git_commit"] == head.stdout.strip()
    assert report["run"]["git_dirty"] is dirty


# Writes what the reader's browser decoded of every figure into the page, for --dump-dom.
_PROBE = """<script>
window.addEventListener("load", () => {
  const seen = [];
  for (const img of document.images) {
    const canvas = document.createElement("canvas");
    canvas.width = img.naturalWidth; canvas.height = img.naturalHeight;
    const context = canvas.getContext("2d");
    context.drawImage(img, 0, 0);
    const px = context.getImageData(0, 0, canvas.width, canvas.height).data;
    let colours = 1;
    for (let i = 4; i < px.length; i += 4) {
      if (px[i] !== px[0] || px[i + 1] !== px[1] || px[i + 2] !== px[2] || px[i + 3] !== px[3]) {
        colours = 2; break;
      }
    }
    seen.push({alt: img.alt, width: img.naturalWidth, height: img.naturalHeight, colours});
  }
  const probe = document.createElement("pre");
  probe.id = "probe"; probe.textContent = JSON.stringify(seen);
  document.body.appendChild(probe);
});
</script>"""


class _Cells(HTMLParser):
    """The metric cells (data-metric → text) and the probe's text of a dumped DOM."""

    def __init__(self) -> None:
        super().__init__()
        self.cells: dict[str, str] = {}
        self.probe = ""
        self._open: str | None = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "td" and "data-metric" in attrs:
            self._open = attrs["data-metric"]
            self.cells[self._open] = ""
        elif tag == "pre" and attrs.get("id") == "probe":
            self._open = "#probe"

    def handle_endtag(self, tag):
        self._open = None

    def handle_data(self, data):
        if self._open == "#probe":
            self.probe += data
        elif self._open is not None:
            self.cells[self._open] += data


def test_the_report_page_shows_the_json_numbers_and_every_figure_in_chromium(bench, tmp_path):
    _, _, _, report, report_dir = bench
    chromium = next(
        (shutil.which(name) for name in ("chromium", "chromium-browser") if shutil.which(name)),
        None,
    )
    if chromium is None:
        pytest.skip("no chromium on PATH (.ci/run installs Debian's chromium package)")
    page = (report_dir / "report.html").read_text()
    probed = tmp_path / "probed.html"
    probed.write_text(page.replace("</body>", f"{_PROBE}\n</body>"))
    dumped = subprocess.run(
        [
            chromium,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={tmp_path / 'profile'}",
            "--dump-dom",
            probed.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
    )
    assert dumped.returncode == 0, dumped.stderr[-2000:]
    dom = _Cells()
    dom.feed(dumped.stdout)
    assert set(dom.cells) == set(report["metrics"])
    for key, entry in report["metrics"].items():
        shown = float(dom.cells[key])
        assert shown == pytest.approx(entry["value"], rel=5e-4, abs=1e-12), key
    figures = json.loads(dom.probe)
    assert sorted(f["alt"] for f in figures) == sorted(p.name for p in report_dir.glob("*.png"))
    assert len(figures) == 7
    for figure in figures:
        assert figure["width"] >= 400, figure
        assert figure["colours"] > 1, figure


def _resolve(message: dict, path: str):
    """The value at a Foxglove message path's field part (``q[0]``, ``a.b``) of ``message``."""
    value = message
    for name, index in re.findall(r"([A-Za-z_]\w*)((?:\[\d+\])*)", path):
        value = value[name]
        for i in re.findall(r"\[(\d+)\]", index):
            value = value[int(i)]
    return value


def test_every_topic_and_field_the_foxglove_layout_names_is_in_a_bench_recording(bench):
    _, raw, _, _, _ = bench
    layout = json.loads(LAYOUT.read_text())
    panels = layout["configById"]
    named = re.findall(
        r'"((?:Plot|StateTransitions|RosOut|RawMessages)![^"]+)"',
        json.dumps(panels["Tab!rcm"]["tabs"]),
    )
    assert set(named) | {"Tab!rcm"} == set(panels) and layout["layout"] == "Tab!rcm"
    checked = 0
    for panel_id, config in panels.items():
        for entry in config.get("paths", []):
            topic, _, field = entry["value"].partition(".")
            assert topic in raw, f"{panel_id}: no topic {topic}"
            value = _resolve(raw[topic][-1], field)  # the last: F̂ is set by then
            if panel_id.startswith("Plot!"):
                assert isinstance(value, int | float), f"{panel_id}: {entry['value']} = {value!r}"
            else:
                assert isinstance(value, str), f"{panel_id}: {entry['value']} = {value!r}"
            checked += 1
        for key in ("topicPath", "topicToRender"):
            if key in config:
                assert config[key] in raw, f"{panel_id}: no topic {config[key]}"
                checked += 1
    assert checked >= 30
