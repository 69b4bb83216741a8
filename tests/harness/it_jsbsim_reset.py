#!/usr/bin/env python3
"""Integration test (issues 18 and 17): JSBSim resets mid-run and pilot_node carries on.

One node, one JSBSim AH-1S, in lockstep (jsbsim_bridge.NODE_PARAMS):
  1. fly 5 s after engage;
  2. reset JSBSim the way a simulator should tell the node: one std_msgs/Empty on the node's
     reset topic (/pilot/reset), then JSBSim's own reset (time back to 0, the same settling,
     so the stamps go back by 5 s) and 5 s more. Every frame is answered (no rejected-sample
     storm: late 0), reset_requests is 1, and since simulator, model state and trim all
     restart, the 5 s after the reset equal the first 5 s bit for bit;
  3. reset JSBSim again without telling the node: the node re-arms on the new time line by
     itself after input.rearm_samples (3) samples: exactly 2 frames unanswered (late 2),
     time_resets 1, every later frame answered.
Run inside netns-run."""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

import jsbsim_bridge as jb  # noqa: E402
from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.transport_cyclone import CycloneTransport, _qos  # noqa: E402

SEGMENT_S = 5.0


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def last_diag(t, name="pilot_node: /pilot"):
    for d in reversed(t.snapshot()[2]):
        if d.name == name:
            return d.values
    return {}


def wait_diag(t, pred, timeout=5.0):
    deadline = time.monotonic() + timeout
    v = {}
    while time.monotonic() < deadline:
        v = last_diag(t)
        if v and pred(v):
            return v
        time.sleep(0.05)
    return v


def main():
    failures = []
    node = NodeProcess(params=dict(jb.NODE_PARAMS, diagnostics_period_s=0.25))
    bridge = jb.LockstepBridge(timeout_s=5.0)
    # Diagnostics through the harness transport (it also writes an unused input topic).
    diag = CycloneTransport(input_topic="/unused/accel")
    reset_writer = DataWriter(bridge.dp, Topic(bridge.dp, "rt/pilot/reset", m.Empty), qos=_qos(True, 10))
    try:
        if not bridge.wait_matched():
            print("it_jsbsim_reset: node did not match\n" + node.log_text(), file=sys.stderr)
            return 1
        t0 = time.monotonic()
        while time.monotonic() - t0 < 10 and not reset_writer.get_matched_subscriptions():
            time.sleep(0.05)
        sim = jb.Ah1s()
        first = jb.fly(sim, bridge, SEGMENT_S)
        # 2: announced reset.
        reset_writer.write(m.Empty())
        sim.reset()
        second = jb.fly(sim, bridge, SEGMENT_S)
        v = wait_diag(diag, lambda v: v.get("reset_requests") == "1" and
                      int(v.get("samples_accepted", 0)) >= len(first) + len(second))
        check(v.get("reset_requests") == "1", f"announced reset counted (reset_requests {v.get('reset_requests')})",
              failures)
        check(v.get("late") == "0", f"no rejected-sample storm after it (late {v.get('late')})", failures)
        check(len(second) == len(first), f"every frame after the reset answered ({len(second)})", failures)
        check([r[1] for r in second] == [r[1] for r in first] and [r[2] for r in second] == [r[2] for r in first],
              "the 5 s after the reset repeat the first 5 s bit for bit (simulator, model state, trim)",
              failures)
        check(second[0][0] < first[-1][0], f"the stamps went back ({first[-1][0] / 1e9:.3f} s -> "
              f"{second[0][0] / 1e9:.3f} s)", failures)
        # 3: unannounced reset: the node re-arms by itself; the bridge flies on with zero
        # deflection for the frames the node rejects.
        sim.reset()
        bridge.timeout_ns = int(0.5e9)
        answered = unanswered = 0
        t_engage = sim.fdm.get_sim_time()
        for _ in range(round(SEGMENT_S / sim.dt)):
            out = bridge.exchange(sim.stamp_ns(), sim.station())
            if out is None:
                unanswered += 1
                deflection = [0.0, 0.0, 0.0]
            else:
                answered += 1
                deflection = list(out[:3])
                bridge.timeout_ns = int(5e9)
            sim.step(jb.controls(sim, sim.fdm.get_sim_time() - t_engage, deflection))
        v = wait_diag(diag, lambda v: v.get("time_resets") == "1")
        check(unanswered == 2 and answered == len(first) - 2,
              f"unannounced reset: {unanswered} frames unanswered, {answered} answered", failures)
        check(v.get("time_resets") == "1" and v.get("late") == "2",
              f"re-armed by itself (time_resets {v.get('time_resets')}, late {v.get('late')})", failures)
    finally:
        diag.close()
        code = node.stop()
    check(code == 0, f"clean exit on SIGINT (code {code})", failures)
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
