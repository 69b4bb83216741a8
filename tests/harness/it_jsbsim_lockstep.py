#!/usr/bin/env python3
"""Integration test (issue 18): JSBSim's AH-1S and pilot_node in lockstep over DDS.

Twice, each time with a fresh simulator and a fresh node: settle the AH-1S 10 s at 60 kt,
engage, then fly 20 s of simulated time at 200 Hz, one DDS round trip per frame (JSBSim's
pilot-station specific force in its native FRD ft/s^2 total form out, the node's inceptor
deflections back into JSBSim's controls through the gearing). Checks:
  - one output per frame, in order, for the frame's own stamp;
  - the two runs are identical, bit for bit (inputs and outputs);
  - the node's outputs equal an offline run of the exported discrete model on the recorded
    JSBSim channels, put through an independent numpy copy of the input adapter (FRD -> REP
    103, ft/s^2 -> m/s^2, trim = the engage sample), within 1e-9 of the peak;
  - the adapter's trim is 1 g up in REP 103 (so frame, units and kind were applied);
  - the loop is closed: the deflections change the flight (against a JSBSim run without
    the pilot) and stay well inside the output limits.
Run inside netns-run."""
import os
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

import jsbsim_bridge as jb  # noqa: E402
from biopilot_harness import ident, reference  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402

DURATION_S = 20.0
TOL = 1e-9
FT = 0.3048
LIMIT = 0.35


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def one_run(label, model_path):
    params = dict(jb.NODE_PARAMS, export_discrete_model=model_path)
    node = NodeProcess(params=params)
    bridge = jb.LockstepBridge()
    try:
        if not node.wait_file(model_path) or not bridge.wait_matched():
            raise RuntimeError(f"{label}: node did not start or match\n" + node.log_text())
        sim = jb.Ah1s()
        t0 = time.monotonic()
        rows = jb.fly(sim, bridge, DURATION_S)
        print(f"  {label}: {len(rows)} frames, {DURATION_S} s simulated in {time.monotonic() - t0:.1f} s"
              f" wall, {bridge.stray} stray outputs")
    finally:
        code = node.stop()
    return rows, code, node.log_text()


def adapter_reference(station):
    """numpy's own reading of the node parameters in jb.NODE_PARAMS: FRD -> FLU is
    (x, -y, -z) for both vectors, ft/s^2 -> m/s^2 on the linear ones, and the trim of every
    channel (all 'total') is the first (engage) sample."""
    raw = np.asarray(station, dtype=float)
    scale = np.array([FT, -FT, -FT, 1.0, -1.0, -1.0])
    si = raw * scale
    return si - si[0], si[0]


def main():
    failures = []
    tmp = tempfile.mkdtemp(prefix="it_jsbsim-")
    runs = []
    for i in (1, 2):
        model_path = os.path.join(tmp, f"discrete-{i}.json")
        rows, code, log = one_run(f"run {i}", model_path)
        check(code == 0, f"run {i}: node exits cleanly on SIGINT (code {code})", failures)
        check("input adapter: axes frd" in log, f"run {i}: node reports the adapter at start-up", failures)
        runs.append(rows)
    a, b = runs
    n = round(DURATION_S / jb.DT)
    check(len(a) == n and len(b) == n, f"one output per frame ({len(a)}, {len(b)} of {n})", failures)
    check([r[3] for r in a] == list(range(1, n + 1)), "node steps 1..N in frame order", failures)
    same = all(ra[0] == rb[0] and ra[1] == rb[1] and ra[2] == rb[2] for ra, rb in zip(a, b))
    check(same and len(a) == len(b), "the two runs are identical (stamps, JSBSim channels, deflections)", failures)

    m = reference.load_model(os.path.join(tmp, "discrete-1.json"))
    check(abs(m["sample_time"] - jb.DT) < 1e-15, f"exported model step = JSBSim frame ({m['sample_time']})", failures)
    u6, trim = adapter_reference([r[1] for r in a])
    check(abs(trim[2] - 9.80665) < 0.3 and abs(trim[0]) < 1.0 and abs(trim[1]) < 1.0,
          f"trim captured at engage in REP 103 SI: {np.round(trim[:3], 3)} m/s^2 (1 g up)", failures)
    names = [p["name"] for p in m["inputs"]]
    chans = ["accel_x", "accel_y", "accel_z", "ang_accel_x", "ang_accel_y", "ang_accel_z"]
    u = np.zeros((len(a), len(names)))
    for j, nm in enumerate(names):
        u[:, j] = u6[:, chans.index(nm)]
    y_ref = ident.simulate(m["a"], m["b"], m["c"], m["d"], u)
    outs = [p["name"] for p in m["outputs"]]
    y = np.array([r[2] for r in a])
    for k, axis in enumerate(("collective", "cyclic_longitudinal", "cyclic_lateral")):
        if axis not in outs:
            continue
        ref = y_ref[:, outs.index(axis)]
        peak = float(np.max(np.abs(ref)))
        err = float(np.max(np.abs(y[:, k] - ref)))
        check(err <= TOL * max(peak, 1e-12) and peak < 0.5 * LIMIT,
              f"{axis}: node = offline model on the recorded inputs, max err {err:.2e} "
              f"(peak {peak:.3e} rad, limit {LIMIT})", failures)
    # The deflections reach JSBSim: the flight differs from the one without the pilot.
    free = np.array(jb.fly_open_loop(DURATION_S))
    flown = np.array([r[1] for r in a])
    dz = float(np.max(np.abs(flown[:, 2] - free[:, 2])))
    check(dz > 1e-3, f"closed loop: pilot-station z differs from the pilot-free flight by up to {dz:.3f} ft/s^2",
          failures)
    check(float(np.max(np.abs(y[:, 0]))) > 1e-4, "the pilot's collective response is not trivial", failures)
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
