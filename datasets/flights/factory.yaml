# Factory, VLP-16 at 6 m: north along the road at x = 100 under the bridges, then east
# along the road at y = 200; the goal is over the far road crossing.
speed: 6.0
waypoints:
  - [100.0, 10.0, 6.0]
  - [100.0, 200.0, 6.0]
  - [160.0, 200.0, 6.0]
goal: [200.0, 280.0, 8.0]
