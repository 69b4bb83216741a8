MultiArrayLayout layout  # specification of data layout
float64[] data           # array of data
