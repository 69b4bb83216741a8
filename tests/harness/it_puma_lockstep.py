#!/usr/bin/env python3
"""Integration test: puma_node in lockstep, this script playing pilot_node.

The node publishes its initial trim state first (the lockstep kick, step 0);
then each inceptor sample stamped t steps the vehicle once and comes back as
AccelStamped stamped t + dt. With a collective step excitation injected by the
node (-p excitation.*) plus a small pilot collective doublet sent by this
script, the seat accelerations must equal, sample for sample within 1e-9,
`biopilot puma simulate` (the same model run in process, with the same
parameters and the same inceptor samples), and the heave must go up after the
collective step. Run inside netns-run."""
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from biopilot_harness.cli import wait_matched  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.transport_puma import PumaTransport  # noqa: E402

N = 1500
DT = 0.001
TOL = 1e-9
AMP = 0.5 * np.pi / 180  # collective step excitation, rad
PARAMS = {
    "mode": "lockstep", "dt": DT, "speed_kt": 0.0,
    "excitation.type": "step", "excitation.channel": "collective",
    "excitation.amplitude": repr(AMP), "excitation.start_s": 0.3, "excitation.duration_s": 0.0,
}


def pilot_input(k):
    """The script's own collective: a 0.1 deg doublet from 0.9 s to 1.1 s."""
    t = k * DT
    a = 0.1 * np.pi / 180
    return a if 0.9 <= t < 1.0 else (-a if 1.0 <= t < 1.1 else 0.0)


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def reference(inputs_path):
    argv = [os.environ.get("BIOPILOT", "biopilot"), "puma", "simulate", "--steps", str(N),
            "--inputs", inputs_path]
    for k, v in PARAMS.items():
        argv += ["-p", f"{k}:={v}"]
    out = subprocess.run(argv, check=True, capture_output=True, text=True).stdout
    rows = [line.split(",") for line in out.strip().splitlines()[1:]]
    return np.array([[float(x) for x in r[2:]] for r in rows])


def main():
    failures = []
    params = dict(PARAMS)
    params.update({"qos.input.reliability": "reliable", "qos.input.depth": 5000,
                   "qos.output.depth": 5000, "lockstep.kick_period_s": 0.2})
    node = NodeProcess(binary=os.environ.get("PUMA_NODE"), params=params)
    t = PumaTransport(reliable_input=True)
    u = [pilot_input(k) for k in range(N)]
    try:
        if not wait_matched(t, 20):
            print("it_puma_lockstep: node did not start or match\n" + node.log_text(), file=sys.stderr)
            return 1
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not t.snapshot()[0]:
            time.sleep(0.05)
        kicks, _ = t.snapshot()
        check(len(kicks) > 0, "the node published its initial state first (lockstep kick)", failures)
        if not kicks:
            return 1
        s0 = kicks[0].stamp_ns
        dt_ns = int(round(DT * 1e9))
        for k in range(N):
            t.publish(s0 + k * dt_ns, collective=u[k])
            if k % 50 == 49:
                time.sleep(0.02)  # stay inside the reliable window on a loaded machine
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and len({r.stamp_ns for r in t.snapshot()[0]}) < N + 1:
            time.sleep(0.1)
        records, diags = t.snapshot()
    finally:
        t.close()
        code = node.stop()
    kick_copies = [r for r in records if r.stamp_ns == s0]
    stepped = sorted((r for r in records if r.stamp_ns != s0), key=lambda r: r.stamp_ns)
    check(all(r.values == kick_copies[0].values for r in kick_copies),
          f"kick repeats are identical ({len(kick_copies)} copies)", failures)
    check(len(stepped) == N, f"one output per inceptor sample ({len(stepped)} of {N})", failures)
    check([r.stamp_ns for r in stepped] == [s0 + (k + 1) * dt_ns for k in range(len(stepped))],
          "output k is stamped input stamp + dt", failures)
    check(all(r.frame_id == "pilot_seat" for r in records), "frame_id pilot_seat", failures)
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write("collective,cyclic_longitudinal,cyclic_lateral\n")
        for v in u:
            f.write(f"{v!r},0.0,0.0\n")
        inputs_path = f.name
    ref = reference(inputs_path)
    check(ref.shape == (N + 1, 6), f"reference has {N + 1} rows ({ref.shape[0]})", failures)
    if len(stepped) == N and ref.shape == (N + 1, 6):
        y = np.array([kick_copies[0].values] + [r.values for r in stepped])
        err = float(np.max(np.abs(y - ref)))
        peak = float(np.max(np.abs(ref[:, 2])))
        check(err <= TOL, f"max |node - in-process simulation| over 6 channels = {err:.3e} "
              f"(<= {TOL:g}; peak |accel_z| {peak:.3f} m/s^2)", failures)
        rev = 233  # one rotor revolution, steps
        k0 = int(0.3 / DT)
        before = float(np.mean(y[k0 - rev:k0, 2]))
        after = float(np.mean(y[k0 + 100:k0 + 100 + rev, 2]))
        check(after > 0.3 and abs(before) < 0.1 * after,
              f"collective step heaves the seat up: mean accel_z {before:+.4f} -> {after:+.4f} m/s^2", failures)
    levels = {d.level for d in diags}
    check(2 not in levels, "no ERROR diagnostics", failures)
    check(code == 0, f"clean exit on SIGINT (code {code})", failures)
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
