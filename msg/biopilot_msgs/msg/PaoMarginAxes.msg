# Live PAO margins with one named field per (axis, method), so that a plot path such as
# /pilot/pao_margin_axes/collective_online/gain_margin needs no array index. Published by
# pilot_node next to biopilot_msgs/PaoMargin (same stamp, same numbers).
std_msgs/Header header                      # stamp and frame_id as in PaoMargin
PaoAxisMargin collective_model
PaoAxisMargin collective_online
PaoAxisMargin cyclic_longitudinal_model
PaoAxisMargin cyclic_longitudinal_online
PaoAxisMargin cyclic_lateral_model
PaoAxisMargin cyclic_lateral_online
PaoAxisMargin cyclic_model                  # the cyclic pair's MIMO (characteristic loci) margin
uint8 level                                 # worst level over the valid entries
