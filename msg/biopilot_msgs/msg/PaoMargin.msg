# Pilot-assisted-oscillation (PAO) margins of the pilot-vehicle loop, published by
# biopilot's pilot_node on /pilot/pao_margin at about 10 Hz, computed off the step thread.
# One entry per (axis, method): the arrays below have equal length.
# gain_margin = critical gearing / current gearing (> 1: stable margin left; 1: on the
# stability boundary). NaN in a float field means "no crossover found" (infinite margin).
std_msgs/Header header      # stamp: time of the estimate; frame_id: pilot model name
string[] axis               # collective | cyclic_longitudinal | cyclic_lateral | cyclic (MIMO)
string[] method             # model (vehicle model file) | online (identified from the loop)
float64[] gain_margin       # critical gearing / current gearing
float64[] critical_freq_hz  # frequency of the critical crossover, Hz
float64[] phase_margin_deg  # phase margin at the current gearing, deg
float64[] confidence        # 0..1: 1 for the model; for online, the fit quality (coherence)
uint8 level                 # worst diagnostic level over the entries: 0 OK, 1 WARN, 2 ERROR
