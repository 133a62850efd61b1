# The hand-written box world with a 32-beam LiDAR (-25° to +15°, 3° azimuth step).
speed: 2.0
waypoints:
  - [2.5, 9.6, 1.5]
  - [27.0, 9.6, 1.5]
goal: [27.0, 17.0, 1.5]
goal_time: 0.1
frames: 10
lidar:
  beams: 32
  fov_down: -25.0
  fov_up: 15.0
  azimuth_step: 3.0
  range: 50.0
