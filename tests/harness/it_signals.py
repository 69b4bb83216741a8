#!/usr/bin/env python3
"""Integration test (issue 17, reproducers 6 and 7): signals and security.

Signals: SIGHUP and SIGQUIT stop pilot_node and puma_node like SIGTERM (summary line with
the totals, exit code 0); they used to kill them without the totals. puma_node given
SIGTERM during its trim (80 kt: several seconds) stops at once with exit code 0; it used to
die by the signal. Security: with ROS_SECURITY_ENABLE=true and ROS_SECURITY_STRATEGY=Enforce
both nodes refuse to start (exit code non-zero, the message names the keystore); they used
to start unsecured. Permissive security starts with a warning. Run inside netns-run."""
import os
import signal
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

from biopilot_harness.node_proc import NodeProcess  # noqa: E402

REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
PUMA = os.environ.get("PUMA_NODE", os.path.join(REPO, "target", "release", "puma_node"))

failures = []


def check(cond, what):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def stop_with(binary, sig, label):
    node = NodeProcess(binary=binary)
    up = node.wait_log("running (Ctrl-C to stop)", 30)
    check(up, f"{label} running")
    time.sleep(0.5)
    t0 = time.monotonic()
    code = node.stop(sig, timeout=10)
    took = time.monotonic() - t0
    name = signal.Signals(sig).name
    log = node.log_text()
    check(code == 0, f"{label}: {name} gives exit code 0 (got {code}, {took:.2f} s)")
    check(f"{name}, stopped" in log and "steps " in log, f"{label}: {name} printed the summary with the totals")
    check("panicked" not in log, f"{label}: no panic")


def main():
    pilot = None  # NodeProcess default binary ($PILOT_NODE)
    for sig in (signal.SIGHUP, signal.SIGQUIT):
        stop_with(pilot, sig, "pilot_node")
        stop_with(PUMA, sig, "puma_node")

    # SIGTERM during the trim (80 kt takes several seconds to trim).
    node = NodeProcess(binary=PUMA, params={"speed_kt": 80})
    time.sleep(1.0)
    check(node.alive() and "running" not in node.log_text(), "puma_node is still trimming after 1 s")
    t0 = time.monotonic()
    code = node.stop(signal.SIGTERM, timeout=10)
    took = time.monotonic() - t0
    check(code == 0 and took < 2.0, f"puma_node: SIGTERM during the trim stops it (code {code}, {took:.2f} s)")
    check("SIGTERM during start-up" in node.log_text(), "puma_node said it stopped during start-up")

    # Security fails closed.
    keystore = "/nonexistent/biopilot-keystore"
    for binary, label in [(pilot, "pilot_node"), (PUMA, "puma_node")]:
        for env, want in [
            ({"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": "Enforce",
              "ROS_SECURITY_KEYSTORE": keystore}, keystore),
            ({"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": "Enforce",
              "ROS_SECURITY_KEYSTORE": ""}, "ROS_SECURITY_KEYSTORE is not set"),
        ]:
            node = NodeProcess(binary=binary, env=env)
            try:
                code = node.proc.wait(timeout=15)
            except Exception:
                code = None
            log = node.log_text()
            check(code not in (0, None), f"{label}: Enforce without a usable keystore refuses to start (code {code})")
            check(want in log and "running" not in log, f"{label}: the refusal names the keystore ({want!r})")
            if node.alive():
                node.stop()
        node = NodeProcess(binary=binary, env={"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_KEYSTORE": keystore})
        up = node.wait_log("running (Ctrl-C to stop)", 30)
        check(up and "UNSECURED" in node.log_text(), f"{label}: permissive security starts with a warning")
        node.stop()
    print("PASS" if not failures else f"FAIL: {len(failures)} checks failed")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
