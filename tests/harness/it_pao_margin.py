#!/usr/bin/env python3
"""Integration test (issue 8): with parameter vehicle_model, pilot_node publishes the
model-based PAO margin on /pilot/pao_margin (biopilot_msgs/PaoMargin) at about 10 Hz, and
its gain margin is the one `biopilot margin --json` computes for the same models and gearing,
and /diagnostics carries a pao_margin status with the same level.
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
         "--json"], check=True, capture_output=True, text=True).stdout)
    # One entry per pilot axis, then the cyclic MIMO margin when the pilot drives both cyclics.
    want_axes = [a["axis"] for a in ref["axes"]]
    want_gm = [a["gain_margin"] for a in ref["axes"]]
    if ref.get("cyclic_mimo"):
        want_axes.append("cyclic")
        want_gm.append(ref["cyclic_mimo"]["gain_margin"])
    want = min(g for g in want_gm if g is not None)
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
        # The message's level follows the smallest margin over the axes (NaN: none found).
        gm = min(g for g in msg.gain_margin if not math.isnan(g))
        rate = (len(got) - 1) / span if span > 0 else 0.0
        check(5.0 < rate < 15.0, f"rate {rate:.1f} Hz (period 0.1 s)")
        level = 2 if gm <= 1.1 else 1 if gm <= 1.5 else 0
        check(msg.level == level, f"level {msg.level} for margin {gm:.3f}")
        check(pao_status is not None and pao_status.level == level,
              f"/diagnostics pao_margin status: {pao_status and (pao_status.level, pao_status.message)}")
    check(code == 0, f"clean exit (code {code})")
    if failures:
        print(node.log_text())
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
