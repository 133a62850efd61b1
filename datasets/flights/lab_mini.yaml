# Lab, a small depth camera (64 × 40) for 20 frames down the central aisle.
speed: 1.0
waypoints:
  - [1.5, 7.5, 1.2]
  - [8.5, 7.5, 1.2]
goal: [18.5, 13.5, 1.2]
goal_time: 0.1
frames: 20
depth:
  width: 64
  height: 40
