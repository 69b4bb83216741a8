#!/usr/bin/env python3
"""Integration test (issue 19): peers that cannot talk to the node are reported.

pilot_node subscribes /cockpit/accel reliably (`qos.input.reliability:=reliable`). A Cyclone
peer then creates (a) a best-effort publisher on /cockpit/accel (incompatible RELIABILITY),
(b) a publisher of another type on it, (c) a transient-local subscription to
/pilot/inceptors (incompatible DURABILITY). Each must produce a WARN naming the topic and
the policy within 2 s, on the console (rcl format) and on /rosout (rcl_interfaces/msg/Log).
A second node started with `--log-level error` prints no such WARN.
Run inside netns-run."""
import os
import sys
import time
from dataclasses import dataclass, field

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import float64, uint8, uint32  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402

LIMIT_S = 2.0
XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)
failures = []


def check(ok, what):
    print(f"  {'ok  ' if ok else 'FAIL'} {what}")
    if not ok:
        failures.append(what)


@dataclass
class Log(IdlStruct, typename="rcl_interfaces::msg::dds_::Log_"):
    stamp: m.Time = field(default_factory=m.Time)
    level: uint8 = 0
    name: str = ""
    msg: str = ""
    file: str = ""
    function: str = ""
    line: uint32 = 0


@dataclass
class Float64(IdlStruct, typename="std_msgs::msg::dds_::Float64_"):
    data: float64 = 0.0


def wait_for(node, rosout, needles, t0):
    """Seconds until a WARN line with every needle is on the console and on /rosout."""
    console = ros = None
    while time.monotonic() - t0 < LIMIT_S + 3:
        if console is None and any(
                "[WARN]" in line and all(n in line for n in needles) for line in node.log_text().splitlines()):
            console = time.monotonic() - t0
        for s in rosout.take(N=100):
            if isinstance(s, Log) and s.level == 30 and all(n in s.msg for n in needles):
                ros = ros if ros is not None else time.monotonic() - t0
        if console is not None and ros is not None:
            break
        time.sleep(0.05)
    return console, ros


def main():
    dp = DomainParticipant(0)
    rosout = DataReader(dp, Topic(dp, "rt/rosout", Log),
                        qos=Qos(Policy.Reliability.Reliable(duration(milliseconds=100)),
                                Policy.Durability.TransientLocal, Policy.History.KeepLast(1000), XCDR1))
    node = NodeProcess(params={"qos.input.reliability": "reliable"})
    keep = []
    try:
        # The node is up once its report is on /rosout.
        t0 = time.monotonic()
        up = False
        while time.monotonic() - t0 < 15 and not up:
            up = any(isinstance(s, Log) and "running" in s.msg for s in rosout.take(N=100))
            time.sleep(0.05)
        check(up, "the node's report arrives on /rosout")
        cases = [
            ("best-effort publisher", ["/cockpit/accel", "RELIABILITY", "offered best_effort, requested reliable"],
             lambda: DataWriter(dp, Topic(dp, "rt/cockpit/accel", m.AccelStamped),
                                qos=Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, XCDR1))),
            ("publisher of another type", ["/cockpit/accel", "type mismatch", "std_msgs::msg::dds_::Float64_"],
             lambda: DataWriter(dp, Topic(dp, "rt/cockpit/accel", Float64),
                                qos=Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), XCDR1))),
            ("transient-local subscription", ["/pilot/inceptors", "DURABILITY"],
             lambda: DataReader(dp, Topic(dp, "rt/pilot/inceptors", m.InceptorDeflection),
                                qos=Qos(Policy.Reliability.Reliable(duration(milliseconds=100)),
                                        Policy.Durability.TransientLocal, XCDR1))),
        ]
        for what, needles, make in cases:
            t0 = time.monotonic()
            keep.append(make())
            console, ros = wait_for(node, rosout, needles, t0)
            check(console is not None and console <= LIMIT_S,
                  f"{what}: console WARN naming {needles[0]} and {needles[1]} after "
                  f"{'%.2f s' % console if console is not None else 'never'}")
            check(ros is not None and ros <= LIMIT_S + 0.5,
                  f"{what}: the WARN on /rosout after {'%.2f s' % ros if ros is not None else 'never'}")
    finally:
        code = node.stop()
    check(code == 0, f"node exits 0 ({code})")
    # --log-level error: the same peer problem is not reported.
    quiet = NodeProcess(params={"qos.input.reliability": "reliable"}, extra=["--log-level", "error"])
    try:
        time.sleep(2.5)
    finally:
        quiet.stop()
    log = quiet.log_text()
    check("running" in log and "[WARN]" not in log, "--log-level error: no WARN printed")
    print(f"it_qos_warn: {'FAIL ' + ', '.join(failures) if failures else 'ok'}")
    if failures:
        print(node.log_text()[-3000:], file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
