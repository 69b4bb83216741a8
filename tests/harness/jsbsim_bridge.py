#!/usr/bin/env python3
"""JSBSim bridge: the AH-1S Cobra of the `jsbsim` PyPI wheel flying in lockstep with
pilot_node over DDS (issue 18; the recipe is docs/simulators.md).

Each simulator frame k, at simulation time t_k:
  1. read what JSBSim computes at the pilot station, in its own convention: the total
     specific force `accelerations/a-pilot-{x,y,z}-ft_sec2` (what a seat accelerometer
     reads: gravity and trim included, body axes x forward, y right, z down, ft/s^2) and
     the body angular acceleration `accelerations/{p,q,r}dot-rad_sec2` (same axes, rad/s^2);
  2. publish them unchanged as geometry_msgs/AccelStamped stamped t_k on <ns>/cockpit/accel.
     pilot_node's input adapter (NODE_PARAMS: input.frame frd, input.linear.units
     imperial, input.*.kind total, trim captured at engage) turns them into the REP 103 SI
     specific-force perturbation the pilot model takes;
  3. wait for the node's biopilot_msgs/InceptorDeflection whose input_stamp is t_k;
  4. set JSBSim's pilot controls to trim + excitation + gearing x deflection, and advance
     one frame.

Run by hand (a pilot_node must be running with NODE_PARAMS, see --print-node-command):
  .venv/bin/python tests/harness/jsbsim_bridge.py --duration 20 --csv /tmp/ah1s.csv
"""
import argparse
import csv
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from biopilot_harness import msgs_cyclone as m  # noqa: E402
from biopilot_harness.records import split_ns, to_ns  # noqa: E402

DT = 0.005  # s: JSBSim frame = pilot_node lockstep step (200 Hz)

# pilot_node's side of the contract: lockstep at the simulator's frame, JSBSim's native
# frame and units in, trim (1 g and the steady manoeuvre) captured from the engage sample.
NODE_PARAMS = {
    "mode": "lockstep", "dt": DT,
    "input.frame": "frd", "input.linear.units": "imperial", "input.angular.units": "si",
    "input.linear.kind": "total", "input.angular.kind": "total",
    "input.trim.method": "capture", "input.trim.capture_s": 0.0,
    "qos.input.reliability": "reliable", "qos.input.depth": 1000, "qos.output.depth": 1000,
}

# JSBSim pilot-station properties, in AccelStamped channel order.
STATION = ("accelerations/a-pilot-x-ft_sec2", "accelerations/a-pilot-y-ft_sec2",
           "accelerations/a-pilot-z-ft_sec2", "accelerations/pdot-rad_sec2",
           "accelerations/qdot-rad_sec2", "accelerations/rdot-rad_sec2")
# JSBSim pilot controls fed by the node's [collective, cyclic_longitudinal, cyclic_lateral]:
# collective up, stick forward, stick right are positive in both conventions.
CONTROLS = ("fcs/collective-cmd-norm", "fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm")
# Gearing, normalized control per rad of lever/stick rotation. ASSUMED: the AH-1S model
# gives no inceptor travel, so full travel is taken as 0.35 rad (20 deg) each way for the
# cyclic and over the whole collective range: 1/0.35 norm per rad.
GEARING = (1 / 0.35, 1 / 0.35, 1 / 0.35)


class Ah1s:
    """The AH-1S in steady forward flight: JSBSim's steady-flight trim tables, the AFCS
    pitch/roll/yaw channels and the rotor-rpm governor on (as in the wheel's own
    ah1s_flight_test script), settled for `settle_s` before the pilot is engaged."""

    def __init__(self, dt=DT, speed_kt=60.0, agl_ft=500.0, settle_s=10.0):
        import jsbsim
        jsbsim.FGJSBBase().debug_lvl = 0  # no start-up banner on stdout
        self.dt, self.settle_s = dt, settle_s
        self.fdm = jsbsim.FGFDMExec(None)
        self.fdm.set_debug_level(0)
        if not self.fdm.load_model("ah1s"):
            raise RuntimeError("jsbsim: cannot load the ah1s model")
        self.fdm.set_dt(dt)
        for k, v in {"ic/h-agl-ft": agl_ft, "ic/vc-kts": speed_kt, "ic/gamma-deg": 0.0,
                     "ic/psi-true-deg": 0.0, "ic/phi-deg": 0.0, "ic/theta-deg": 0.0,
                     "ic/lat-geod-deg": 34.95, "ic/long-gc-deg": -117.87}.items():
            self.fdm[k] = v
        self.reset()

    def reset(self):
        """Back to the initial condition (JSBSim's own reset: time restarts at 0), then the
        same settling as at start. Returns the simulation time reached."""
        fdm = self.fdm
        if fdm.get_sim_time() > 0.0:
            fdm.reset_to_initial_conditions(0)  # time back to 0, every model re-initialized
        elif not fdm.run_ic():
            raise RuntimeError("jsbsim: run_ic failed")
        fdm["propulsion/set-running"] = -1
        fdm["fcs/automatic/steady-flight-data-enable"] = 1.0
        for ch in ("pitch", "roll", "yaw"):
            fdm[f"ap/afcs/{ch}-channel-active-norm"] = 1.0
        fdm["fcs/rpm-governor-active-norm"] = 1.0
        for c in CONTROLS:
            fdm[c] = 0.0
        for _ in range(round(self.settle_s / self.dt)):
            fdm.run()
        self.trim_controls = tuple(fdm[c] for c in CONTROLS)
        return fdm.get_sim_time()

    def stamp_ns(self):
        return round(self.fdm.get_sim_time() * 1e9)

    def station(self):
        """The pilot-station channels in JSBSim's convention (FRD; ft/s^2, rad/s^2)."""
        return [float(self.fdm[p]) for p in STATION]

    def step(self, controls):
        for c, v in zip(CONTROLS, controls):
            self.fdm[c] = v
        if not self.fdm.run():
            raise RuntimeError("jsbsim: run() failed")


def excitation(t):
    """The voluntary part of the controls, t s after engage: a collective chirp from 0.5 to
    8 Hz over 16 s (0.01 norm, from 1 s on), to put the biodynamic band into the seat, and
    a lateral cyclic doublet (0.03 norm, 2-3 s)."""
    e = [0.0, 0.0, 0.0]
    if 1.0 <= t < 17.0:
        tau = t - 1.0
        f0, f1, T = 0.5, 8.0, 16.0
        e[0] = 0.01 * math.sin(2 * math.pi * (f0 * tau + 0.5 * (f1 - f0) / T * tau * tau))
    if 2.0 <= t < 2.5:
        e[2] = 0.03
    elif 2.5 <= t < 3.0:
        e[2] = -0.03
    return e


def controls(sim, t, deflection, gearing=GEARING):
    ex = excitation(t)
    return [b + e + g * d for b, e, g, d in zip(sim.trim_controls, ex, gearing, deflection)]


class LockstepBridge:
    """The DDS side: AccelStamped out, InceptorDeflection back, one exchange per frame.
    Reliable both ways, so that no frame is lost (lockstep needs every sample)."""

    def __init__(self, namespace="", domain_id=0, timeout_s=5.0):
        from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        from biopilot_harness.transport_cyclone import _qos
        ns = namespace.rstrip("/")
        self.dp = DomainParticipant(domain_id)
        self.writer = DataWriter(self.dp, Topic(self.dp, f"rt{ns}/cockpit/accel", m.AccelStamped),
                                 qos=_qos(True, 1000))
        self.reader = DataReader(self.dp, Topic(self.dp, f"rt{ns}/pilot/inceptors",
                                                m.InceptorDeflection), qos=_qos(True, 1000))
        self.ws = WaitSet(self.dp)
        self.ws.attach(ReadCondition(self.reader, SampleState.Any | ViewState.Any | InstanceState.Any))
        self.timeout_ns = int(timeout_s * 1e9)
        self.stray = 0  # outputs for other stamps (none in a clean run)

    def matched(self):
        return (len(self.writer.get_matched_subscriptions()) > 0
                and len(self.reader.get_matched_publications()) > 0)

    def wait_matched(self, timeout_s=20.0):
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout_s:
            if self.matched():
                time.sleep(0.3)  # let the reliable handshakes finish
                return True
            time.sleep(0.05)
        return False

    def publish(self, stamp_ns, values, frame_id="ah1s_pilot_station"):
        sec, nsec = split_ns(stamp_ns)
        v = [float(x) for x in values]
        self.writer.write(m.AccelStamped(
            header=m.Header(stamp=m.Time(sec=sec, nanosec=nsec), frame_id=frame_id),
            accel=m.Accel(linear=m.Vector3(*v[:3]), angular=m.Vector3(*v[3:]))))

    def exchange(self, stamp_ns, values):
        """Publishes one sample and returns the node's output for it (collective,
        cyclic_longitudinal, cyclic_lateral, step), or None on timeout."""
        self.publish(stamp_ns, values)
        deadline = time.monotonic_ns() + self.timeout_ns
        while True:
            for s in self.reader.take(N=64):
                if not isinstance(s, m.InceptorDeflection):
                    continue
                if to_ns(s.input_stamp.sec, s.input_stamp.nanosec) == stamp_ns:
                    return s.collective, s.cyclic_longitudinal, s.cyclic_lateral, int(s.step)
                self.stray += 1
            left = deadline - time.monotonic_ns()
            if left <= 0:
                return None
            self.ws.wait(min(left, 50_000_000))


def fly(sim, bridge, duration_s, gearing=GEARING, on_frame=None):
    """Flies `duration_s` in lockstep from the current state; returns one row per frame:
    (stamp_ns, station[6], deflection[3], step, controls[3]). `on_frame(k, sim)` may act
    between frames (a reset) and returns True when it did."""
    rows = []
    engaged_at = sim.fdm.get_sim_time()
    for k in range(round(duration_s / sim.dt)):
        if on_frame is not None and on_frame(k, sim):
            engaged_at = sim.fdm.get_sim_time()
        stamp = sim.stamp_ns()
        station = sim.station()
        out = bridge.exchange(stamp, station)
        if out is None:
            raise TimeoutError(f"no pilot_node output for the sample stamped {stamp} ns (frame {k})")
        deflection, step = list(out[:3]), out[3]
        u = controls(sim, sim.fdm.get_sim_time() - engaged_at, deflection, gearing)
        rows.append((stamp, station, deflection, step, u))
        sim.step(u)
    return rows


def fly_open_loop(duration_s, settle_s=10.0):
    """The same flight without the pilot (zero deflection), no DDS: the reference that shows
    the node's deflections reach the simulator."""
    sim = Ah1s(settle_s=settle_s)
    out = []
    t0 = sim.fdm.get_sim_time()
    for _ in range(round(duration_s / sim.dt)):
        out.append(sim.station())
        sim.step(controls(sim, sim.fdm.get_sim_time() - t0, [0.0, 0.0, 0.0]))
    return out


def node_command(binary="pilot_node", namespace=""):
    argv = [binary, "--ros-args"]
    for k, v in NODE_PARAMS.items():
        argv += ["-p", f"{k}:={v}"]
    if namespace:
        argv += ["-r", f"__ns:={namespace}"]
    return argv


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=20.0, help="seconds of simulated time after engage")
    ap.add_argument("--settle", type=float, default=10.0, help="seconds flown before the pilot is engaged")
    ap.add_argument("--namespace", default="", help="pilot_node's namespace (-r __ns:=...)")
    ap.add_argument("--gearing-scale", type=float, default=1.0, help="multiplies the assumed gearing")
    ap.add_argument("--csv", help="write the frames (stamp, JSBSim channels, deflections, controls)")
    ap.add_argument("--print-node-command", action="store_true", help="print the pilot_node command line and exit")
    a = ap.parse_args()
    if a.print_node_command:
        print(" ".join(node_command(namespace=a.namespace)))
        return 0
    sim = Ah1s(settle_s=a.settle)
    bridge = LockstepBridge(namespace=a.namespace)
    if not bridge.wait_matched():
        print("jsbsim_bridge: no pilot_node matched on " + (a.namespace or "/"), file=sys.stderr)
        return 1
    t0 = time.monotonic()
    rows = fly(sim, bridge, a.duration, tuple(g * a.gearing_scale for g in GEARING))
    wall = time.monotonic() - t0
    peak = [max(abs(r[2][i]) for r in rows) for i in range(3)]
    print(f"jsbsim_bridge: {len(rows)} frames ({a.duration} s simulated) in {wall:.2f} s wall; "
          f"peak deflection collective {peak[0]:.2e}, cyclic_longitudinal {peak[1]:.2e}, "
          f"cyclic_lateral {peak[2]:.2e} rad")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["stamp_ns"] + [p.split("/")[1] for p in STATION]
                       + ["collective_rad", "cyclic_longitudinal_rad", "cyclic_lateral_rad", "step"]
                       + [c.split("/")[1] for c in CONTROLS])
            for stamp, st, d, step, u in rows:
                w.writerow([stamp] + [repr(x) for x in st] + [repr(x) for x in d] + [step]
                           + [repr(x) for x in u])
    return 0


if __name__ == "__main__":
    sys.exit(main())
