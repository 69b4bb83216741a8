"""Unit tests of the harness without DDS: identification against closed-form
discrete FRFs, input reconstruction from input_stamp, and the Cyclone IDL
types field for field against the parsed .msg files."""
import cmath
import dataclasses
import math
import os
import sys
import typing

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)

from biopilot_harness import ident, signals  # noqa: E402
from biopilot_harness.records import Inceptors  # noqa: E402

DT = 0.001
# Second-order discrete test system in closed form:
# y[k] = C x[k], x[k+1] = A x[k] + B u[k]; G(z) = C (zI - A)^-1 B computed by hand below.
A = np.array([[1.9, -0.9025], [1.0, 0.0]])  # double pole at z = 0.95
B = np.array([[1.0], [0.0]])
C = np.array([[0.3, 0.2]])
D = np.array([[0.0]])


def g_closed(f):
    z = cmath.exp(1j * 2 * math.pi * f * DT)
    # (zI - A)^-1 B for companion form = [z, 1]^T / (z^2 - 1.9 z + 0.9025)
    return (0.3 * z + 0.2) / (z * z - 1.9 * z + 0.9025)


def run(u):
    return ident.simulate(A, B, C, D, u.reshape(-1, 1))[:, 0]


@pytest.mark.parametrize("kind", ["sine", "multisine", "sweep"])
def test_identification_is_exact_for_records_that_decay(kind):
    dur, tail = 2.0, 1.0
    if kind == "sine":
        f_u, freqs = signals.sine(3.0, 1.0, dur), [3.0]
    elif kind == "multisine":
        freqs = [1.0, 2.0, 5.0, 11.0]
        f_u = signals.multisine(freqs, 0.5, dur)
    else:
        freqs = [2.0, 4.0, 8.0]
        f_u = signals.swept_sine(1.0, 12.0, 1.0, dur)
    n = int((dur + tail) / DT)
    u = np.array([f_u(k * DT) for k in range(n)])
    y = run(u)
    g, _ = ident.frf(u, y, freqs, DT)
    for f, gi in zip(freqs, g):
        assert abs(gi - g_closed(f)) <= 1e-6 * abs(g_closed(f)), f


def test_discrete_frf_matches_closed_form():
    for f in [0.1, 1.0, 7.5, 100.0]:
        assert abs(ident.discrete_frf(A, B, C, D, [f], DT)[0] - g_closed(f)) < 1e-12 * abs(g_closed(f))


def test_simulate_matches_recursion():
    u = np.array([1.0, 0.0, -2.0, 0.5])
    y = run(u)
    x = np.zeros(2)
    for k in range(4):
        assert y[k] == pytest.approx(C[0] @ x)
        x = A @ x + B[:, 0] * u[k]


def test_align_reconstructs_held_and_superseded_inputs():
    sent = {100: 1.0, 200: 2.0, 300: 3.0}
    recs = [Inceptors(0, "m", 0.0, 0, 0, 0, 1),      # before any sample: ignored
            Inceptors(0, "m", 0.1, 0, 0, 100, 2),
            Inceptors(0, "m", 0.2, 0, 0, 100, 3),    # held
            Inceptors(0, "m", 0.3, 0, 0, 300, 4)]    # 200 superseded
    steps, u, ys, missing = ident.align(recs, sent)
    assert list(steps) == [2, 3, 4]
    assert list(u) == [1.0, 1.0, 3.0]
    assert list(ys["collective"]) == [0.1, 0.2, 0.3]
    assert missing == 0


def test_align_refuses_foreign_stamps_and_many_gaps():
    sent = {100: 1.0}
    with pytest.raises(ident.IdentError):
        ident.align([Inceptors(0, "m", 0, 0, 0, 100, 1), Inceptors(0, "m", 0, 0, 0, 999, 2)], sent)
    recs = [Inceptors(0, "m", 0, 0, 0, 100, k) for k in (1, 10, 20)]
    with pytest.raises(ident.IdentError):
        ident.align(recs, sent)


def test_schroeder_multisine_has_low_crest_factor():
    freqs = [0.5 * k for k in range(1, 21)]
    f = signals.multisine(freqs, 1.0, 4.0, ramp=0.0)
    x = np.array([f(k * 0.001) for k in range(2000)])
    crest = np.max(np.abs(x)) / np.sqrt(np.mean(x * x))
    assert crest < 2.0  # random phases give ~3-4; equal phases ~6.3


# --- message definitions -------------------------------------------------

def parse_msg(path):
    """Fields (type, name) of a .msg file; constants and comments skipped."""
    fields = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if not line or "=" in line:
                continue
            typ, name = line.split()[:2]
            fields.append((typ, name))
    return fields


def msg_path(pkg, name):
    if pkg == "biopilot_msgs":
        return os.path.join(REPO, "msg", "biopilot_msgs", "msg", name + ".msg")
    return os.path.join(REPO, "tests", "data", "ros_msgs", pkg, name + ".msg")


PRIMS = {"int32": "int32", "uint32": "uint32", "uint64": "uint64", "float64": "float64",
         "byte": "uint8", "uint8": "uint8", "string": "str", "bool": "bool"}


def test_pao_margin_constants_match_msg():
    pytest.importorskip("cyclonedds")
    from biopilot_harness import msgs_cyclone as m
    consts = {}
    with open(msg_path("biopilot_msgs", "PaoMargin")) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if "=" in line:
                lhs, rhs = line.split("=")
                consts[lhs.split()[1]] = int(rhs)
    assert consts == {k: getattr(m, k) for k in consts}
    assert len(consts) == 7


def test_cyclone_types_match_msg_files():
    pytest.importorskip("cyclonedds")
    from biopilot_harness import msgs_cyclone as m
    for cls in [m.Time, m.Clock, m.Header, m.Vector3, m.Accel, m.AccelStamped, m.InceptorDeflection,
                m.KeyValue, m.DiagnosticStatus, m.DiagnosticArray, m.PaoMargin,
                m.MultiArrayDimension, m.MultiArrayLayout, m.Float64MultiArray]:
        typename = cls.__idl_typename__ if hasattr(cls, "__idl_typename__") else cls.__idl__.typename
        pkg, _, _, tname = typename.split("::")
        assert tname.endswith("_")
        spec = parse_msg(msg_path(pkg, tname[:-1]))
        hints = typing.get_type_hints(cls, include_extras=True)
        fields = [f.name for f in dataclasses.fields(cls)]
        assert fields == [n for _, n in spec], cls
        for typ, name in spec:
            hint = hints[name]
            base = typ.rstrip("[]").split("/")[-1]
            text = repr(hint)
            if base in PRIMS:
                want = PRIMS[base]
                assert want in text or (want in ("str", "bool") and hint is eval(want)), \
                    (cls, name, text)
            else:
                assert base in text, (cls, name, text)
            assert typ.endswith("[]") == ("sequence" in text), (cls, name, text)
