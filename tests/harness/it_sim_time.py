#!/usr/bin/env python3
"""Integration test (issue 18): use_sim_time. A Cyclone /clock publisher
(rosgraph_msgs/msg/Clock, as Gazebo or `ros2 bag play --clock` send it) drives ROS time;
pilot_node in wall mode with -p use_sim_time:=true stamps its outputs with it.
Checks: the node subscribes rt/clock with the type rosgraph_msgs::msg::dds_::Clock_ (read
from Cyclone's discovery data: ros2-client's own /clock reader has the wrong type); before
the first /clock every stamp is 0 (ROS time is 0 until a clock arrives, as in rclcpp);
afterwards every stamp is one of the published clock values, in order, and the stamps
follow the clock to its last value; a clock jump backwards (a simulator reset) is followed.
Run inside netns-run."""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsSubscription  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.cli import wait_matched  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.records import split_ns  # noqa: E402
from biopilot_harness.transport_cyclone import CycloneTransport, _qos  # noqa: E402

CLOCK_TYPE = "rosgraph_msgs::msg::dds_::Clock_"


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def main():
    failures = []
    node = NodeProcess(params={"use_sim_time": "true", "step_hz": 200.0})
    t = CycloneTransport()
    clock_writer = DataWriter(t.dp, Topic(t.dp, "rt/clock", m.Clock), qos=_qos(True, 10))
    subs = BuiltinDataReader(t.dp, BuiltinTopicDcpsSubscription)
    published = []

    def tick(ns):
        sec, nsec = split_ns(ns)
        clock_writer.write(m.Clock(clock=m.Time(sec=sec, nanosec=nsec)))
        published.append(ns)

    try:
        if not wait_matched(t, 15):
            print("it_sim_time: node did not start or match\n" + node.log_text(), file=sys.stderr)
            return 1
        clock_types = set()
        t0 = time.monotonic()
        while time.monotonic() - t0 < 10 and CLOCK_TYPE not in clock_types:
            clock_types |= {e.type_name for e in subs.take(N=200) if e.topic_name == "rt/clock"}
            time.sleep(0.05)
        check(CLOCK_TYPE in clock_types, f"node subscribes rt/clock as {CLOCK_TYPE} (seen {sorted(clock_types)})",
              failures)
        t0 = time.monotonic()
        while time.monotonic() - t0 < 10 and len(clock_writer.get_matched_subscriptions()) == 0:
            time.sleep(0.05)
        time.sleep(0.3)
        before, _, _ = t.snapshot()
        t.clear()
        # Simulated time at 1000 s, 10 ms per message at about 100 Hz, for 2 s; then a reset
        # back to 500 s and 1 s more.
        base = 1_000_000_000_000
        for k in range(200):
            tick(base + k * 10_000_000)
            time.sleep(0.01)
        forward, _, _ = t.snapshot()
        t.clear()
        reset = 500_000_000_000
        for k in range(100):
            tick(reset + k * 10_000_000)
            time.sleep(0.01)
        time.sleep(0.1)
        backward, _, _ = t.snapshot()
    finally:
        t.close()
        code = node.stop()
    check(len(before) > 50 and all(r.stamp_ns == 0 for r in before),
          f"before any /clock: {len(before)} outputs, all stamped 0", failures)
    pub = set(published)
    fwd = [r.stamp_ns for r in forward]
    valid = [s for s in fwd if s != 0]
    check(len(fwd) > 200 and all(s in pub for s in valid),
          f"clock running: {len(fwd)} outputs, every non-zero stamp a published /clock value", failures)
    check(len(valid) > 0.9 * len(fwd), f"the stamps follow /clock from its first message ({len(valid)} of {len(fwd)})",
          failures)
    check(all(a <= b for a, b in zip(valid, valid[1:])), "stamps never go back while the clock runs forward",
          failures)
    last = base + 199 * 10_000_000
    check(bool(valid) and valid[-1] >= last - 50_000_000,
          f"stamps reach the clock's last value ({(valid[-1] - base) / 1e9 if valid else None} s of 1.99 s)", failures)
    bwd = [r.stamp_ns for r in backward]
    tail = bwd[len(bwd) // 2:]
    check(bool(tail) and all(reset <= s < base for s in tail),
          f"after the clock jumped back to 500 s the stamps follow it ({len(bwd)} outputs)", failures)
    check(code == 0, f"clean exit on SIGINT (code {code})", failures)
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
