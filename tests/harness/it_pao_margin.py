#!/usr/bin/env python3
"""Integration test (issues 8, 15): with parameter vehicle_model, pilot_node publishes the
model-based PAO margin on /pilot/pao_margin (biopilot_msgs/PaoMargin) at about 10 Hz: its
verdict, unstable modes and gain margins are the ones `biopilot margin --json --fast`
computes for the same models, gearing and step (the same analysis), the band is 0 Hz to the
Nyquist frequency of the 1 ms step, and /diagnostics carries a pao_margin status with the
same level, its message leading with the verdict.
Run inside netns-run."""
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.transport_cyclone import _qos  # noqa: E402


def main():
    vehicle = os.path.join(REPO, "data", "puma", "puma_hover_lti.json")
    gearing = 0.8
    biopilot = os.environ.get("BIOPILOT", os.path.join(REPO, "target", "release", "biopilot"))
    ref = json.loads(subprocess.run(
        [biopilot, "margin", "--vehicle", vehicle, "--gearing", f"{gearing},{gearing},{gearing},{gearing}",
         "--json", "--fast"], check=True, capture_output=True, text=True).stdout)["analysis"]
    # One entry per ray but the "all" one (each axis, then both cyclics together).
    rays = [r for r in ref["rays"] if r["ray"] != "all"]
    want_axes = [r["ray"] for r in rays]
    want_gm = [r["gain_margin"] for r in rays]
    codes = {"STABLE": m.VERDICT_STABLE, "UNSTABLE_VEHICLE": m.VERDICT_UNSTABLE_VEHICLE,
             "UNSTABLE_PAO": m.VERDICT_UNSTABLE_PAO}
    want_verdict = codes[ref["verdict"]["verdict"]]
    want_modes = ref["verdict"]["unstable_modes"]
    dp = DomainParticipant(0)
    reader = DataReader(dp, Topic(dp, "rt/pilot/pao_margin", m.PaoMargin), qos=_qos(True, 100))
    diag = DataReader(dp, Topic(dp, "rt/diagnostics", m.DiagnosticArray), qos=_qos(True, 100))
    node = NodeProcess(params={"vehicle_model": vehicle, "pao.gearing": gearing})
    got, t_first, t_last, pao_status = [], None, None, None
    t0 = time.monotonic()
    while time.monotonic() - t0 < 15 and (len(got) < 20 or pao_status is None):
        for s in reader.take(N=100):
            if t_first is None:
                t_first = time.monotonic()
            if len(got) < 20:
                got.append(s)
                if len(got) == 20:
                    t_last = time.monotonic()
        for a in diag.take(N=100):
            for st in a.status:
                if st.name.endswith("pao_margin"):
                    pao_status = st
        time.sleep(0.02)
    span = t_last - t_first if t_first and t_last else 0.0
    code = node.stop()
    failures = []

    def check(ok, what):
        print(f"  {'ok  ' if ok else 'FAIL'} {what}")
        if not ok:
            failures.append(what)

    check(len(got) >= 10, f"{len(got)} PaoMargin messages received")
    if got:
        msg = got[-1]
        check(list(msg.axis) == want_axes and set(msg.method) == {"model"},
              f"entries {list(msg.axis)} / {list(msg.method)} (want {want_axes})")
        for ax, g, w in zip(msg.axis, msg.gain_margin, want_gm):
            same = math.isnan(g) if w is None else math.isclose(g, w, rel_tol=1e-9)
            check(same, f"{ax} gain margin {g} == biopilot margin {w}")
        check(msg.verdict == want_verdict,
              f"verdict {msg.verdict} == biopilot margin's {ref['verdict']['verdict']} ({want_verdict})")
        check(len(msg.unstable_freq_hz) == len(want_modes)
              and all(math.isclose(f, w["freq_hz"], rel_tol=1e-9)
                      for f, w in zip(msg.unstable_freq_hz, want_modes))
              and list(msg.unstable_pao) == [w["pao"] for w in want_modes]
              and list(msg.unstable_axis) == [w["dominant_axis"] for w in want_modes],
              f"unstable modes {list(msg.unstable_freq_hz)} Hz {list(msg.unstable_axis)} "
              f"pao {list(msg.unstable_pao)} == {[(w['freq_hz'], w['dominant_axis'], w['pao']) for w in want_modes]}")
        check(all(lo == 0.0 and hi == 500.0 for lo, hi in zip(msg.band_min_hz, msg.band_max_hz)),
              f"model band {list(zip(msg.band_min_hz, msg.band_max_hz))} = 0..500 Hz")
        # The level: the smallest margin's, and ERROR whenever the verdict is PAO.
        gm = min((g for g in msg.gain_margin if not math.isnan(g)), default=math.inf)
        rate = (len(got) - 1) / span if span > 0 else 0.0
        check(5.0 < rate < 15.0, f"rate {rate:.1f} Hz (period 0.1 s)")
        level = m.LEVEL_ERROR if gm <= 1.1 else m.LEVEL_WARN if gm <= 1.5 else m.LEVEL_OK
        if msg.verdict == m.VERDICT_UNSTABLE_PAO:
            level = m.LEVEL_ERROR
        check(msg.level == level, f"level {msg.level} for margin {gm:.3f}, verdict {msg.verdict}")
        check(pao_status is not None and pao_status.level == level
              and pao_status.message.startswith(ref["verdict"]["verdict"]),
              f"/diagnostics pao_margin status: {pao_status and (pao_status.level, pao_status.message)}")
    check(code == 0, f"clean exit (code {code})")
    if failures:
        print(node.log_text())
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
