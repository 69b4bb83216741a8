# biopilot (pilot_node, puma_node, the biopilot CLI) + the rclpy harness on ROS 2 Jazzy.
#
#   docker build -f docker/Dockerfile -t biopilot .          (from the repository root)
#   docker run --rm -it --network host biopilot pilot_node    (the node, embedded model)
#   docker run --rm -it --network host biopilot puma_node     (the Puma companion node)
#   docker run --rm -it --network host biopilot \
#       python3 /opt/biopilot/harness/vibration_harness_rclpy.py --signal sine --freq 3 \
#       --model /tmp/pilot-discrete.json
#
# Stage 1 builds the Rust binaries; stage 2 is a ROS 2 image with rclpy,
# rmw_cyclonedds_cpp and biopilot_msgs built with colcon.

# ---- build stage -------------------------------------------------------------
FROM rust:1-bookworm AS build
# plotters (the CLI's SVG/PNG plots) links fontconfig and freetype.
RUN apt-get update \
 && apt-get install -y --no-install-recommends pkg-config libfontconfig1-dev libfreetype-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
COPY benches ./benches
COPY models ./models
# Compiled in (include_str!) and, for the arms and cockpit, read at run time from /src/data.
COPY data ./data
RUN cargo build --release --locked --bin pilot_node --bin puma_node --bin biopilot

# ---- runtime stage -----------------------------------------------------------
FROM ros:jazzy-ros-base AS runtime
SHELL ["/bin/bash", "-c"]
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      ros-jazzy-rmw-cyclonedds-cpp ros-jazzy-diagnostic-msgs ros-jazzy-geometry-msgs \
      python3-numpy python3-colcon-common-extensions libfontconfig1 fonts-dejavu-core \
 && rm -rf /var/lib/apt/lists/*
# biopilot_msgs, so that rclpy (and ros2 topic echo) know InceptorDeflection.
COPY msg/biopilot_msgs /ws/src/biopilot_msgs
RUN source /opt/ros/jazzy/setup.bash && cd /ws && colcon build --packages-select biopilot_msgs
COPY --from=build /src/target/release/pilot_node /src/target/release/puma_node \
     /src/target/release/biopilot /usr/local/bin/
# The arms and cockpit data are read at run time from the build's manifest directory.
COPY data /src/data
COPY tests/harness /opt/biopilot/harness
COPY launch-configs /opt/biopilot/launch-configs
COPY models /opt/biopilot/models
ENV RMW_IMPLEMENTATION=rmw_cyclonedds_cpp \
    BIOPILOT=/usr/local/bin/biopilot
RUN printf '#!/bin/bash\nsource /opt/ros/jazzy/setup.bash\nsource /ws/install/setup.bash\nexec "$@"\n' \
      > /usr/local/bin/biopilot-entrypoint && chmod +x /usr/local/bin/biopilot-entrypoint
ENTRYPOINT ["/usr/local/bin/biopilot-entrypoint"]
CMD ["pilot_node"]
