# ROS 2 parameter file for puma_node (rcl layout). Use with
#   puma_node --ros-args --params-file launch-configs/puma_node.params.yaml
# or through puma_node.launch.py. Every parameter is listed in docs/puma_node.md.
/**/puma:                        # any namespace, node name "puma"
  ros__parameters:
    mode: wall                   # wall | lockstep
    step_hz: 1000.0              # wall mode (500..20000; RK4 validated up to 2 ms)
    dt: 0.001                    # lockstep mode, s (<= 0.002)
    speed_kt: 0.0                # trim: 0 = hover, else straight level flight (<= 160)
    scas: true                   # rate-feedback SCAS
    gearing:                     # rad of blade pitch per rad of inceptor
      collective: 1.0
      cyclic_longitudinal: 1.0
      cyclic_lateral: 1.0
      pedals: 1.0
    inflow: momentum             # momentum (default) | pitt_peters (below 50 kt only)
    inflow_tau_s: 0.15
    excitation:                  # added to the pilot's inceptor, before the gearing
      type: none                 # none | step | doublet | sine | sweep
      channel: collective        # collective | cyclic_longitudinal | cyclic_lateral | pedals
      amplitude: 0.0             # rad
      start_s: 1.0               # simulation time, s
      duration_s: 1.0            # 0 = for ever (step, sine)
      frequency_hz: 1.0          # sine; sweep start
      frequency_end_hz: 10.0     # sweep end
    max_input: 0.5               # rad; larger inceptor samples are rejected
    input_timeout_s: 0.1         # wall mode: hold, then decay to trim
    input_decay_tau_s: 0.05
    input_topic: /pilot/inceptors
    output_topic: /cockpit/accel
    diagnostics_topic: /diagnostics
    frame_id: pilot_seat
    qos:
      input:
        reliability: auto        # auto (wall: best_effort, lockstep: reliable) | best_effort | reliable
        depth: 10
      output:
        reliability: reliable
        depth: 100
    diagnostics_period_s: 1.0
    lockstep:
      kick_period_s: 0.5         # repeat the initial state until the first inceptor sample
    use_sim_time: false
    input:                       # the input time line (docs: "Time jumps and resets")
      max_jump_s: 1.0            # a sample further ahead of the last accepted one is "future"
      rearm_samples: 3           # consistent samples on a new time line that re-arm the node
    dds:
      crash_notice: true         # announce this participant's death (kill -9) to peers at once
    rt_priority: 0               # 1..99 = SCHED_FIFO (needs CAP_SYS_NICE)
    step_cpu: -1
