#!/usr/bin/env python3
"""Integration test (issue 17, reproducer 3): crash recovery with a KeepAll reliable writer.

A simulator publishes /cockpit/accel at 1 kHz with a Cyclone KeepAll reliable writer and
pilot_node reads it reliably. `kill -9` of the node used to leave its reader matched for
the ~50 s DDS lease that RustDDS 0.15.1 announces (not configurable): the writer's history
filled with samples the dead reader never acknowledged and the writer stalled.

pilot_node now announces its participant's death (ros::crash_notice): its guardian process
sends the SPDP dispose when the node dies, and a restarted node sends it for its previous
participant if the guardian died too. The node runs in lockstep, so that every sample it takes is answered. Checks, each after
`kill -9`:
  1. node killed, guardian alive, node restarted: the writer flows again and the new node
     publishes outputs for samples written after its start, within 3 s of the restart;
  2. node *and* guardian killed, node restarted: the same, through the restart notice;
  3. node killed, not restarted: the writer does not stall (it keeps writing within 3 s).
With --control, first the same with -p dds.crash_notice:=false, to show the stall it fixes
(takes ~60 s; not part of CI). Run inside netns-run."""
import argparse
import os
import signal
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.records import split_ns, to_ns  # noqa: E402

GUARDIAN_FLAG = "--biopilot-crash-notice-guardian"
FLOW_BOUND_S = 3.0


class Simulator:
    """1 kHz KeepAll reliable writer of /cockpit/accel, and a reader of /pilot/inceptors."""

    def __init__(self):
        self.dp = DomainParticipant(0)
        xcdr1 = Policy.DataRepresentation(use_cdrv0_representation=True)
        wq = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.Volatile,
                 Policy.History.KeepAll, xcdr1)
        rq = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.Volatile,
                 Policy.History.KeepLast(10000), xcdr1)
        self.writer = DataWriter(self.dp, Topic(self.dp, "rt/cockpit/accel", m.AccelStamped), qos=wq)
        self.reader = DataReader(self.dp, Topic(self.dp, "rt/pilot/inceptors", m.InceptorDeflection), qos=rq)
        self.lock = threading.Lock()
        self.written = []   # (monotonic time, stamp) of each completed write
        self.outputs = []   # (monotonic time, input stamp) of each output received
        self.stop = False
        self.threads = [threading.Thread(target=self._write, daemon=True),
                        threading.Thread(target=self._read, daemon=True)]
        for t in self.threads:
            t.start()

    def _write(self):
        k = 0
        base = time.time_ns()
        next_t = time.monotonic()
        while not self.stop:
            stamp = base + k * 1_000_000
            sec, nsec = split_ns(stamp)
            msg = m.AccelStamped(header=m.Header(stamp=m.Time(sec=sec, nanosec=nsec), frame_id="sim"),
                                 accel=m.Accel(linear=m.Vector3(0.0, 0.0, 0.1), angular=m.Vector3()))
            try:
                self.writer.write(msg)
                with self.lock:
                    self.written.append((time.monotonic(), stamp))
                k += 1
            except Exception:  # blocked past max_blocking_time: the history is full
                pass
            next_t += 0.001
            delay = next_t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_t = time.monotonic()

    def _read(self):
        while not self.stop:
            got = False
            for s in self.reader.take(N=1000):
                if isinstance(s, m.InceptorDeflection):
                    with self.lock:
                        self.outputs.append((time.monotonic(), to_ns(s.input_stamp.sec, s.input_stamp.nanosec)))
                    got = True
            if not got:
                time.sleep(0.001)

    def wrote_since(self, t):
        with self.lock:
            return [s for (w, s) in self.written if w >= t]

    def outputs_since(self, t):
        with self.lock:
            return [s for (w, s) in self.outputs if w >= t]

    def close(self):
        self.stop = True
        for t in self.threads:
            t.join(timeout=2)


def guardian_of(pid):
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
            with open(f"/proc/{d}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except OSError:
            continue
        if len(argv) > 1 and argv[1] == GUARDIAN_FLAG.encode() and ppid == pid:
            return int(d)
    return None


def running(pid):
    """True while `pid` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def start_node(extra=None):
    # Lockstep (reliable input by default): every accepted sample is answered by one output.
    params = {"mode": "lockstep", "qos.input.reliability": "reliable", "qos.input.depth": 100,
              "diagnostics_period_s": 0.5}
    params.update(extra or {})
    return NodeProcess(params=params)


SLOT_S = 0.25


def flow_start(sim, t0, horizon):
    """Waits `horizon` s after t0, then returns the time after t0 from which the simulator
    flowed without a break until the end: every 0.25 s slot has at least half of its 250
    writes done and answered by the node (outputs with those stamps; a stalled writer does
    none, the bound leaves room for a loaded machine). None if it never did."""
    time.sleep(max(0.0, t0 + horizon - time.monotonic()))
    with sim.lock:
        writes = [(w, st) for (w, st) in sim.written if w >= t0]
        answered = {st for (_, st) in sim.outputs}
    n = int(horizon / SLOT_S)
    done = [0] * n
    ok = [0] * n
    for w, st in writes:
        k = int((w - t0) / SLOT_S)
        if k < n:
            done[k] += 1
            ok[k] += st in answered
    need = 0.5 * SLOT_S * 1000
    if os.environ.get("IT_DEBUG"):
        print("   writes per slot:", done, "\n   answered:", ok)
    good = [done[k] >= need and ok[k] >= need for k in range(n - 1)]  # the last slot is partial
    start = None
    for k in range(len(good) - 1, -1, -1):
        if not good[k]:
            break
        start = k * SLOT_S
    return start


def writer_flows(sim, t0, horizon):
    """As flow_start for the writes alone (no node to answer)."""
    time.sleep(max(0.0, t0 + horizon - time.monotonic()))
    with sim.lock:
        writes = [w for (w, _) in sim.written if w >= t0]
    n = int(horizon / SLOT_S)
    done = [0] * n
    for w in writes:
        k = int((w - t0) / SLOT_S)
        if k < n:
            done[k] += 1
    if os.environ.get("IT_DEBUG"):
        print("   writes per slot:", done)
    good = [d >= 0.5 * SLOT_S * 1000 for d in done[:-1]]
    start = None
    for k in range(len(good) - 1, -1, -1):
        if not good[k]:
            break
        start = k * SLOT_S
    return start


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--control", action="store_true", help="also run with dds.crash_notice:=false")
    args = ap.parse_args()
    failures = []

    def check(cond, what):
        print(f"  {'ok  ' if cond else 'FAIL'} {what}")
        if not cond:
            failures.append(what)

    nodes = []
    sim = Simulator()
    try:
        node = start_node()
        nodes.append(node)
        up = flow_start(sim, time.monotonic(), 4.0)
        check(up is not None, f"node answers the simulator (from {up} s)")
        guardians = []
        guardian = guardian_of(node.proc.pid)
        check(guardian is not None, "the node started its crash-notice guardian")
        guardians.append(guardian)

        # 1. kill -9 the node (the guardian announces it), restart it.
        node.proc.kill()
        node.proc.wait()
        time.sleep(1.0)
        node = start_node()
        nodes.append(node)
        flow = flow_start(sim, time.monotonic(), 6.0)
        check(flow is not None and flow <= FLOW_BOUND_S,
              f"1. kill -9, restart: flowing again (writes done and answered) {flow} s after the "
              f"restart, without a break for the next 6 s (<= {FLOW_BOUND_S})")

        # 2. kill -9 the node and its guardian: the restarted node announces the old one.
        guardian = guardian_of(node.proc.pid)
        check(guardian is not None, "the restarted node has a guardian")
        if guardian:
            guardians.append(guardian)
            os.kill(guardian, signal.SIGKILL)
        node.proc.kill()
        node.proc.wait()
        time.sleep(1.0)
        node = start_node()
        nodes.append(node)
        flow = flow_start(sim, time.monotonic(), 6.0)
        check(flow is not None and flow <= FLOW_BOUND_S,
              f"2. kill -9 of node and guardian, restart: flowing again {flow} s after the restart "
              f"(<= {FLOW_BOUND_S})")
        check("announced the end of this node's previous participant" in node.log_text(),
              "the restarted node announced its previous participant")

        # 3. kill -9, no restart: the writer must not stall on the dead reader.
        guardians.append(guardian_of(node.proc.pid))
        node.proc.kill()
        node.proc.wait()
        flows = writer_flows(sim, time.monotonic(), 6.0)
        check(flows is not None and flows <= FLOW_BOUND_S,
              f"3. kill -9, no restart: the writer writes without a break from {flows} s after "
              f"the kill (<= {FLOW_BOUND_S})")
        time.sleep(0.5)  # let the guardians exit
        leftover = [g for g in guardians if g and running(g)]
        check(not leftover, f"no guardian left running ({leftover})")
    finally:
        sim.close()
        for n in nodes:
            if n.alive():
                n.stop()

    if args.control:
        # The same kill and restart without the notice, on a fresh simulator: the writer
        # stalls on the dead reader until its lease (50 s) ends.
        sim = Simulator()
        try:
            node = start_node({"dds.crash_notice": "false"})
            nodes.append(node)
            flow_start(sim, time.monotonic(), 3.0)
            node.proc.kill()
            node.proc.wait()
            time.sleep(1.0)
            node = start_node({"dds.crash_notice": "false"})
            nodes.append(node)
            flow = flow_start(sim, time.monotonic(), 70.0)
            print(f"  info control, dds.crash_notice:=false: flowing again {flow} s after the restart")
        finally:
            sim.close()
            for n in nodes:
                if n.alive():
                    n.stop()
    for n in nodes:
        if "panicked" in n.log_text():
            failures.append("panic")
            print("  FAIL panic in a node log:\n" + n.log_text())
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
