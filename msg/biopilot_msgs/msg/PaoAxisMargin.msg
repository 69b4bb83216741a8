# One PAO margin entry (one axis, one method) of biopilot_msgs/PaoMarginAxes.
# The same numbers as the matching entry of biopilot_msgs/PaoMargin.
bool valid                  # false: this (axis, method) is not estimated; the numbers are NaN
float64 gain_margin         # critical gearing / current gearing; NaN: no crossover found
float64 critical_freq_hz    # frequency of the critical crossover, Hz
float64 phase_margin_deg    # phase margin at the current gearing, deg
float64 confidence          # 0..1: 1 for the model; for online, the coherence at the crossing
uint8 level                 # diagnostic level of this entry: 0 OK, 1 WARN, 2 ERROR
