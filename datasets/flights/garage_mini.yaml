# Mini garage, level 0: east along the south perimeter aisle, then north into the cross
# aisle between the stall rows; the goal is in the dead-end bay. The VLP-16 fires every
# 1.2° instead of 0.2° so that the bag stays small enough to commit.
speed: 3.0
waypoints:
  - [7.0, 4.0, 1.5]
  - [15.0, 4.0, 1.5]
  - [20.0, 10.0, 1.6]
  - [20.0, 12.0, 1.6]
goal: [36.0, 28.0, 1.5]
goal_time: 0.2
frames: 40
lidar:
  azimuth_step: 1.2
