#!/usr/bin/env python3
"""Writes the seed corpus of the `cdr_input` fuzz target: streams of DDS payloads as the
nodes receive them, serialized by Cyclone DDS (XCDR1, what rmw_cyclonedds sends).
Layout (biopilot::untrusted::cdr_input): one byte picking the subscription
(0 accel, 1 inceptors, 2 gearing, 3 reset), then per payload a 2-byte little-endian
length and the payload (representation identifier, options, CDR).
Run: .venv/bin/python fuzz/make_cdr_seeds.py"""
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "harness"))
from biopilot_harness import msgs_cyclone as m  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import uint8  # noqa: E402
from dataclasses import dataclass  # noqa: E402


@dataclass
class Empty(IdlStruct, typename=m.dds_name("std_msgs", "Empty")):
    structure_needs_at_least_one_member: uint8 = 0


def stream(kind, msgs):
    out = bytes([kind])
    for msg in msgs:
        p = msg.serialize(use_version_2=False)
        out += struct.pack("<H", len(p)) + p
    return out


def accel(sec, nsec, az):
    return m.AccelStamped(header=m.Header(stamp=m.Time(sec=sec, nanosec=nsec), frame_id="cockpit"),
                          accel=m.Accel(linear=m.Vector3(0.0, 0.0, az), angular=m.Vector3(0.1, 0.0, 0.0)))


seeds = {
    # A steady 1 ms stream, a far-future sample, a backwards jump of three, a gap, NaN.
    "seed-accel": stream(0, [accel(1, k * 1_000_000, 0.5 * k) for k in range(4)]
                         + [accel(2**31 - 1, 0, 1.0), accel(1, 5_000_000, 1.0)]
                         + [accel(0, k * 1_000_000, 1.0) for k in range(3)]
                         + [accel(0, 9_000_000, float("nan"))]),
    "seed-inceptors": stream(1, [m.InceptorDeflection(header=m.Header(stamp=m.Time(sec=3, nanosec=k),
                                                                       frame_id="pilot"),
                                                      collective=0.01 * k, input_stamp=m.Time(sec=3), step=k)
                                 for k in range(3)]),
    "seed-gearing": stream(2, [m.Float64MultiArray(
        layout=m.MultiArrayLayout(dim=[m.MultiArrayDimension(
            label="collective,cyclic_longitudinal,cyclic_lateral,pedals", size=4, stride=4)]),
        data=[0.4, 1.0, 1.0, 1.0])]),
    "seed-reset": stream(3, [Empty(), Empty()]),
}
for name, data in seeds.items():
    with open(os.path.join(HERE, "corpus", "cdr_input", name), "wb") as f:
        f.write(data)
    print(name, len(data), "bytes")
