# ROS 2 parameter file for pilot_node (rcl layout). Use with
#   pilot_node --ros-args --params-file launch-configs/pilot_node.params.yaml
# or through pilot_node.launch.py. Every parameter is listed in docs/pilot_node.md.
/**/pilot:                       # any namespace, node name "pilot"
  ros__parameters:
    model: ""                    # biopilot-lti/1 file; "" = embedded default (reduced full pilot)
    mode: wall                   # wall | lockstep
    step_hz: 1000.0              # wall mode
    dt: 0.001                    # lockstep mode, s
    input_timeout_s: 0.1
    input_decay_tau_s: 0.05
    max_input: 100.0             # m/s^2 and rad/s^2
    limits:
      collective: 0.35           # rad
      cyclic_longitudinal: 0.35
      cyclic_lateral: 0.35
    input_topic: cockpit/accel     # relative: resolved in the node namespace
    output_topic: pilot/inceptors
    diagnostics_topic: /diagnostics
    qos:
      input:
        reliability: auto        # auto (wall: best_effort, lockstep: reliable) | best_effort | reliable
        depth: 10
      output:
        reliability: reliable
        depth: 100
    diagnostics_period_s: 1.0
    use_sim_time: false
    input:                       # the input time line (docs: "Time jumps and resets")
      max_jump_s: 1.0            # a sample further ahead of the last accepted one is "future"
      rearm_samples: 3           # consistent samples on a new time line that re-arm the node
    dds:
      crash_notice: true         # announce this participant's death (kill -9) to peers at once
    reset_topic: ~/reset         # std_msgs/msg/Empty: reset the model and the input time line
    vehicle_model: ""            # vehicle linearization for the model-based PAO margin
    gearing_topic: ""            # e.g. vehicle/gearing (puma_node); "" = pao.gearing
    pao_topic: pilot/pao_margin
    pao:
      gearing: 1.0
      period_s: 0.1
      online: false              # true: add the probing dither, estimate the margin online
      dither:                    # rms, rad
        collective: 0.002
        cyclic_longitudinal: 0.002
        cyclic_lateral: 0.002
      window_s: 60.0
      segment_s: 16.384          # dither period = estimator segment
      min_coherence: 0.6
      warn: 1.5
      error: 1.1
    rt_priority: 0               # 1..99 = SCHED_FIFO (needs CAP_SYS_NICE)
    step_cpu: -1
    record: ""                   # MCAP file to record into (docs/recording.md); "" = off
    foxglove:
      port: 0                    # Foxglove live view port; 0 = off
      host: "127.0.0.1"
