#!/usr/bin/env python3
"""Integration test: puma_node in wall mode at 1 kHz. A bad inceptor sequence
(NaN, +-inf, over max_input, stale, duplicate, a burst) leaves it alive with
every output finite, /diagnostics counts exactly what was rejected and warns
about the input timeout; SIGTERM stops it cleanly. Then a vehicle driven out
of its envelope (full lateral cyclic excitation) must stop publishing, report
ERROR with the reason, stay alive and exit cleanly. Run inside netns-run."""
import math
import os
import signal
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from biopilot_harness.cli import wait_matched  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402
from biopilot_harness.transport_puma import PumaTransport  # noqa: E402

BIN = os.environ.get("PUMA_NODE")


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def bad_input(failures):
    node = NodeProcess(binary=BIN, params={
        "qos.input.reliability": "reliable", "qos.input.depth": 1000, "max_input": 0.2,
        "input_timeout_s": 0.2, "diagnostics_period_s": 0.5})
    t = PumaTransport(reliable_input=True)
    try:
        if not wait_matched(t, 20):
            print("it_puma_bad_input: no match\n" + node.log_text(), file=sys.stderr)
            failures.append("match")
            return
        base = time.time_ns()
        ms = 1_000_000
        k, valid = 0, 0
        for _ in range(300):
            k += 1
            t.publish(base + k * ms, collective=0.002 * math.sin(2 * math.pi * 2 * k / 1000))
            valid += 1
            time.sleep(0.001)
        last_valid = base + k * ms
        bad = [dict(stamp_ns=base + (k + 1) * ms, collective=float("nan")),
               dict(stamp_ns=base + (k + 2) * ms, cyclic_longitudinal=float("inf")),
               dict(stamp_ns=base + (k + 3) * ms, cyclic_lateral=float("-inf")),
               dict(stamp_ns=base + (k + 4) * ms, collective=0.5),   # over max_input 0.2 rad
               dict(stamp_ns=base + 5 * ms, collective=0.001),       # stale
               dict(stamp_ns=last_valid, collective=0.001)]          # duplicate
        for b in bad:
            t.publish(**b)
            time.sleep(0.002)
        k += 4
        for _ in range(200):
            k += 1
            t.publish(base + k * ms, collective=0.001)
            valid += 1
        time.sleep(1.5)
        records, diags = t.snapshot()
        check(node.alive(), "node alive after the bad-input sequence", failures)
        check(len(records) > 1000, f"outputs received ({len(records)})", failures)
        check(all(all(math.isfinite(v) for v in r.values) for r in records), "every output finite", failures)
        last = diags[-1].values if diags else {}
        expect = {"invalid_nonfinite": 3, "invalid_over_limit": 1, "late": 1, "duplicate": 1,
                  "samples_accepted": valid, "input_dropped": 0, "decode_errors": 0, "vehicle": "ok"}
        for key, want in expect.items():
            got = last.get(key)
            check(got == str(want), f"/diagnostics {key} = {want} (got {got})", failures)
        warn = [d.message for d in diags if d.level == 1]
        check(any("rejected" in m for m in warn), "a WARN diagnostic reported the rejections", failures)
        check(any("timed out" in m for m in warn), "a WARN diagnostic reported the input timeout", failures)
        check(2 not in {d.level for d in diags}, "no ERROR level", failures)
        p99 = last.get("step_time_us_p99")
        print(f"  info: step time p50 {last.get('step_time_us_p50')} us, p99 {p99} us, "
              f"overruns {last.get('overruns')}")
    finally:
        t.close()
        code = node.stop(signal.SIGTERM)
    check(code == 0, f"clean exit on SIGTERM (code {code})", failures)
    log = node.log_text()
    check("SIGTERM, stopped" in log, "node reported the SIGTERM shutdown", failures)
    check("panicked" not in log, "no panic in the node log", failures)


def safe_stop(failures):
    node = NodeProcess(binary=BIN, params={
        "excitation.type": "step", "excitation.channel": "cyclic_lateral",
        "excitation.amplitude": 0.3, "excitation.start_s": 0.0, "excitation.duration_s": 0.0,
        "diagnostics_period_s": 0.5})
    t = PumaTransport()
    try:
        if not wait_matched(t, 20):
            print("it_puma_bad_input: no match (safe stop)\n" + node.log_text(), file=sys.stderr)
            failures.append("match")
            return
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not any(d.level == 2 for d in t.snapshot()[1]):
            time.sleep(0.1)
        n1 = len(t.snapshot()[0])
        time.sleep(1.0)
        records, diags = t.snapshot()
        errors = [d for d in diags if d.level == 2]
        check(bool(errors) and "envelope" in errors[0].message,
              f"ERROR diagnostic names the envelope ({errors[0].message if errors else None})", failures)
        check(bool(errors) and errors[-1].values.get("vehicle") == "stopped", "vehicle = stopped", failures)
        check(len(records) == n1, "no output after the stop", failures)
        check(all(all(math.isfinite(v) for v in r.values) for r in records), "every output finite", failures)
        check(node.alive(), "node alive after the stop", failures)
    finally:
        t.close()
        code = node.stop()
    check(code == 0, f"clean exit on SIGINT after the stop (code {code})", failures)


def main():
    failures = []
    bad_input(failures)
    safe_stop(failures)
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
