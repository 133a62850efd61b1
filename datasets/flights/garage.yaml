# Garage, level 0, VLP-16: from the entrance north along the west perimeter aisle, east
# along aisle 1 under the light well, north up the cross aisle, east towards the ramp.
# The goal is on level 1, reached only by the ramp.
speed: 3.0
waypoints:
  - [5.0, 17.0, 1.6]
  - [5.0, 33.0, 1.6]
  - [70.0, 33.0, 1.6]
  - [70.0, 65.0, 1.6]
  - [105.0, 65.0, 1.6]
goal: [60.0, 113.0, 5.1]
