# Dead-end, depth camera at 2 m: straight at the goal into the U, back out, round the
# south arm over the hedge, and on to the goal behind the U's closed end.
speed: 1.5
waypoints:
  - [3.0, 10.0, 2.0]
  - [26.0, 10.0, 2.0]
  - [12.0, 10.0, 2.0]
  - [12.0, 2.5, 2.0]
  - [32.0, 2.5, 2.0]
  - [40.0, 10.0, 2.0]
goal: [40.0, 10.0, 2.0]
