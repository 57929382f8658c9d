# Lawnmower survey (bench/bench_survey.py): 4 lines x 200 m, 50 m apart, at 20 m, 1.54 m/s.
# Local frame: origin = the vehicle's start (the odom origin), north / east in m.
# heading: direction of the first line (rad, compass, clockwise from north); the next
# lines lie line_spacing m to starboard of it (negative: to port) and alternate direction.
name: lawnmower
description: 4 lines x 200 m, 50 m spacing, 20 m depth, 1.54 m/s
lawnmower:
  origin: [0.0, 0.0]     # m, north and east of the first line's start
  heading: 0.0           # rad, the first line runs north
  line_length: 200.0     # m
  line_spacing: 50.0     # m, to starboard (east here)
  lines: 4
  depth: 20.0            # m, positive down
  speed: 1.54            # m/s
