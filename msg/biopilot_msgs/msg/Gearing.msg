# The gearing a vehicle currently applies between pilot inceptor rotation and control
# (rad of blade pitch per rad of inceptor rotation), one named field per axis so that
# plots need no array index. Published by puma_node on /vehicle/gearing_axes next to the
# positional std_msgs/Float64MultiArray on /vehicle/gearing (kept for compatibility).
std_msgs/Header header        # stamp: simulation time of the step the gearing belongs to
float64 collective
float64 cyclic_longitudinal
float64 cyclic_lateral
float64 pedals
