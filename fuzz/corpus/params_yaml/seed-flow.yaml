/**:
  ros__parameters:
    mode: lockstep
    dt: &x 0.002
    limits: {collective: 0.3, cyclic_lateral: 0.2}
    qos: {input: {reliability: reliable, depth: 100}}
