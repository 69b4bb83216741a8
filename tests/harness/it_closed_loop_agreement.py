#!/usr/bin/env python3
"""Integration test: the DDS closed loop equals the in-process `biopilot sim`.

pilot_node + puma_node run in lockstep (the loop starts on puma_node's kick and advances
dt per round trip) with the same pilot model file, the same gearings, the same travel
limits (pilot_node `limits.*` = `closed_loop::DEFAULT_TRAVEL`) and a collective doublet
injected by puma_node (`excitation.*`; `biopilot sim --excitation` with the same spec).
This script records /cockpit/accel (y_k, stamped t_k) and /pilot/inceptors (theta_k,
stamped t_k) and compares them sample for sample with the CSV rows of `biopilot sim`
(row k: y_k and theta_k at t_k; docs/closed_loop.md, "Timing").

Tolerance: 1e-9 of each channel's peak. The vehicle side is the same code on both sides
(`biopilot sim` starts from puma_node's VehicleCore and applies gearing and excitation in
the same order) and DDS carries the float64 values exactly, so the only difference is the
pilot kernel: `biopilot sim` multiplies the ZOH matrices densely in physical coordinates,
pilot_node runs the modal kernel (z = T^-1 x); their rounding differs by ~1e-16 per step,
and the loop carries it along with the signal (tests/closed_loop_agreement.rs measures
~1e-12 in process).

Three runs: the collective gearing at 0.3 and at 1.1 x the critical gearing that
`biopilot margin` reports for this pilot (cyclic gearings 1): below it the doublet's
response decays, above it both loops grow alike; and a collective gearing ramp
(puma_node `gearing_ramp.*`, `biopilot sim --gearing-ramp`) with the hover hold on
(`hold.enable`, `--hold`), which must also agree, with
puma_node's current gearing on /vehicle/gearing (std_msgs/Float64MultiArray) and in its
/diagnostics (`gearing_now`). Run inside netns-run."""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.records import to_ns  # noqa: E402
from biopilot_harness.transport_cyclone import _qos  # noqa: E402

DT = 0.001
TOL = 1e-9
BIOPILOT = os.environ.get("BIOPILOT", "biopilot")
PILOT = os.path.join(REPO, "models", "pilot-default.json")
TRAVEL = (0.2094, 0.35, 0.35)  # closed_loop::DEFAULT_TRAVEL (collective, cyclics)
# Collective doublet: +0.01 rad from 0.2 s for 0.2 s, then -0.01 rad for 0.2 s.
EXC = {"type": "doublet", "channel": "collective", "amplitude": 0.01, "start_s": 0.2,
       "duration_s": 0.4}
LOOP = {"mode": "lockstep", "dt": DT, "qos.input.reliability": "reliable",
        "qos.input.depth": 1000, "qos.output.depth": 1000}


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def critical_collective():
    """(lowest critical gearing, its Hz), (bounce crossing's gearing, its Hz) of the
    collective ray, from `biopilot margin --json` (every crossing, 0 Hz..Nyquist)."""
    out = subprocess.run([BIOPILOT, "margin", "--pilot", PILOT, "--json"], check=True,
                         capture_output=True, text=True).stdout
    ray = next(r for r in json.loads(out)["analysis"]["rays"] if r["ray"] == "collective")
    bounce = min((c for c in ray["crossings"] if 2.0 <= c["freq_hz"] <= 8.0 and c["change"] > 0),
                 key=lambda c: c["gearing"])
    return (ray["critical_gearing"], ray["critical_freq_hz"]), (bounce["gearing"], bounce["freq_hz"])


def run_dds(accel_reader, inc_reader, g_coll, n, puma_extra=None, side=None):
    pilot = NodeProcess(params=dict(LOOP, **{
        "model": PILOT, "limits.collective": TRAVEL[0],
        "limits.cyclic_longitudinal": TRAVEL[1], "limits.cyclic_lateral": TRAVEL[2]}))
    puma = NodeProcess(binary=os.environ.get("PUMA_NODE"), params=dict(LOOP, **{
        "gearing.collective": g_coll, "lockstep.kick_period_s": 0.2,
        **{f"excitation.{k}": v for k, v in EXC.items()}, **(puma_extra or {})}))
    accels, incs = {}, {}
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and (len(accels) < n + 1 or len(incs) < n):
            for s in accel_reader.take(N=2000):
                if isinstance(s, m.AccelStamped):
                    a = s.accel
                    accels[to_ns(s.header.stamp.sec, s.header.stamp.nanosec)] = (
                        a.linear.x, a.linear.y, a.linear.z, a.angular.x, a.angular.y, a.angular.z)
            for s in inc_reader.take(N=2000):
                if isinstance(s, m.InceptorDeflection):
                    incs[to_ns(s.header.stamp.sec, s.header.stamp.nanosec)] = (
                        s.collective, s.cyclic_longitudinal, s.cyclic_lateral)
            if side is not None:
                side()
            time.sleep(0.01)
    finally:
        codes = (pilot.stop(), puma.stop())
    if len(accels) < n + 1 or len(incs) < n:
        print(f"pilot log\n{pilot.log_text()}\npuma log\n{puma.log_text()}", file=sys.stderr)
    return accels, incs, codes


def run_sim(g_coll, n, extra=()):
    spec = ":".join(str(EXC[k]) for k in ("type", "channel", "amplitude", "start_s", "duration_s"))
    with tempfile.NamedTemporaryFile(suffix=".csv", delete=False) as f:
        path = f.name
    try:
        subprocess.run([BIOPILOT, "sim", "--scenario", "bounce", "--pilot", PILOT,
                        "--excitation", spec, "--gearing", "1", "--collective-gearing",
                        repr(g_coll), "--duration", repr(n * DT), "-o", path, *extra],
                       check=True, capture_output=True, text=True)
        rows = np.loadtxt(path, delimiter=",", skiprows=1)
    finally:
        os.unlink(path)
    return rows[:, 2:8], rows[:, 11:14], rows[:, 1]


def envelope(y, c, t0, t1):
    return float(np.max(np.abs(y[int(t0 / DT):int(t1 / DT), c])))


def compare(label, g_coll, n, accel_reader, inc_reader, failures, puma_extra=None,
            sim_extra=(), side=None):
    print(f"{label}: collective gearing {g_coll}, {n} steps")
    accels, incs, codes = run_dds(accel_reader, inc_reader, g_coll, n, puma_extra, side)
    stamps = sorted(accels)
    s0 = stamps[0] if stamps else 0
    dt_ns = int(round(DT * 1e9))
    want = [s0 + k * dt_ns for k in range(n + 1)]
    check(stamps[:n + 1] == want, f"{label}: the loop ran by itself, stamps advance by dt "
          f"({len(stamps)} accel, {len(incs)} inceptor samples)", failures)
    check(codes == (0, 0), f"{label}: both nodes exit cleanly {codes}", failures)
    if stamps[:n + 1] != want or any(s not in incs for s in want[:n]):
        return None
    y_dds = np.array([accels[s] for s in want[:n]])
    th_dds = np.array([incs[s] for s in want[:n]])
    y_sim, th_sim, t_sim = run_sim(g_coll, n, sim_extra)
    check(y_sim.shape == (n, 6) and np.allclose(t_sim, np.arange(n) * DT, rtol=0, atol=1e-9),
          f"{label}: biopilot sim gives {n} rows at t_k = k dt", failures)
    if y_sim.shape != (n, 6):
        return None
    peak_y = np.maximum(np.max(np.abs(y_sim), axis=0), 1e-3)
    peak_t = np.maximum(np.max(np.abs(th_sim), axis=0), 1e-6)
    ey = float(np.max(np.max(np.abs(y_dds - y_sim), axis=0) / peak_y))
    et = float(np.max(np.max(np.abs(th_dds - th_sim), axis=0) / peak_t))
    check(bool(np.all(y_dds[0] == y_sim[0])), f"{label}: the kick (y_0) is the same number", failures)
    check(ey <= TOL and et <= TOL,
          f"{label}: max |DDS - sim| / channel peak: accelerations {ey:.2e}, inceptors {et:.2e} "
          f"(<= {TOL:g}; peak |accel| {float(np.max(np.abs(y_sim))):.3f} m/s^2, "
          f"peak |collective| {float(np.max(np.abs(th_sim[:, 0]))):.2e} rad)", failures)
    return y_dds, y_sim


# Collective gearing ramp: 0.2 -> 0.6 at 0.5 1/s from 0.5 s (reaches the cap at 1.3 s).
RAMP = (0.2, 0.5, 0.5, 0.6)  # G0, rate 1/s, start s, max


def ramp_run(dp, accel_reader, inc_reader, failures):
    g0, rate, start, cap = RAMP
    gear_reader = DataReader(dp, Topic(dp, "rt/vehicle/gearing", m.Float64MultiArray), qos=_qos(True, 1000))
    diag_reader = DataReader(dp, Topic(dp, "rt/diagnostics", m.DiagnosticArray), qos=_qos(True, 100))
    gears, diags = [], []

    def side():
        gears.extend(s for s in gear_reader.take(N=1000) if isinstance(s, m.Float64MultiArray))
        diags.extend(s for s in diag_reader.take(N=100) if isinstance(s, m.DiagnosticArray))

    puma_extra = {"gearing_ramp.collective": rate, "gearing_ramp.start_s": start,
                  "gearing_ramp.max": cap, "diagnostics_period_s": 0.2, "hold.enable": "true"}
    compare("gearing ramp + hover hold", g0, 2000, accel_reader, inc_reader, failures, puma_extra,
            ("--gearing-ramp", f"{rate}:{start}:{cap}", "--hold"), side)
    side()
    coll = [g.data[0] for g in gears]
    check(len(gears) > 10 and all(len(g.data) == 4 and list(g.data[1:]) == [1.0, 1.0, 1.0] for g in gears)
          and all(g.layout.dim[0].label == "collective,cyclic_longitudinal,cyclic_lateral,pedals"
                  and g.layout.dim[0].size == 4 for g in gears),
          f"/vehicle/gearing: {len(gears)} messages, data [collective, cyclic_longitudinal, "
          f"cyclic_lateral, pedals], layout labelled", failures)
    if not coll:
        return
    jumps = [b - a for a, b in zip(coll, coll[1:])]
    # A change > 1e-3 triggers a message, so consecutive ones differ by at most 1e-3 plus
    # one step's increment (rate dt), and never go down.
    check(coll[0] == g0 and coll[-1] == cap and min(jumps) >= 0.0
          and max(jumps) <= 1e-3 + rate * DT + 1e-12,
          f"/vehicle/gearing follows the ramp {coll[0]} -> {coll[-1]}, steps between messages "
          f"{min(jumps):.1e}..{max(jumps):.2e}", failures)
    now = [kv.value for d in diags for st in d.status if st.name.startswith("puma_node")
           for kv in st.values if kv.key == "gearing_now"]
    check(len(now) > 0 and any(v.startswith("[0.6") for v in now),
          f"/diagnostics gearing_now every period ({len(now)}: first {now[:1]}, last {now[-1:]})", failures)


def main():
    failures = []
    (g_crit, f_crit), (g_star, f_star) = critical_collective()
    print(f"biopilot margin: critical collective gearing {g_crit:.4f} at {f_crit:.3f} Hz, "
          f"bounce crossing {g_star:.4f} at {f_star:.3f} Hz")
    check(0.3 < g_crit, f"0.3 is below the critical gearing {g_crit:.4f}", failures)
    dp = DomainParticipant(0)
    accel_reader = DataReader(dp, Topic(dp, "rt/cockpit/accel", m.AccelStamped), qos=_qos(True, 20000))
    inc_reader = DataReader(dp, Topic(dp, "rt/pilot/inceptors", m.InceptorDeflection), qos=_qos(True, 20000))
    # Since issue 14 the collective loop has two crossings: the 0.29 Hz yaw-collective mode,
    # unstable from a gearing of ~0.7 (`margin`'s critical gearing), and the bounce at G*
    # (heave, accel_z). "Below critical" is below both: 0.3 (as in
    # tests/closed_loop_agreement.rs); "above" is 1.1 G*, where the bounce grows without
    # reaching the collective's travel limit in 5 s (docs/puma.md).
    below = compare("below critical", 0.3, 3000, accel_reader, inc_reader, failures)
    if below is not None:
        y_dds, y_sim = below
        a, b = envelope(y_sim, 2, 0.6, 1.6), envelope(y_sim, 2, 2.0, 3.0)
        check(b < a, f"below critical: |accel_z| decays after the doublet ({a:.3f} -> {b:.3f})", failures)
    time.sleep(0.5)
    accel_reader.take(N=20000)
    inc_reader.take(N=20000)
    above = compare("above critical", round(1.1 * g_star, 4), 5000, accel_reader, inc_reader, failures)
    if above is not None:
        y_dds, y_sim = above
        gd = envelope(y_dds, 2, 3.5, 5.0) / envelope(y_dds, 2, 1.0, 2.5)
        gs = envelope(y_sim, 2, 3.5, 5.0) / envelope(y_sim, 2, 1.0, 2.5)
        check(gd > 2.0 and gs > 2.0 and abs(gd - gs) <= 1e-6 * gs,
              f"above critical: both grow alike (|accel_z| envelope x{gd:.4f} DDS, x{gs:.4f} sim, "
              f"1.0-2.5 s -> 3.5-5.0 s)", failures)
    time.sleep(0.5)
    accel_reader.take(N=20000)
    inc_reader.take(N=20000)
    ramp_run(dp, accel_reader, inc_reader, failures)
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
