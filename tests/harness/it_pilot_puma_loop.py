#!/usr/bin/env python3
"""Integration test: pilot_node and puma_node close the loop in lockstep.

Both nodes wait for each other's output; puma_node starts the loop with its
initial trim state (the kick). With a collective step excitation on the
vehicle, the loop must run by itself (stamps of /cockpit/accel advancing by dt,
one InceptorDeflection per acceleration sample, each carrying its stamp), and
two independent runs must produce the same first N seat accelerations and
inceptor deflections bit for bit (deterministic simulator-in-the-loop).
This script only listens. Run inside netns-run."""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.records import to_ns  # noqa: E402
from biopilot_harness.transport_cyclone import _qos  # noqa: E402

N = 800
DT = 0.001
LOOP = {"mode": "lockstep", "dt": DT, "qos.input.reliability": "reliable",
        "qos.input.depth": 1000, "qos.output.depth": 1000}


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def run_once(dp, accel_reader, inc_reader):
    pilot = NodeProcess(params=LOOP)
    puma = NodeProcess(binary=os.environ.get("PUMA_NODE"), params=dict(LOOP, **{
        "excitation.type": "step", "excitation.channel": "collective",
        "excitation.amplitude": 0.0087, "excitation.start_s": 0.1, "excitation.duration_s": 0.0,
        "lockstep.kick_period_s": 0.2}))
    accels, incs = {}, {}
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and (len(accels) < N + 1 or len(incs) < N):
            for s in accel_reader.take(N=1000):
                if isinstance(s, m.AccelStamped):
                    a = s.accel
                    accels[to_ns(s.header.stamp.sec, s.header.stamp.nanosec)] = (
                        a.linear.x, a.linear.y, a.linear.z, a.angular.x, a.angular.y, a.angular.z)
            for s in inc_reader.take(N=1000):
                if isinstance(s, m.InceptorDeflection):
                    incs[to_ns(s.header.stamp.sec, s.header.stamp.nanosec)] = (
                        to_ns(s.input_stamp.sec, s.input_stamp.nanosec),
                        s.collective, s.cyclic_longitudinal, s.cyclic_lateral)
            time.sleep(0.01)
    finally:
        codes = (pilot.stop(), puma.stop())
    return accels, incs, codes, pilot, puma


def main():
    dp = DomainParticipant(0)
    accel_reader = DataReader(dp, Topic(dp, "rt/cockpit/accel", m.AccelStamped), qos=_qos(True, 10000))
    inc_reader = DataReader(dp, Topic(dp, "rt/pilot/inceptors", m.InceptorDeflection), qos=_qos(True, 10000))
    failures = []
    runs = []
    for r in range(2):
        accels, incs, codes, pilot, puma = run_once(dp, accel_reader, inc_reader)
        if len(accels) < N + 1:
            print(f"run {r}: pilot log\n{pilot.log_text()}\npuma log\n{puma.log_text()}", file=sys.stderr)
        stamps = sorted(accels)
        s0 = stamps[0] if stamps else 0
        dt_ns = int(round(DT * 1e9))
        first = stamps[:N + 1]
        check(len(first) == N + 1 and first == [s0 + k * dt_ns for k in range(N + 1)],
              f"run {r}: the loop ran by itself, accel stamps advance by dt ({len(stamps)} samples)", failures)
        inc_first = sorted(incs)[:N]
        check(inc_first == first[:N] and all(incs[s][0] == s for s in inc_first),
              f"run {r}: one inceptor sample per acceleration sample, stamped with it ({len(incs)})", failures)
        check(codes == (0, 0), f"run {r}: both nodes exit cleanly on SIGINT {codes}", failures)
        runs.append(([accels[s] for s in first], [incs[s][1:] for s in inc_first]))
        time.sleep(0.5)
        accel_reader.take(N=10000)
        inc_reader.take(N=10000)
    (a0, i0), (a1, i1) = runs
    check(len(a0) == len(a1) == N + 1 and a0 == a1, "two runs: identical seat accelerations", failures)
    check(len(i0) == len(i1) == N and i0 == i1, "two runs: identical inceptor deflections", failures)
    moved = max((abs(v[0]) for v in i0), default=0.0)
    check(moved > 0.0, f"the pilot responds to the vehicle (peak |collective| {moved:.3e} rad)", failures)
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
