# Pilot-assisted-oscillation (PAO) margins of the pilot-vehicle loop, published by
# biopilot's pilot_node on /pilot/pao_margin at about 10 Hz, computed off the step thread.
#
# verdict: stability of the closed pilot-vehicle loop at the current gearing, from the
# eigenvalues of the vehicle model x pilot model (parameter vehicle_model; UNKNOWN without).
uint8 VERDICT_UNKNOWN = 0           # no model-based verdict (no vehicle model, or not computed yet)
uint8 VERDICT_STABLE = 1            # every closed-loop mode decays
uint8 VERDICT_UNSTABLE_VEHICLE = 2  # unstable, but only through modes the vehicle has without the
                                    # pilot's biodynamic feedback (e.g. the hover oscillation): no PAO
uint8 VERDICT_UNSTABLE_PAO = 3      # the biodynamic feedback creates an unstable mode: PAO now
# level: worst diagnostic level (diagnostic_msgs/DiagnosticStatus levels). ERROR also whenever
# verdict is VERDICT_UNSTABLE_PAO.
uint8 LEVEL_OK = 0
uint8 LEVEL_WARN = 1
uint8 LEVEL_ERROR = 2

std_msgs/Header header      # stamp: time of the estimate; frame_id: pilot model name
uint8 verdict
uint8 level

# The unstable closed-loop modes at the current gearing (one entry per mode, a complex pair
# once), ascending in frequency; empty when stable or without a vehicle model.
float64[] unstable_freq_hz        # oscillation frequency, Hz (0: a real mode)
float64[] unstable_growth_rate    # Re(s), 1/s (> 0)
string[] unstable_axis            # the inceptor axis whose geared signal carries most of the mode
bool[] unstable_pao               # true: created by the pilot-vehicle loop; false: the vehicle's own

# Margins: one entry per (axis, method); the arrays below have equal length.
# gain_margin = critical gearing / current gearing: > 1 stable with that much gearing left on
# this axis; < 1 unstable on this axis (the gearing is above its critical value, or, 0, no
# lower gearing of this axis is stable). NaN in a float field means "none found".
string[] axis               # collective | cyclic_longitudinal | cyclic_lateral | cyclic (both cyclics scaled together)
string[] method             # model (vehicle model, every crossing 0 Hz..Nyquist) | online (identified from the loop)
float64[] gain_margin       # critical gearing / current gearing
float64[] critical_freq_hz  # frequency of the critical crossing, Hz
float64[] phase_margin_deg  # phase margin at the current gearing, deg
float64[] confidence        # 0..1: 1 for the model; for online, the fit quality (coherence)
float64[] band_min_hz       # the band this entry's method can see, Hz: model 0 .. Nyquist of the step;
float64[] band_max_hz       # online: the dither's lowest .. highest line of that axis
bool[] critical_outside_band  # online: the model-based critical frequency of this axis lies outside
                              # the band the estimate sees, so its margin cannot show that crossing
