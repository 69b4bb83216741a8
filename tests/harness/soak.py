#!/usr/bin/env python3
"""Soak test of pilot_node (issue 17): a simulator publishing /cockpit/accel at 1 kHz for a
long time, pilot_node in `lockstep` (one step per sample) or `wall` mode (1 kHz on the
monotonic clock), with the node's resident memory sampled and every sample accounted for.

Counted, without keeping the records (an hour is 3.6 million of them):
  sent        samples published;
  answered    outputs received (lockstep: one per sample, steps 1..N in order, each output
              carrying the stamp of its sample);
  lost        lockstep: sent - answered after the drain; wall: sent - samples_accepted
              (samples that never reached the model, lost in transport);
  nonfinite   outputs with a NaN or infinite field;
  rss_kb      the node's VmRSS every --rss-period s; growth = last - value at the end of the
              warm-up (--warmup s).
The node's /diagnostics counters (input_gaps, input_dropped, overruns, ...) are reported too.
Prints one JSON object; exits non-zero when lockstep lost a sample, any output was not
finite, a step was out of order, or the RSS grew by more than --max-rss-growth-kb after the
warm-up. Run inside netns-run; tests/harness/soak.sh runs both modes side by side."""
import argparse
import json
import math
import os
import signal
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(HERE, "cyclonedds-loopback.xml"))

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.records import split_ns, to_ns  # noqa: E402


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


class Counter:
    def __init__(self):
        self.answered = 0
        self.nonfinite = 0
        self.out_of_order = 0
        self.last_step = 0
        self.stamp_mismatch = 0
        self.diag = {}
        self.lock = threading.Lock()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mode", choices=["lockstep", "wall"], required=True)
    ap.add_argument("--duration", type=float, default=60.0, help="seconds of publishing")
    ap.add_argument("--rate", type=float, default=1000.0, help="samples per second")
    ap.add_argument("--domain", type=int, default=0, help="ROS_DOMAIN_ID of this soak")
    ap.add_argument("--rss-period", type=float, default=10.0)
    ap.add_argument("--warmup", type=float, default=None, help="s before the RSS baseline (default 10 %% of the run, 5..120 s)")
    ap.add_argument("--max-rss-growth-kb", type=float, default=1024.0)
    ap.add_argument("--node-arg", action="append", default=[], help="extra -p NAME:=VALUE for the node")
    args = ap.parse_args()
    warmup = args.warmup if args.warmup is not None else min(120.0, max(5.0, 0.1 * args.duration))

    params = {"mode": args.mode, "diagnostics_period_s": 1.0}
    if args.mode == "lockstep":
        params["dt"] = 1.0 / args.rate
    for kv in args.node_arg:
        k, v = kv.split(":=", 1)
        params[k] = v
    node = NodeProcess(params=params, env={"ROS_DOMAIN_ID": str(args.domain)})

    dp = DomainParticipant(args.domain)
    xcdr1 = Policy.DataRepresentation(use_cdrv0_representation=True)
    # Lockstep: reliable (the node's lockstep default); wall: best effort (its wall default).
    wrel = (Policy.Reliability.Reliable(duration(milliseconds=100)) if args.mode == "lockstep"
            else Policy.Reliability.BestEffort)
    writer = DataWriter(dp, Topic(dp, "rt/cockpit/accel", m.AccelStamped),
                        qos=Qos(wrel, Policy.Durability.Volatile, Policy.History.KeepLast(1000), xcdr1))
    rq = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.Volatile,
             Policy.History.KeepLast(10000), xcdr1)
    out_reader = DataReader(dp, Topic(dp, "rt/pilot/inceptors", m.InceptorDeflection), qos=rq)
    diag_reader = DataReader(dp, Topic(dp, "rt/diagnostics", m.DiagnosticArray), qos=rq)
    c = Counter()
    stop = threading.Event()
    stamps0 = {}

    def read():
        while not stop.is_set():
            got = False
            for s in out_reader.take(N=2000):
                if not isinstance(s, m.InceptorDeflection):
                    continue
                got = True
                v = (s.collective, s.cyclic_longitudinal, s.cyclic_lateral)
                with c.lock:
                    c.answered += 1
                    if not all(math.isfinite(x) for x in v):
                        c.nonfinite += 1
                    if args.mode == "lockstep":
                        step = int(s.step)
                        if step != c.last_step + 1:
                            c.out_of_order += 1
                        c.last_step = step
                        want = stamps0["base"] + (step - 1) * stamps0["dt_ns"]
                        if to_ns(s.input_stamp.sec, s.input_stamp.nanosec) != want:
                            c.stamp_mismatch += 1
            for d in diag_reader.take(N=100):
                if isinstance(d, m.DiagnosticArray):
                    for st in d.status:
                        if st.name.startswith("pilot_node"):
                            with c.lock:
                                c.diag = {kv.key: kv.value for kv in st.values}
                                c.diag["_level"] = int(st.level)
                                c.diag["_message"] = st.message
                    got = True
            if not got:
                time.sleep(0.002)

    failures = []
    rss = []
    t_start = None
    sent = 0
    try:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and not (writer.get_matched_subscriptions()
                                                   and out_reader.get_matched_publications()):
            time.sleep(0.05)
        if not writer.get_matched_subscriptions():
            print(json.dumps({"mode": args.mode, "error": "no match with the node", "log": node.log_text()}))
            return 1
        time.sleep(0.5)
        reader_thread = threading.Thread(target=read, daemon=True)
        reader_thread.start()
        dt_ns = int(round(1e9 / args.rate))
        base = time.time_ns()
        stamps0.update(base=base, dt_ns=dt_ns)
        period = 1.0 / args.rate
        t_start = time.monotonic()
        next_rss = t_start
        next_t = t_start
        n_total = int(args.duration * args.rate)
        msg = m.AccelStamped(header=m.Header(stamp=m.Time(), frame_id="soak"),
                             accel=m.Accel(linear=m.Vector3(), angular=m.Vector3()))
        for k in range(n_total):
            now = time.monotonic()
            if now >= next_rss:
                rss.append((round(now - t_start, 1), rss_kb(node.proc.pid)))
                next_rss += args.rss_period
            sec, nsec = split_ns(base + k * dt_ns)
            msg.header.stamp = m.Time(sec=sec, nanosec=nsec)
            tk = k * period
            # Seat vibration: 3 Hz and 11 Hz heave, a little pitch.
            msg.accel.linear = m.Vector3(0.0, 0.0, 2.0 * math.sin(2 * math.pi * 3.0 * tk)
                                         + 0.7 * math.sin(2 * math.pi * 11.0 * tk))
            msg.accel.angular = m.Vector3(0.0, 0.3 * math.sin(2 * math.pi * 1.7 * tk), 0.0)
            while True:
                try:
                    writer.write(msg)
                    break
                except Exception:  # reliable window full for 100 ms: the node is behind; retry
                    if not node.alive():
                        raise
            sent += 1
            next_t += period
            delay = next_t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -0.5:
                next_t = time.monotonic()  # far behind (loaded machine): do not burst
        # Drain: lockstep answers arrive shortly after the last sample.
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            with c.lock:
                done = c.answered >= sent if args.mode == "lockstep" else True
            if done:
                break
            time.sleep(0.1)
        time.sleep(2.5)  # two diagnostics periods
        rss.append((round(time.monotonic() - t_start, 1), rss_kb(node.proc.pid)))
    finally:
        stop.set()
        code = node.stop(signal.SIGTERM, timeout=20)
    elapsed = time.monotonic() - t_start if t_start else 0.0
    with c.lock:
        d = dict(c.diag)
        answered, nonfinite = c.answered, c.nonfinite
        out_of_order, mismatch = c.out_of_order, c.stamp_mismatch
    accepted = int(d.get("samples_accepted", "0"))
    lost = sent - answered if args.mode == "lockstep" else sent - accepted
    base_rss = next((r for (t, r) in rss if t >= warmup and r), None)
    last_rss = rss[-1][1] if rss else None
    growth = (last_rss - base_rss) if (base_rss and last_rss) else None
    result = {
        "mode": args.mode,
        "duration_s": round(elapsed, 1),
        "rate_hz": args.rate,
        "sent": sent,
        "answered": answered,
        "lost": lost,
        "nonfinite_outputs": nonfinite,
        "steps_out_of_order": out_of_order,
        "stamp_mismatch": mismatch,
        "rss_kb_first": rss[0][1] if rss else None,
        "rss_kb_after_warmup": base_rss,
        "rss_kb_last": last_rss,
        "rss_growth_kb_after_warmup": growth,
        "warmup_s": warmup,
        "rss_samples": rss,
        "diagnostics": {k: d.get(k) for k in [
            "steps", "samples_accepted", "input_gaps", "input_dropped", "late", "future", "duplicate",
            "superseded", "overruns", "output_dropped", "publish_errors", "output_nonfinite",
            "time_resets", "step_time_us_p50", "step_time_us_p99", "sample_to_publish_us_p50",
            "sample_to_publish_us_p99", "lateness_us_p99"]},
        "exit_code": code,
        "node_summary": next((line for line in node.log_text().splitlines() if ", stopped." in line), None),
    }
    if args.mode == "lockstep":
        if lost != 0:
            failures.append(f"lockstep lost {lost} samples")
        if out_of_order or mismatch:
            failures.append(f"steps out of order {out_of_order}, stamp mismatches {mismatch}")
        if d.get("input_gaps") not in ("0", None):
            failures.append(f"input_gaps {d.get('input_gaps')}")
    if nonfinite or d.get("output_nonfinite") not in ("0", None):
        failures.append(f"non-finite outputs {nonfinite} / {d.get('output_nonfinite')}")
    if growth is None or growth > args.max_rss_growth_kb:
        failures.append(f"RSS growth after warm-up {growth} kB (bound {args.max_rss_growth_kb})")
    if code != 0:
        failures.append(f"exit code {code}")
    result["failures"] = failures
    print(json.dumps(result))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
