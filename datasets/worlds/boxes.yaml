# A hand-written world in a walled 30 × 20 m yard: boxes (one turned 30°), cylinders, and
# two meshes, an OBJ crate and a PLY tent, placed by translation, rotation and scale.
boxes:
  - {min: [0, 0, -0.2], max: [30, 20, 0]}
  - {min: [0, 0, 0], max: [30, 0.3, 3]}
  - {min: [0, 19.7, 0], max: [30, 20, 3]}
  - {min: [0, 0, 0], max: [0.3, 20, 3]}
  - {min: [29.7, 0, 0], max: [30, 20, 3]}
  - {min: [8, 4, 0], max: [10, 9, 2.5]}
  - {min: [14, 11, 0], max: [18, 13, 1.2], yaw: 30}
  - {min: [20, 3, 0], max: [24, 6, 4]}
cylinders:
  - {centre: [12, 15], radius: 0.8, z: [0, 3]}
  - {centre: [24, 14], radius: 1.5, z: [0, 2]}
meshes:
  - {path: ../meshes/crate.obj, translation: [5, 14, 0], rotation: [0, 0, 20]}
  - {path: ../meshes/tent.ply, translation: [18, 5, 0], scale: 1.5}
