# Lab, depth camera at 1.2 m: along the central aisle, round the pillar, to the far wall.
speed: 1.0
waypoints:
  - [1.5, 7.5, 1.2]
  - [8.5, 7.5, 1.2]
  - [10.0, 6.6, 1.2]
  - [11.5, 7.5, 1.2]
  - [18.0, 7.5, 1.2]
goal: [18.5, 13.5, 1.2]
