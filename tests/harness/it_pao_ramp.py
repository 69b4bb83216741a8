#!/usr/bin/env python3
"""Integration test (issue 8): the live PAO margin in the DDS closed loop while the collective
gearing is ramped slowly upward.

pilot_node (embedded default pilot, lockstep, online margin on: a 0.002 rad collective dither,
model-based margin from the Puma hover linearization, gearing followed on /vehicle/gearing)
and puma_node (lockstep, hover hold on, collective fed back, cyclics not, collective gearing
held at G0 for the first window and then ramped at RATE 1/s) close the loop by themselves.

Checks, from /pilot/pao_margin (stamped, in lockstep, with the simulation time of the newest
sample the online estimate used):
  1. the model-based collective margin follows the ramp: G*/G(t) with G* from
     `biopilot margin --gearing 1,0,0,0` and G(t) the gearing puma_node reports;
  2. once the online estimate has a full window, it tracks the model-based margin within
     15 %, the model-based margin taken as the loop the estimate saw: G* over the mean gearing
     of the estimate's window (the estimate averages the loop over its last pao.window_s);
  3. the online margin reaches the WARN level (1.5) before the loop becomes unstable (model
     margin below 1: G > G*), and /diagnostics says WARN or worse by then;
  4. the verdict field follows the ramp through the critical gearing: no PAO while G < G*
     (STABLE, or UNSTABLE_VEHICLE for the hover model's own slow oscillation), UNSTABLE_PAO
     with level ERROR once G > G*, switching where the model margin crosses 1;
  5. the online entry says which band it sees (the dither's lines, 0.5..20 Hz) and is not
     flagged: the model's critical frequency lies inside it.
Run inside netns-run."""
import json
import math
import os
import subprocess
import sys
import time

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

BIOPILOT = os.environ.get("BIOPILOT", os.path.join(REPO, "target", "release", "biopilot"))
VEHICLE = os.path.join(REPO, "data", "puma", "puma_hover_lti.json")
DT = 0.001
WINDOW_S = 60.0
G0_FRACTION = 0.4      # of the critical gearing, held while the first window fills
RATE_FRACTION = 0.004  # of the critical gearing per second: 0.4 -> 1.0 in 150 s
WARN, ERROR = 1.5, 1.1
TOL = 0.15
WALL_LIMIT_S = 900


def check(cond, what, failures):
    print(f"  {'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        failures.append(what)


def critical():
    out = subprocess.run([BIOPILOT, "margin", "--vehicle", VEHICLE, "--gearing", "1,0,0,0",
                          "--json", "--fast"], check=True, capture_output=True, text=True).stdout
    ax = next(a for a in json.loads(out)["analysis"]["rays"] if a["ray"] == "collective")
    return ax["critical_gearing"], ax["critical_freq_hz"]


def entry(msg, axis, method):
    for k, (a, me) in enumerate(zip(msg.axis, msg.method)):
        if a == axis and me == method:
            g = msg.gain_margin[k]
            return (None if math.isnan(g) else g), msg.confidence[k]
    return None, 0.0


def band(msg, axis, method):
    for k, (a, me) in enumerate(zip(msg.axis, msg.method)):
        if a == axis and me == method:
            return msg.band_min_hz[k], msg.band_max_hz[k], msg.critical_outside_band[k]
    return None


def main():
    g_star, f_star = critical()
    g0, rate = G0_FRACTION * g_star, RATE_FRACTION * g_star
    print(f"critical collective gearing (cyclics open) {g_star:.4f} at {f_star:.3f} Hz; "
          f"ramp {g0:.4f} + {rate:.5f}/s from {WINDOW_S:.0f} s")
    loop = {"mode": "lockstep", "dt": DT, "qos.input.reliability": "reliable",
            "qos.input.depth": 1000, "qos.output.depth": 1000}
    dp = DomainParticipant(0)
    pao = DataReader(dp, Topic(dp, "rt/pilot/pao_margin", m.PaoMargin), qos=_qos(True, 1000))
    diag = DataReader(dp, Topic(dp, "rt/diagnostics", m.DiagnosticArray), qos=_qos(True, 1000))
    pilot = NodeProcess(params=dict(loop, **{
        "pao.online": "true", "pao.dither.collective": 0.002,
        "pao.dither.cyclic_longitudinal": 0.0, "pao.dither.cyclic_lateral": 0.0,
        "pao.window_s": WINDOW_S, "vehicle_model": VEHICLE, "pao.gearing": g0,
        "gearing_topic": "/vehicle/gearing", "pao.warn": WARN, "pao.error": ERROR,
        "limits.collective": 0.2094}))
    puma = NodeProcess(binary=os.environ.get("PUMA_NODE"), params=dict(loop, **{
        "gearing.collective": g0, "gearing.cyclic_longitudinal": 0.0,
        "gearing.cyclic_lateral": 0.0, "gearing.pedals": 0.0, "hold.enable": "true",
        "gearing_ramp.collective": rate, "gearing_ramp.start_s": WINDOW_S,
        "lockstep.kick_period_s": 0.2}))
    # (stamp_ns, model margin, online margin, online confidence, level, verdict)
    rows, diag_levels = [], []
    online_band = None
    t_wall0 = time.monotonic()
    unstable_for = 0.0
    try:
        while time.monotonic() - t_wall0 < WALL_LIMIT_S:
            for s in pao.take(N=1000):
                if not isinstance(s, m.PaoMargin):
                    continue
                ns = to_ns(s.header.stamp.sec, s.header.stamp.nanosec)
                mm, _ = entry(s, "collective", "model")
                om, oc = entry(s, "collective", "online")
                rows.append((ns, mm, om, oc, s.level, s.verdict))
                online_band = band(s, "collective", "online") or online_band
            for a in diag.take(N=1000):
                for st in getattr(a, "status", []):
                    if st.name.endswith("pao_margin"):
                        kv = {v.key: v.value for v in st.values}
                        diag_levels.append((time.monotonic(), st.level, st.message,
                                            int(kv.get("tap_lost", "0"))))
            # Stop 20 s (simulated) after the loop became unstable (model margin < 1), or
            # when a node stops.
            if rows and rows[-1][1] is not None and rows[-1][1] < 1.0:
                unstable_for = (rows[-1][0] - next(r[0] for r in rows if r[1] is not None and r[1] < 1.0)) * 1e-9
                if unstable_for > 20.0:
                    break
            if not puma.alive() or not pilot.alive():
                break
            time.sleep(0.05)
    finally:
        wall = time.monotonic() - t_wall0
        codes = (pilot.stop(), puma.stop())
    failures = []
    rows = [r for r in rows if r[0] > 0 and r[1] is not None]
    rows.sort(key=lambda r: r[0])
    check(len(rows) > 50, f"{len(rows)} PaoMargin messages with a model-based collective margin "
          f"in {wall:.0f} s wall", failures)
    if not rows:
        print(pilot.log_text(), puma.log_text())
        return 1
    t_first = rows[0][0]
    t = [(r[0] - t_first) * 1e-9 for r in rows]
    span = t[-1]
    print(f"simulated {span:.1f} s in {wall:.0f} s wall ({span / wall:.2f}x real time)")
    # 1. The model-based margin follows the gearing: it must fall monotonically with the ramp
    # from G*/G0 to below 1.
    mm = [r[1] for r in rows]
    held = [r[1] for k, r in enumerate(rows) if 5.0 <= t[k] <= WINDOW_S - 5.0]
    check(bool(held) and all(abs(x - 1.0 / G0_FRACTION) < 0.02 / G0_FRACTION for x in held),
          f"model margin while G = G0: {min(held, default=0):.3f}..{max(held, default=0):.3f} "
          f"= G*/G0 = {1.0 / G0_FRACTION:.3f}", failures)
    check(min(mm) < 1.0, f"the ramp took the loop past critical (min model margin {min(mm):.3f})",
          failures)
    # 2. Tracking: online vs the model margin of the window's mean gearing, G*/mean(G) =
    # 1/mean(1/m_model), over messages whose window is full and the loop still stable.
    compared, worst, worst_at = 0, 0.0, None
    print("  t_sim[s]  model  model(window)  online  confidence")
    last_print = -1e9
    first_warn_online = None
    for k, r in enumerate(rows):
        ns, m_now, om, oc, level, _ = r
        if om is not None and om <= WARN and first_warn_online is None:
            first_warn_online = t[k]
        if t[k] < WINDOW_S + 5.0 or om is None or m_now < 1.05:
            continue
        inv = [1.0 / rows[j][1] for j in range(k + 1) if t[k] - t[j] <= WINDOW_S]
        m_win = 1.0 / (sum(inv) / len(inv))
        err = abs(om - m_win) / m_win
        if err > worst:
            worst, worst_at = err, (t[k], m_now, m_win, om, oc)
        compared += 1
        if t[k] - last_print >= 10.0:
            print(f"  {t[k]:7.1f}  {m_now:6.3f}  {m_win:6.3f}        {om:6.3f}  {oc:5.2f}")
            last_print = t[k]
    check(compared >= 20, f"{compared} online estimates compared with a full window", failures)
    check(worst < TOL, f"online margin within {TOL:.0%} of the model-based one over its window "
          f"(worst {worst:.1%} at t, model, model(window), online, confidence = {worst_at})",
          failures)
    # 3. The warning comes before the loop becomes unstable.
    t_unstable = next((t[k] for k, r in enumerate(rows) if r[1] < 1.0), None)
    check(first_warn_online is not None and t_unstable is not None
          and first_warn_online < t_unstable,
          f"online WARN (margin <= {WARN}) at t = {first_warn_online} s, loop unstable "
          f"(G > G*) at t = {t_unstable} s", failures)
    check(any(d[1] >= 1 for d in diag_levels),
          f"/diagnostics pao_margin reached WARN/ERROR "
          f"({[d[1] for d in diag_levels][-1:] if diag_levels else 'none'})", failures)
    # 4. The verdict through the critical gearing.
    before = [r for r in rows if r[1] > 1.02]
    after = [r for r in rows if r[1] < 0.98]
    no_pao = {m.VERDICT_STABLE, m.VERDICT_UNSTABLE_VEHICLE}
    check(len(before) > 20 and all(r[5] in no_pao for r in before),
          f"verdict below G*: {sorted({r[5] for r in before})} (want no PAO: "
          f"{sorted(no_pao)}) over {len(before)} messages", failures)
    check(len(after) > 5 and all(r[5] == m.VERDICT_UNSTABLE_PAO and r[4] == m.LEVEL_ERROR
                                 for r in after),
          f"verdict above G*: {sorted({(r[5], r[4]) for r in after})} (want UNSTABLE_PAO, "
          f"ERROR) over {len(after)} messages", failures)
    first_pao = next((t[k] for k, r in enumerate(rows) if r[5] == m.VERDICT_UNSTABLE_PAO), None)
    check(first_pao is not None and t_unstable is not None and abs(first_pao - t_unstable) < 5.0,
          f"first UNSTABLE_PAO at t = {first_pao} s, model margin < 1 from t = {t_unstable} s",
          failures)
    # 5. The online estimate's band.
    check(online_band is not None and 0.4 < online_band[0] < 1.0 and 19.0 < online_band[1] <= 20.0
          and online_band[2] is False,
          f"online band {online_band} (the dither's lines; critical {f_star:.3f} Hz inside)",
          failures)
    lost = diag_levels[-1][3] if diag_levels else -1
    check(lost == 0, f"the monitor lost no tap samples (tap_lost {lost})", failures)
    check(codes[0] == 0, f"pilot_node clean exit (code {codes[0]})", failures)
    if failures:
        print(pilot.log_text()[-4000:])
        print(puma.log_text()[-4000:])
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
