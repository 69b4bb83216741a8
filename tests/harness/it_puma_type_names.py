#!/usr/bin/env python3
"""Integration test: the DDS endpoints puma_node announces carry rmw's type
names and the documented QoS (read from Cyclone's built-in discovery topics;
RustDDS would match by topic name alone, so data flowing is no proof).
Run inside netns-run."""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(HERE, "cyclonedds-loopback.xml")

import it_type_names  # noqa: E402
from biopilot_harness.node_proc import NodeProcess  # noqa: E402

it_type_names.EXPECT_PUB = {
    "rt/cockpit/accel": ("geometry_msgs::msg::dds_::AccelStamped_", "reliable"),
    "rt/diagnostics": ("diagnostic_msgs::msg::dds_::DiagnosticArray_", "reliable"),
    "rt/vehicle/gearing": ("std_msgs::msg::dds_::Float64MultiArray_", "reliable")}
it_type_names.EXPECT_SUB = {
    "rt/pilot/inceptors": ("biopilot_msgs::msg::dds_::InceptorDeflection_", "best_effort")}
it_type_names.NodeProcess = lambda: NodeProcess(binary=os.environ.get("PUMA_NODE"))

if __name__ == "__main__":
    sys.exit(it_type_names.main())
