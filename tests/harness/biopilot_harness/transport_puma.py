"""Cyclone DDS transport for puma_node tests: this side plays the pilot,
publishing biopilot_msgs/InceptorDeflection on /pilot/inceptors and reading
geometry_msgs/AccelStamped from /cockpit/accel (rt/ prefix, rmw type names,
XCDR1, as rclpy on rmw_cyclonedds)."""
import threading
import time
from dataclasses import dataclass

from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from . import msgs_cyclone as m
from .records import Diagnostic, split_ns, to_ns
from .transport_cyclone import _qos


@dataclass(frozen=True)
class SeatAccel:
    stamp_ns: int
    frame_id: str
    values: tuple  # accel_x, accel_y, accel_z, ang_accel_x, ang_accel_y, ang_accel_z


class PumaTransport:
    def __init__(self, input_topic="/pilot/inceptors", output_topic="/cockpit/accel",
                 diagnostics_topic="/diagnostics", reliable_input=False, domain_id=0):
        self.dp = DomainParticipant(domain_id)
        t_in = Topic(self.dp, "rt" + input_topic, m.InceptorDeflection)
        t_out = Topic(self.dp, "rt" + output_topic, m.AccelStamped)
        t_diag = Topic(self.dp, "rt" + diagnostics_topic, m.DiagnosticArray)
        self.writer = DataWriter(self.dp, t_in, qos=_qos(reliable_input, 10000))
        self.out_reader = DataReader(self.dp, t_out, qos=_qos(True, 10000))
        self.diag_reader = DataReader(self.dp, t_diag, qos=_qos(True, 100))
        self._lock = threading.Lock()
        self.accels = []
        self.diagnostics = []
        self._stop = False
        self._thread = threading.Thread(target=self._poll, daemon=True)
        self._thread.start()

    def _poll(self):
        while not self._stop:
            got = False
            for s in self.out_reader.take(N=1000):
                if not isinstance(s, m.AccelStamped):
                    continue
                a = s.accel
                rec = SeatAccel(to_ns(s.header.stamp.sec, s.header.stamp.nanosec), s.header.frame_id,
                                (a.linear.x, a.linear.y, a.linear.z, a.angular.x, a.angular.y, a.angular.z))
                with self._lock:
                    self.accels.append(rec)
                got = True
            for s in self.diag_reader.take(N=100):
                if not isinstance(s, m.DiagnosticArray):
                    continue
                for st in s.status:
                    d = Diagnostic(int(st.level), st.name, st.message, {kv.key: kv.value for kv in st.values})
                    with self._lock:
                        self.diagnostics.append(d)
                got = True
            if not got:
                time.sleep(0.0005)

    def publish(self, stamp_ns, collective=0.0, cyclic_longitudinal=0.0, cyclic_lateral=0.0, step=0):
        sec, nsec = split_ns(stamp_ns)
        msg = m.InceptorDeflection(
            header=m.Header(stamp=m.Time(sec=sec, nanosec=nsec), frame_id="pilot"),
            collective=float(collective), cyclic_longitudinal=float(cyclic_longitudinal),
            cyclic_lateral=float(cyclic_lateral), input_stamp=m.Time(sec=sec, nanosec=nsec), step=step)
        self.writer.write(msg)

    def matched(self) -> bool:
        try:
            return (len(self.writer.get_matched_subscriptions()) > 0
                    and len(self.out_reader.get_matched_publications()) > 0)
        except Exception:
            return bool(self.accels)

    def snapshot(self):
        with self._lock:
            return list(self.accels), list(self.diagnostics)

    def close(self):
        self._stop = True
        self._thread.join(timeout=2)
